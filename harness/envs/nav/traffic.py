"""Moving traffic in ``harness/VesselNav-v0``: replayed vessels, their contacts, their pixels,
and the per-plan collision-risk record.

The traffic is a :class:`harness.ais.Tracks` built by the code ``harness/MultiVesselNav-v0``
uses (:func:`harness.envs.multi.traffic.build_traffic`): synthetic vessels sailing planner
paths, or AIS tracks resampled to ``time_step`` seconds. Each plan starts at a step of the
record drawn from the plan's own generator (so every agent meets the same traffic on the
same plan); during env step ``t`` every vessel moves uniformly from its position at record
step ``s0 + t`` to ``s0 + t + 1`` and the own vessel's move is swept against the moving discs
(:func:`harness.envs.multi.moves.contacts`, the multi-vessel env's test). The traffic does
not react to the own vessel (a replay, as in gym-auv's and TUD_RL's AIS scenarios).

:class:`PlanTraffic` holds one env's traffic; :func:`plan_risk` turns a plan's track into the
collision-risk metrics of docs/environments.md ("Moving traffic").
"""

from __future__ import annotations

import math
import os
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from harness.ais.data import check_speed_range
from harness.config import check_number
from harness.envs.multi.moves import first_contact
from harness.envs.multi.traffic import build_traffic, start_candidates
from harness.envs.nav.settings import check_traffic_reports, check_traffic_vessels
from harness.envs.views import GOAL, OBSTACLE, WATER, disc_pixels_many
from harness.errors import ConfigError

__all__ = ["TRAFFIC_KINDS", "TrafficSettings", "PlanTraffic", "plan_risk", "TRAFFIC_PAINT",
           "RISK_KEYS", "jump_px", "jump_limit_px"]

TRAFFIC_KINDS = ("none", "synthetic", "ais")
#: a traffic vessel is drawn over water and over the goal; land and static obstacles stay
TRAFFIC_PAINT = np.arange(256, dtype=np.uint8)
TRAFFIC_PAINT[WATER] = OBSTACLE
TRAFFIC_PAINT[GOAL] = OBSTACLE
#: the per-plan collision-risk metrics :func:`plan_risk` returns (``info["risk"]``)
RISK_KEYS = ("min_distance_m", "near_miss", "encounters", "give_way", "compliant")
#: start steps tried per plan before the traffic is called too dense for the origin
_START_TRIES = 50
#: record steps per cached chunk of traffic pixels, and chunks kept
_CHUNK = 64
_MAX_CHUNKS = 256


def jump_px(tracks: Any, ids: Any, resolution: float) -> float:
    """The largest move (px, per axis) of tracks ``ids`` between two consecutive steps."""
    jumps = [float(np.abs(np.diff(t, axis=0)).max()) for t in map(tracks.track, ids) if len(t) > 1]
    return (max(jumps) if jumps else 0.0) / resolution


def jump_limit_px(half: int) -> float:
    """The largest traffic move per step a view of half-side ``half`` px allows (a quarter of
    the view): further, a vessel could pass through the own vessel unseen."""
    return half / 2


