"""The moving traffic of ``harness/MultiVesselNav-v0``: building it and reading it per step.

Traffic is :class:`harness.ais.Tracks` (synthetic vessels on planner paths, or AIS tracks,
resampled to the env's time step); these functions pick an episode's start step and give
the positions of the replayed vessels at a step.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from harness.errors import ConfigError
from harness.maps import GeoMap

if TYPE_CHECKING:
    from harness.ais.tracks import Tracks

__all__ = ["build_traffic", "draw_start", "start_candidates", "present_traffic", "traffic_positions", "track_path"]


def build_traffic(kind: str, geomap: GeoMap, time_step: float, *, vessels: int | None,
                  duration: float, speed: Any, seed: int, ais: Any, max_gap: float,
                  max_speed: float, planner: Any, pattern: str = "random") -> Tracks | None:
    """The traffic of ``kind`` (``"synthetic"``, ``"ais"``, ``"none"``) resampled to
    ``time_step`` seconds: ``vessels`` synthetic vessels (default 20) sailing planner paths,
    or the AIS tracks of ``ais`` (a path, AISData or already resampled :class:`Tracks`);
    ``pattern``: the synthetic traffic's pattern (:data:`harness.ais.synth.PATTERNS`)."""
    traffic = None
    if kind == "synthetic":
        from harness.ais.synth import synthetic_traffic
        from harness.ais.tracks import resample_tracks

        n = 20 if vessels is None else vessels
        if n:
            speed = tuple(float(v) for v in speed)
            data = synthetic_traffic(geomap, n, float(duration),
                                     seed=int(seed), speed_kn=speed,  # type: ignore[arg-type]
                                     report_interval=time_step, planner=planner,
                                     pattern=pattern)
            traffic = resample_tracks(data, time_step, max_gap_s=max_gap)
    elif kind == "ais":
        from harness.ais.tracks import Tracks, load_traffic

        if isinstance(ais, Tracks):
            if abs(ais.time_step - time_step) > 1e-9:
                raise ConfigError(f"the AIS tracks were resampled to {ais.time_step} s, the "
                                  f"env's time_step is {time_step} s")
            traffic = ais
        else:
            traffic = load_traffic(ais, geomap, time_step, max_gap_s=float(max_gap),
                                   max_speed_kn=float(max_speed))
    return traffic


def draw_start(counts: np.ndarray, rng: np.random.Generator) -> int:
    """A start step among those with at least half the busiest moment's vessels, in the
    first half of the traffic's time span (so that it keeps going); ``counts``: vessels
    present per step."""
    if not counts.size or counts.max() == 0:
        return 0
    cand = start_candidates(counts)
    return int(cand[rng.integers(cand.size)])


def start_candidates(counts: np.ndarray) -> np.ndarray:
    """The steps :func:`draw_start` draws from (``[0]`` without traffic); computed once by
    an env whose plans start often."""
    if not counts.size or counts.max() == 0:
        return np.zeros(1, np.int64)
    ok = counts >= math.ceil(0.5 * counts.max())
    first_half = np.arange(counts.size) <= max(counts.size // 2, int(np.argmax(ok)))
    cand = np.flatnonzero(ok & first_half)
    return cand if cand.size else np.flatnonzero(counts > 0)


def present_traffic(tr: Tracks | None, scripted: np.ndarray, s: int) -> tuple[np.ndarray, np.ndarray]:
    """``(track ids, positions)`` of the ``scripted`` tracks present at step ``s``."""
    if tr is None or not len(scripted):
        return np.zeros(0, np.int64), np.zeros((0, 2))
    ids = tr.present(s, scripted)
    return ids, tr.positions(s, ids)


def traffic_positions(tr: Tracks, s: int, ids: np.ndarray) -> np.ndarray:
    """Positions at ``s`` of tracks ``ids`` (their first sample when they start later: a
    vessel that appears during a step stands still in it)."""
    step = np.clip(s, tr.start[ids], tr.start[ids] + tr.length[ids] - 1)
    return tr.lonlat[tr.offset[ids] + (step - tr.start[ids])]


def track_path(tr: Tracks, ti: int, s0: int) -> np.ndarray:
    """Track ``ti`` from step ``s0`` to its end (at least two points): a learning AIS
    vessel's plan path."""
    path = tr.track(ti)[s0 - int(tr.start[ti]):]
    if len(path) < 2:
        path = np.vstack([path, path])
    return path
