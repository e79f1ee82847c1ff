"""The view rasters of ``harness/MultiVesselNav-v0``: static obstacles, every vessel, goals.

:class:`EpisodeRasters` keeps the episode raster (the map with the episode's static
obstacles) and a work raster on which every vessel is drawn for one batched cut
(:func:`harness.envs.views.local_views`) of all agents' views per step; :meth:`view_at`
draws one view with the other vessels at given positions (for goal relabelling).
"""

from __future__ import annotations

import numpy as np

from harness.envs.nav.core import GOAL_PAINT, NavCore, layers_batch
from harness.envs.views import OBSTACLE, WATER, disc_pixels_many, local_views, window_view

__all__ = ["EpisodeRasters"]


class EpisodeRasters:
    """The rasters of one multi-vessel env over a :class:`NavCore` (views as
    ``core.settings.view_channels`` says)."""

    def __init__(self, core: NavCore):
        self.core = core
        md = core.md
        self.base_flat = md.base.reshape(-1)
        self.ep_raster = md.base.copy()  # + the episode's static obstacles
        self.ep_flat = self.ep_raster.reshape(-1)
        self.work = md.base.copy()  # + every vessel, for the step's views
        self.work_flat = self.work.reshape(-1)
        self.windows = window_view(self.work, core.view_size)
        self.static_patch = np.zeros(0, np.intp)
        self.width = md.base.shape[1]

    def install_static(self, static: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Erase the last episode's static obstacles, draw these (``(K, 2)`` lon/lat);
        returns their padded pixel centres ``(oy, ox)``."""
        old = self.static_patch
        self.ep_flat[old] = self.base_flat[old]
        self.work_flat[old] = self.base_flat[old]
        if len(static):
            drawn, _near, oy, ox = self.core.obstacle_pixels(static)
        else:
            drawn, oy, ox = np.zeros(0, np.intp), np.zeros(0), np.zeros(0)
        self.ep_flat[drawn] = OBSTACLE
        self.work_flat[drawn] = OBSTACLE
        self.static_patch = drawn
        return oy, ox

    def views(self, q: np.ndarray, n_agents: int, patches: list[np.ndarray]) -> np.ndarray:
        """Views of the ``n_agents`` first movers of ``q`` (``(n, 2)`` lon/lat), every other
        mover drawn; agent ``k``'s goal stamp ``patches[k]`` painted on water."""
        core = self.core
        w, h = self.width, core.half
        qy, qx = core.to_px(q[:, 0], q[:, 1])
        r, c, owner = disc_pixels_many(qy, qx, core.r_obs_draw)
        flat = r * w + c
        water = self.ep_flat[flat] == WATER  # land and static obstacles stay
        flat, r, c, owner = flat[water], r[water], c[water], owner[water]
        self.work_flat[flat] = OBSTACLE
        rows = qy[:n_agents].astype(np.intp)
        cols = qx[:n_agents].astype(np.intp)
        views = local_views(self.work, rows, cols, core.view_size, windows=self.windows)
        self.work_flat[flat] = self.ep_flat[flat]
        # an agent's own vessel is not drawn in its own view (unless another covers it)
        mine = owner < n_agents
        if mine.any():
            order = np.argsort(flat, kind="stable")
            sf = flat[order]
            same = sf[1:] == sf[:-1]
            shared = np.zeros(flat.size, bool)
            shared[order[1:][same]] = True
            shared[order[:-1][same]] = True
            alone = mine & ~shared
            o = owner[alone]
            views[o, r[alone] - rows[o] + h, c[alone] - cols[o] + h] = WATER
        # goals: water -> goal (land and vessels stay on top)
        sizes = np.fromiter((len(p) for p in patches), np.intp, len(patches))
        if sizes.sum():
            gp = np.concatenate(patches)
            o = np.repeat(np.arange(n_agents), sizes)
            vr = gp // w - rows[o] + h
            vc = gp % w - cols[o] + h
            n = core.view_size
            ok = (vr >= 0) & (vr < n) & (vc >= 0) & (vc < n)
            o, vr, vc = o[ok], vr[ok], vc[ok]
            views[o, vr, vc] = GOAL_PAINT[views[o, vr, vc]]
        if core.settings.view_channels == "single":
            return views[:, None]
        return layers_batch(views)

    def view_at(self, position: tuple[float, float], goal: tuple[float, float],
                movers: np.ndarray) -> np.ndarray:
        """The view at ``position`` with the goal at ``goal`` and the vessels ``movers``
        (``(n, 2)`` lon/lat) drawn over the episode raster."""
        core = self.core
        y, x = core.check_in_raster(position, "position")
        r0, c0 = int(y) - core.half, int(x) - core.half
        n, w = core.view_size, self.width
        view = self.ep_raster[r0:r0 + n, c0:c0 + n].copy()
        if len(movers):
            qy, qx = core.to_px(movers[:, 0], movers[:, 1])
            rr, cc, _ = disc_pixels_many(qy, qx, core.r_obs_draw)
            vr, vc = rr - r0, cc - c0
            ok = (vr >= 0) & (vr < n) & (vc >= 0) & (vc < n)
            vr, vc = vr[ok], vc[ok]
            vals = view[vr, vc]
            view[vr, vc] = np.where(vals == WATER, OBSTACLE, vals)
        flat = core.goal_stamp((float(goal[0]), float(goal[1])))
        gr, gc = flat // w - r0, flat % w - c0
        ok = (gr >= 0) & (gr < n) & (gc >= 0) & (gc < n)
        gr, gc = gr[ok], gc[ok]
        view[gr, gc] = GOAL_PAINT[view[gr, gc]]
        return view[None] if core.settings.view_channels == "single" else layers_batch(view[None])[0]