@dataclass(frozen=True)
class TrafficSettings:
    """The checked traffic settings of ``harness/VesselNav-v0`` (keyword names there:
    ``traffic``, ``traffic_ais``, ``traffic_vessels``, ``traffic_pattern``,
    ``traffic_duration``, ``traffic_speed``, ``traffic_seed``, ``time_step``, ``frames``,
    ``near_miss``, ``risk_domain``, ``risk_horizon``, ``traffic_behaviour``,
    ``traffic_behaviour_params``, ``reward_colreg``)."""

    kind: str
    pattern: str
    vessels: int | None
    duration: float
    speed: tuple[float, float]
    seed: int
    time_step: float
    frames: int
    near_miss: float  # metres between centres
    risk_domain: float  # metres: DCPA below this is a risk of collision (COLREG rule 7)
    risk_horizon: float  # seconds: the largest TCPA that counts
    behaviour: str = "replay"  # harness.reactive.BEHAVIOURS
    behaviour_params: tuple[tuple[str, Any], ...] = ()
    reward_colreg: float = 0.0  # weight of the COLREG reward term (0: off)

    @classmethod
    def check(cls, *, traffic: Any, traffic_ais: Any, traffic_vessels: Any, traffic_pattern: Any,
              traffic_duration: Any,
              traffic_speed: Any, traffic_seed: Any, time_step: Any, frames: Any, near_miss: Any,
              risk_domain: Any, risk_horizon: Any, traffic_behaviour: Any = "replay",
              traffic_behaviour_params: Any = None, reward_colreg: Any = 0.0) -> TrafficSettings:
        if traffic is None:
            traffic = "ais" if traffic_ais is not None else "none"
        if traffic not in TRAFFIC_KINDS:
            raise ConfigError(f"traffic must be one of {', '.join(map(repr, TRAFFIC_KINDS))}, "
                              f"got {traffic!r}")
        if traffic == "ais" and traffic_ais is None:
            raise ConfigError("traffic='ais' needs traffic_ais=<path to an AIS CSV or NMEA file>; "
                              "use traffic='synthetic' for maps without AIS data")
        if traffic != "ais" and traffic_ais is not None:
            raise ConfigError(f"traffic_ais= is only used with traffic='ais' (got "
                              f"traffic={traffic!r})")
        vessels = check_traffic_vessels("traffic_vessels", traffic_vessels)
        lo, hi = check_speed_range("traffic_speed", traffic_speed)
        if isinstance(traffic_ais, (str, os.PathLike)):  # a device or a FIFO never ends
            from harness.ais.readers import check_ais_file

            check_ais_file(traffic_ais)
        from harness.ais.synth import PATTERNS

        if traffic_pattern not in PATTERNS:
            raise ConfigError(f"traffic_pattern must be one of {', '.join(map(repr, PATTERNS))}, "
                              f"got {traffic_pattern!r}")
        if traffic_pattern != "random" and traffic != "synthetic":
            raise ConfigError(f"traffic_pattern={traffic_pattern!r} shapes synthetic traffic; "
                              f"it needs traffic='synthetic' (got {traffic!r})")
        n_frames = check_number("frames", frames, low=1, strict=False, integer=True)
        if n_frames > 16:
            raise ConfigError(f"frames must be at most 16 (each is a copy of the view), got {frames}")
        duration = float(check_number("traffic_duration", traffic_duration, low=0.0))
        step = float(check_number("time_step", time_step, low=0.0))
        if traffic == "synthetic":
            check_traffic_reports(20 if vessels is None else vessels, duration, step)
        from harness.reactive import check_behaviour

        behaviour, bparams = check_behaviour(traffic_behaviour, traffic_behaviour_params)
        w_colreg = float(check_number("reward_colreg", reward_colreg, low=0.0, strict=False))
        if w_colreg and traffic == "none":
            raise ConfigError("reward_colreg penalises breaking the rules against moving traffic; "
                              "it needs traffic='synthetic' or 'ais' (or reward_colreg=0)")
        return cls(kind=traffic, pattern=traffic_pattern, vessels=vessels,
                   reward_colreg=w_colreg,
                   behaviour=behaviour, behaviour_params=tuple(sorted(bparams.items())),
                   duration=duration, speed=(lo, hi),
                   seed=int(check_number("traffic_seed", traffic_seed, low=0, strict=False,
                                         integer=True)),
                   time_step=step,
                   frames=int(n_frames),
                   near_miss=float(check_number("near_miss", near_miss, low=0.0)),
                   risk_domain=float(check_number("risk_domain", risk_domain, low=0.0)),
                   risk_horizon=float(check_number("risk_horizon", risk_horizon, low=0.0)))


class PlanTraffic:
    """The moving traffic of one single-vessel env over a :class:`NavCore`.

    :meth:`start_plan` draws the plan's start step; :meth:`contact` sweeps the own move
    against the moving vessels; :meth:`paint` draws the vessels of given record steps into
    views; :attr:`s0` is the plan's start step in the record. Pixel centres and drawn discs
    are computed per chunk of record steps and cached (LRU). The vessels replay the record
    (``traffic_behaviour="replay"``); :class:`harness.envs.nav.reactive.ReactiveTraffic` is
    the rule-following kind.
    """

    reactive = False

    def __init__(self, core: Any, settings: TrafficSettings, ais: Any = None):
        self.core = core
        self.settings = s = settings
        where = f"map {core.geomap.name!r}"
        self.tracks = tr = build_traffic(
            s.kind, core.geomap, s.time_step, vessels=s.vessels, duration=s.duration,
            speed=s.speed, seed=s.seed, ais=ais, max_gap=900.0, max_speed=50.0,
            planner=core.planner, pattern=s.pattern)
        if tr is None or not len(tr):
            raise ConfigError(f"traffic={s.kind!r} gave no vessel on {where}: set "
                              "traffic_vessels >= 1 (synthetic) or an AIS file with tracks on the map")
        counts = tr.counts()
        if not counts.size or counts.max() == 0:
            raise ConfigError(f"none of the traffic's tracks lies on {where} at any time; "
                              "choose an AIS file of this area")
        if s.kind == "ais" and s.vessels is not None:
            keep = np.arange(min(s.vessels, len(tr)))
        else:
            keep = np.arange(len(tr))
        self.ids = keep.astype(np.int64)
        self.counts = counts
        # the start steps draw_start would choose among (computed once: plans start often)
        self._starts = start_candidates(counts)
        # the largest move of a traffic vessel in one step (px): the time step must not let
        # a vessel jump across the view (it would pass through the own vessel unseen)
        jump = jump_px(tr, self.ids.tolist(), core.resolution)
        limit = jump_limit_px(core.half)
        if jump > limit:
            raise ConfigError(
                f"time_step {s.time_step:g} s makes traffic jump up to {jump:.1f} px per step "
                f"on {where} (more than a quarter of the {core.view_size}-px view); use "
                f"time_step <= {s.time_step * limit / jump:.3g} s")
        self.max_move_px = jump + math.sqrt(2.0) * core.settings.velocity / core.resolution
        self.r_contact = core.r_obs_contact
        self._reach2 = (self.r_contact + self.max_move_px + 1.0) ** 2
        self._clear2 = (self.r_contact + 1.0) ** 2  # px: no vessel this near the origin
        self.s0 = 0
        self._chunks: OrderedDict[int, _Chunk] = OrderedDict()

    # -- the record, in chunks of steps ---------------------------------------------------
    def _chunk(self, s: int) -> tuple[_Chunk, int]:
        """The chunk holding record step ``s`` (>= 0) and ``s``'s row in it."""
        key, row = divmod(s, _CHUNK)
        ch = self._chunks.get(key)
        if ch is None:
            ch = self._chunks[key] = self._build_chunk(key * _CHUNK)
            if len(self._chunks) > _MAX_CHUNKS:
                self._chunks.popitem(last=False)
        else:
            self._chunks.move_to_end(key)
        return ch, row

    def _build_chunk(self, a: int) -> _Chunk:
        """Pixel centres (NaN: absent) and drawn disc pixels of steps ``a .. a + _CHUNK - 1``."""
        tr, ids, core = self.tracks, self.ids, self.core
        steps = a + np.arange(_CHUNK)
        start, length = tr.start[ids], tr.length[ids]
        present = (steps[:, None] >= start[None]) & (steps[:, None] < (start + length)[None])
        k = np.clip(steps[:, None] - start[None], 0, np.maximum(length - 1, 0)[None])
        q = tr.lonlat[tr.offset[ids][None] + k]  # (_CHUNK, V, 2)
        y, x = core.to_px(q[..., 0], q[..., 1])
        y, x = np.where(present, y, np.nan), np.where(present, x, np.nan)
        si, vi = np.nonzero(present)  # step-major order
        rr, cc, owner = disc_pixels_many(y[si, vi], x[si, vi], core.r_obs_draw)
        starts = np.searchsorted(si[owner], np.arange(_CHUNK + 1))
        return _Chunk(y, x, rr.astype(np.int32), cc.astype(np.int32), starts)

    def px_at(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        """``(y, x)``: padded pixel centres of every vessel at record step ``s`` (NaN where a
        vessel is absent)."""
        ch, row = self._chunk(max(int(s), 0))
        return ch.y[row], ch.x[row]

    def lonlat_at(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        """``(ids, (n, 2) lon/lat)`` of the vessels present at record step ``s``."""
        s = max(int(s), 0)
        ids = self.tracks.present(s, self.ids)
        return ids, self.tracks.positions(s, ids)

    # -- per plan -----------------------------------------------------------------------
    def begin_plan(self) -> None:
        """Called once :attr:`s0` is set for a new plan (a replay keeps no plan state)."""

    def plan_positions(self, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(ids, present (V, n), lon/lat (V, n, 2))`` of the vessels at record ``steps``
        (only vessels present at some of them)."""
        tr, ids = self.tracks, self.ids
        start, length = tr.start[ids], tr.length[ids]
        live = (start <= steps[-1]) & (start + length > steps[0])
        ids, start, length = ids[live], start[live], length[live]
        k = np.clip(steps[None, :] - start[:, None], 0, length[:, None] - 1)
        present = (steps[None, :] >= start[:, None]) & (steps[None, :] < (start + length)[:, None])
        return ids, present, tr.lonlat[tr.offset[ids][:, None] + k]

    def start_plan(self, rng: np.random.Generator, origin: tuple[float, float]) -> int:
        """Draw the plan's start step (at least half the busiest moment's vessels, no vessel
        within a pixel of touching the origin at the start or the end of the first step);
        returns it."""
        oy, ox = self.core.to_px(*origin)
        cands = self._starts
        for _ in range(_START_TRIES):
            s0 = int(cands[rng.integers(cands.size)])
            qy0, qx0 = self.px_at(s0)
            qy1, qx1 = self.px_at(s0 + 1)
            with np.errstate(invalid="ignore"):
                near = (((qy0 - oy) ** 2 + (qx0 - ox) ** 2 < self._clear2).any()
                        or ((qy1 - oy) ** 2 + (qx1 - ox) ** 2 < self._clear2).any())
            if not near:
                self.s0 = s0
                return s0
        raise ConfigError(
            f"the traffic is too dense to start a plan: in {_START_TRIES} start times a vessel "
            f"was always within touching distance of the origin {origin}; use fewer "
            "traffic_vessels or a larger map")

    def contact(self, t: int, y0: float, x0: float, y1: float, x1: float) -> float | None:
        """First ``t`` in [0, 1] at which the own move ``(y0, x0) -> (y1, x1)`` (px) during env
        step ``t`` touches a traffic vessel (each moving uniformly from its position at record
        step ``s0 + t`` to ``s0 + t + 1``; one that appears during the step stands still in
        it, one that leaves is gone); ``None`` for none."""
        s = self.s0 + t
        qy1, qx1 = self.px_at(s + 1)
        with np.errstate(invalid="ignore"):
            near = (qy1 - y0) ** 2 + (qx1 - x0) ** 2 < self._reach2
        if not near.any():
            return None
        qy0, qx0 = self.px_at(s)
        idx = np.flatnonzero(near)
        ay0, ax0 = qy0[idx], qx0[idx]
        by, bx = qy1[idx], qx1[idx]
        new = np.isnan(ay0)
        ay0, ax0 = np.where(new, by, ay0), np.where(new, bx, ax0)
        fy, fx = y0 - ay0, x0 - ax0
        gy, gx = (y1 - y0) - (by - ay0), (x1 - x0) - (bx - ax0)
        tt = first_contact(gy * gy + gx * gx, fy * gy + fx * gx,
                           fy * fy + fx * fx - self.r_contact ** 2)
        best = float(tt.min())
        return best if math.isfinite(best) else None

    def paint(self, views: np.ndarray, r0: int, c0: int, steps: list[int]) -> None:
        """Draw, into ``views[j]`` (a view whose top-left padded pixel is ``(r0, c0)``), the
        vessels present at record step ``steps[j]``."""
        n = views.shape[-1]
        for j, s in enumerate(steps):
            ch, row = self._chunk(max(int(s), 0))
            a, b = ch.starts[row], ch.starts[row + 1]
            if a == b:
                continue
            vr, vc = ch.rows[a:b] - r0, ch.cols[a:b] - c0
            # 0 <= v < n in one comparison: a negative int32 is a huge uint32
            ok = (vr.view(np.uint32) < n) & (vc.view(np.uint32) < n)
            if not ok.any():
                continue
            vr, vc = vr[ok], vc[ok]
            v = views[j]
            v[vr, vc] = TRAFFIC_PAINT[v[vr, vc]]


class _Chunk(NamedTuple):
    y: np.ndarray  # (_CHUNK, V) padded px rows, NaN where absent
    x: np.ndarray
    rows: np.ndarray  # drawn disc pixels of every present vessel, step-major
    cols: np.ndarray
    starts: np.ndarray  # (_CHUNK + 1,) step k's pixels are rows[starts[k]:starts[k + 1]]


def plan_risk(track: np.ndarray, traffic: PlanTraffic) -> dict[str, Any]:
    """The collision-risk metrics of one plan from the own vessel's positions ``track``
    (``(T + 1, 2)`` lon/lat at record steps ``s0 .. s0 + T``):

    ``min_distance_m`` — the smallest centre distance to any traffic vessel (metres; ``inf``
    without traffic in the plan's time); ``near_miss`` — whether it fell below
    ``near_miss`` metres; ``encounters`` — traffic vessels with which a risk of collision
    arose (DCPA < ``risk_domain`` and 0 <= TCPA <= ``risk_horizon``, COLREG rule 7), each
    classified at its first risky step by :func:`harness.colregs.classify_encounter`;
    ``give_way`` — those in which the own vessel was the give-way vessel (crossing from
    starboard, head-on, overtaking); ``compliant`` — of those, how many
    :func:`harness.colregs.give_way_compliance` calls compliant (from the first risky step
    to the closest approach). ``kinds``: encounters per COLREG kind; ``details``: per
    encounter the vessel's MMSI, the plan step at which it was classified, kind, role, DCPA
    (m) and TCPA (s) then, the closest distance reached (m), for give-way encounters the
    compliance verdict, and ``rules``: the verdict on each applicable rule
    (:func:`harness.colregs.score_encounter`); ``rules``: per rule of
    :data:`harness.colregs.SCORED_RULES` ``[kept, applicable]`` over the plan's encounters."""
    from harness.colregs import (
        RULE_TABLE,
        SCORED_RULES,
        classify_encounter,
        give_way_compliance,
        score_encounter,
        to_local,
    )

    s = traffic.settings
    tr = traffic.tracks
    track = np.asarray(track, float)
    n = len(track)
    steps = traffic.s0 + np.arange(n)
    origin = (float(track[0, 0]), float(track[0, 1]))
    own = to_local(track, origin)
    out: dict[str, Any] = {"min_distance_m": math.inf, "near_miss": False, "encounters": 0,
                           "give_way": 0, "compliant": 0, "kinds": {}, "details": [],
                           "rules": {str(r): [0, 0] for r in SCORED_RULES}}
    if n < 2:
        return out
    # (V, n) positions as the vessels sailed (replayed or reactive); absent: NaN
    ids, present, pos = traffic.plan_positions(steps)
    keep = present.any(1)
    if not keep.any():
        return out
    ids, present, pos = ids[keep], present[keep], pos[keep]
    tgt = to_local(np.where(present[..., None], pos, 0.0), origin)
    tgt[~present] = np.nan
    dist = np.linalg.norm(tgt - own[None], axis=-1)
    with np.errstate(invalid="ignore"):
        per_vessel = np.nanmin(np.where(present, dist, np.inf), axis=1)
    out["min_distance_m"] = float(per_vessel.min())
    out["near_miss"] = bool(out["min_distance_m"] < s.near_miss)
    dt = s.time_step
    v_own = np.diff(own, axis=0) / dt  # (n - 1, 2)
    v_tgt = np.diff(tgt, axis=1) / dt  # (V, n - 1, 2)
    kinds: dict[str, int] = {}
    for i in np.flatnonzero(per_vessel < 4 * s.risk_domain).tolist():
        ok = present[i, :-1] & present[i, 1:] & (np.linalg.norm(v_own, axis=1) > 0)
        if not ok.any():
            continue
        r = tgt[i, :-1] - own[:-1]
        v = v_tgt[i] - v_own
        vv = (v * v).sum(-1)
        tcpa = np.where(vv > 1e-12, -(r * v).sum(-1) / np.where(vv > 1e-12, vv, 1.0), 0.0)
        dcpa = np.linalg.norm(r + v * tcpa[:, None], axis=-1)
        risky = ok & (dcpa < s.risk_domain) & (tcpa >= 0) & (tcpa <= s.risk_horizon)
        if not risky.any():
            continue
        j = int(np.flatnonzero(risky)[0])
        enc = classify_encounter(own[j], v_own[j], tgt[i, j], v_tgt[i, j], domain=s.risk_domain,
                                 horizon=s.risk_horizon)
        if enc.kind == "none":
            continue
        out["encounters"] += 1
        kinds[enc.kind] = kinds.get(enc.kind, 0) + 1
        detail = {"mmsi": int(tr.mmsi[ids[i]]), "step": j, "kind": enc.kind, "role": enc.role,
                  "dcpa_m": round(enc.dcpa, 1), "tcpa_s": round(enc.tcpa, 1),
                  "closest_m": round(float(per_vessel[i]), 1), "compliant": None}
        out["details"].append(detail)
        # the per-rule verdicts, from the classification to the end of the encounter (after
        # the closest approach, once the pair opens or clears the domain: the rule table's
        # hysteresis)
        seen_i = np.flatnonzero(present[i])
        i_cpa = int(seen_i[np.argmin(dist[i, seen_i])])
        b = i_cpa + 1
        while b < n - 1 and ok[b] and not (tcpa[b] < 0 or dcpa[b] >= s.risk_domain * RULE_TABLE.exit_hysteresis):
            b += 1
        b = min(max(b + 1, j + 3), n)
        if b - j >= 3 and present[i, j:b].all():
            rules = score_encounter(own[j:b], tgt[i, j:b], enc.kind, enc.role, dt=dt)
            detail["rules"] = {str(r): v for r, v in rules.items() if v is not None}
            for r, v in detail["rules"].items():
                out["rules"][r][0] += int(v)
                out["rules"][r][1] += 1
        if enc.role != "give-way":
            continue
        out["give_way"] += 1
        seen = np.flatnonzero(present[i])
        j_end = int(seen[np.argmin(dist[i, seen])]) + 2
        j_end = min(max(j_end, j + 3), n)
        seg = slice(j, j_end)
        if j_end - j >= 3 and present[i, seg].all():
            try:
                verdict = give_way_compliance(own[seg], tgt[i, seg], enc.kind)
            except ValueError:  # the own vessel did not move over the encounter
                continue
            out["compliant"] += int(verdict["compliant"])
            detail["compliant"] = bool(verdict["compliant"])
    out["kinds"] = kinds
    return out
