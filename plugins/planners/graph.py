"""The planning graph shared by every path planner: water nodes on a regular grid.

Grid: ``nodes_x`` columns (default 100) and ``nodes_y`` rows (default
``round(nodes_x * height / width)``: 100 x 75 on Halifax, 100 x 50 on Montreal, as in the
authors' environment), or a ``spacing_deg`` that sets both. Node ``(iy, ix)`` sits at the
centre of raster pixel ``(((2 iy + 1) H) // (2 ny), ((2 ix + 1) W) // (2 nx))``, i.e. the
centre of its grid cell snapped to a pixel centre; it is a *water node* when that pixel
is water. Edges join the 8 grid neighbours where the straight segment between the two
nodes stays in water on the raster (exact pixel traversal,
:func:`harness.planning.segments_in_water`). Edge length is the planar lon/lat distance in
degrees; the modified weights multiply it by a factor of the end node's distance to land
(see :func:`land_factors`).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.ndimage import distance_transform_cdt
from scipy.sparse.csgraph import connected_components

from harness.config import PluginConfig, hp
from harness.errors import ConfigError
from harness.maps import GeoMap
from harness.planning import land_raster, segments_clear_px

#: bump when the graph construction changes (part of every cache key)
GRAPH_VERSION = 1

#: grid neighbour offsets (diy, dix) of the 4 "forward" directions; edges are made both ways
_FORWARD = ((0, 1), (1, -1), (1, 0), (1, 1))


def map_digest(geomap: GeoMap) -> str:
    """A content hash of a map: raster, box and resolution."""
    h = hashlib.sha256()
    h.update(repr((geomap.shape, geomap.bbox, geomap.resolution)).encode())
    h.update(np.packbits(geomap.land).tobytes())
    return h.hexdigest()[:24]


def grid_shape(geomap: GeoMap, nodes_x: int | None = 100, nodes_y: int | None = None,
               spacing_deg: float | None = None) -> tuple[int, int]:
    """``(nodes_y, nodes_x)`` of the planning grid for ``geomap`` (see the module doc)."""
    lon_min, lon_max, lat_min, lat_max = geomap.bbox
    width_deg, height_deg = geomap.width * geomap.resolution, geomap.height * geomap.resolution
    del lon_min, lon_max, lat_min, lat_max
    if spacing_deg is not None:
        spacing = check_spacing(spacing_deg)
        nx, ny = round(width_deg / spacing), round(height_deg / spacing)
    else:
        if nodes_x is None:
            raise ConfigError("give nodes_x or spacing_deg for the planning grid")
        nx = int_param("nodes_x", nodes_x)
        ny = (round(nx * geomap.height / geomap.width) if nodes_y is None
              else int_param("nodes_y", nodes_y))
    if nx < 2 or ny < 2:
        raise ConfigError(f"planning grid {nx} x {ny} is too small; need at least 2 x 2 nodes")
    if nx > geomap.width or ny > geomap.height:
        raise ConfigError(f"planning grid {nx} x {ny} is finer than the {geomap.width} x "
                          f"{geomap.height} px raster; use fewer nodes or a finer map resolution")
    return ny, nx


def check_spacing(spacing_deg: Any) -> float:
    """A grid spacing: a finite number of degrees > 0."""
    try:
        spacing = float(spacing_deg)
    except (TypeError, ValueError):
        raise ConfigError(f"spacing_deg must be a number of degrees, got {spacing_deg!r}") from None
    if not (spacing > 0 and math.isfinite(spacing)):
        raise ConfigError(f"spacing_deg must be > 0, got {spacing_deg!r}")
    return spacing


def int_param(name: str, value: Any) -> int:
    """``value`` as an int (integral floats too); :class:`ConfigError` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ConfigError(f"{name} must be a whole number, got {value!r}")
    return int(value)


def check_penalties(penalties: Any) -> tuple[float, ...]:
    """Validate modified-weight penalties: a sequence of factors >= 1."""
    if penalties is None:
        return ()
    if isinstance(penalties, (int, float)):
        penalties = [penalties]
    try:
        vals = tuple(float(p) for p in penalties)
    except (TypeError, ValueError):
        raise ConfigError(f"penalties must be a list of numbers >= 1, e.g. [3, 1.5]; got {penalties!r}"
                          ) from None
    if not all(math.isfinite(v) and v >= 1 for v in vals):
        raise ConfigError(f"penalties must be finite factors >= 1, got {penalties!r}")
    return vals


@dataclass
class GridConfig(PluginConfig):
    """The planning grid's parameters (every grid-graph planner has them)."""

    nodes_x: int | None = hp(100, "grid columns (at least 2; at most the raster's width)")
    nodes_y: int | None = hp(None, "grid rows (default: round(nodes_x * height / width))")
    spacing_deg: float | None = hp(None, "grid spacing in degrees, instead of nodes_x / nodes_y")
    connect_cells: int = hp(2, "start and goal connect to the nearest node with a clear straight "
                               "segment within this many grid cells (>= 1)")

    def __post_init__(self) -> None:
        if self.nodes_x is not None:
            self.nodes_x = int_param("nodes_x", self.nodes_x)
        if self.nodes_y is not None:
            self.nodes_y = int_param("nodes_y", self.nodes_y)
        if self.spacing_deg is not None:
            check_spacing(self.spacing_deg)
        elif self.nodes_x is None:
            raise ConfigError("give nodes_x or spacing_deg for the planning grid")
        value = self.connect_cells
        self.connect_cells = int_param("connect_cells", value)
        if self.connect_cells < 1:
            raise ConfigError(f"connect_cells must be >= 1, got {value!r}")


@dataclass(eq=False)
class PlanningGraph:
    """Water nodes of a grid over a map and their in-water 8-neighbour edges."""

    geomap: GeoMap
    ny: int
    nx: int
    grid_rows: np.ndarray  # (ny,) pixel row of grid row iy
    grid_cols: np.ndarray  # (nx,) pixel column of grid column ix
    grid_to_node: np.ndarray  # (ny, nx) int32 node id, -1 where the grid point is on land
    node_iy: np.ndarray  # (n,) grid row of each node
    node_ix: np.ndarray  # (n,) grid column of each node
    lonlat: np.ndarray  # (n, 2) node coordinates (pixel centres)
    src: np.ndarray  # (m,) directed edges, both directions present
    dst: np.ndarray
    length: np.ndarray  # (m,) degrees
    land_ring: np.ndarray  # (n,) Chebyshev grid distance to the nearest land grid point
    components: np.ndarray  # (n,) connected-component label

    @property
    def n_nodes(self) -> int:
        return int(self.lonlat.shape[0])

    @property
    def n_edges(self) -> int:
        """Undirected edges."""
        return int(self.src.size // 2)

    @classmethod
    def build(cls, geomap: GeoMap, nodes_x: int | None = 100, nodes_y: int | None = None,
              spacing_deg: float | None = None) -> PlanningGraph:
        ny, nx = grid_shape(geomap, nodes_x, nodes_y, spacing_deg)
        h, w = geomap.shape
        rows = ((2 * np.arange(ny) + 1) * h) // (2 * ny)
        cols = ((2 * np.arange(nx) + 1) * w) // (2 * nx)
        grid_water = ~geomap.land[np.ix_(rows, cols)]
        grid_to_node = np.full((ny, nx), -1, dtype=np.int32)
        node_iy, node_ix = np.nonzero(grid_water)
        grid_to_node[node_iy, node_ix] = np.arange(node_iy.size, dtype=np.int32)
        lon, lat = geomap.index_to_lonlat(rows[node_iy], cols[node_ix])
        lonlat = np.column_stack([lon, lat]).astype(float)

        src_l, dst_l = [], []
        for diy, dix in _FORWARD:
            iy2, ix2 = node_iy + diy, node_ix + dix
            ok = (iy2 >= 0) & (iy2 < ny) & (ix2 >= 0) & (ix2 < nx)
            a = np.flatnonzero(ok)
            b = grid_to_node[iy2[ok], ix2[ok]]
            keep = b >= 0
            a, b = a[keep], b[keep]
            r0, c0 = rows[node_iy[a]] + 0.5, cols[node_ix[a]] + 0.5
            r1, c1 = rows[node_iy[b]] + 0.5, cols[node_ix[b]] + 0.5
            clear = segments_clear_px(land_raster(geomap), r0, c0, r1, c1)
            src_l.append(a[clear])
            dst_l.append(b[clear])
        a = np.concatenate(src_l).astype(np.int32)
        b = np.concatenate(dst_l).astype(np.int32)
        src, dst = np.concatenate([a, b]), np.concatenate([b, a])
        length = np.hypot(*(lonlat[src] - lonlat[dst]).T)

        padded = np.zeros((ny + 2, nx + 2), dtype=bool)  # outside the grid counts as land
        padded[1:-1, 1:-1] = grid_water
        ring = distance_transform_cdt(padded, metric="chessboard")[1:-1, 1:-1]
        n = node_iy.size
        adj = sp.csr_matrix((np.ones(src.size), (src, dst)), shape=(n, n))
        _, comp = connected_components(adj, directed=False)
        return cls(geomap, ny, nx, rows, cols, grid_to_node, node_iy, node_ix, lonlat,
                   src, dst, length, ring[node_iy, node_ix].astype(np.int32), comp.astype(np.int32))

    # -- weights ---------------------------------------------------------------------------
    def land_factors(self, penalties: Sequence[float] = ()) -> np.ndarray:
        """Per node, the weight factor of edges *into* it: ``penalties[k - 1]`` when the
        nearest land grid point is ``k`` grid steps away (Chebyshev; the grid edge counts as
        land), else 1."""
        f = np.ones(self.n_nodes)
        for k, factor in enumerate(penalties, start=1):
            f[self.land_ring == k] = factor
        return f

    def weights(self, penalties: Sequence[float] = ()) -> np.ndarray:
        """Directed edge weights: ``length(a, b) * land_factors(penalties)[b]``."""
        if not penalties:
            return self.length.copy()
        return self.length * self.land_factors(penalties)[self.dst]

    def matrix(self, penalties: Sequence[float] = (), transpose: bool = False) -> sp.csr_matrix:
        """The weighted adjacency matrix (``transpose=True``: edges reversed)."""
        w = self.weights(penalties)
        a, b = (self.dst, self.src) if transpose else (self.src, self.dst)
        return sp.csr_matrix((w, (a, b)), shape=(self.n_nodes, self.n_nodes))

    # -- connecting arbitrary points ---------------------------------------------------------
    def _window(self, iy0: int, ix0: int, cells: int) -> list[tuple[int, float, float]]:
        key = (iy0, ix0, cells)
        cache = self.__dict__.setdefault("_windows", {})
        cand = cache.get(key)
        if cand is None:
            g2n, rows, cols = self.grid_to_node, self.grid_rows, self.grid_cols
            cand = []
            for iy in range(max(iy0 - cells + 1, 0), min(iy0 + cells + 1, self.ny)):
                for ix in range(max(ix0 - cells + 1, 0), min(ix0 + cells + 1, self.nx)):
                    node = int(g2n[iy, ix])
                    if node >= 0:
                        cand.append((node, float(rows[iy]) + 0.5, float(cols[ix]) + 0.5))
            cache[key] = cand
        return cand

    def visible_nodes(self, lon: float, lat: float, cells: int = 2) -> Iterator[int]:
        """Nodes in the ``2 cells x 2 cells`` grid window around a point whose straight
        segment from the point stays in water, nearest first (checked lazily)."""
        raster = land_raster(self.geomap)
        row, col = raster.pixel(lon, lat)
        fx = col * self.nx / raster.w - 0.5
        fy = row * self.ny / raster.h - 0.5
        cand = self._window(math.floor(fy), math.floor(fx), cells)
        d2 = [(rr - row) ** 2 + (cc - col) ** 2 for _, rr, cc in cand]
        clear = raster.segment_clear
        if not d2:
            return
        i = d2.index(min(d2))  # usually the nearest node is in sight: no sort needed
        node, rr, cc = cand[i]
        if clear(row, col, rr, cc):
            yield node
        for _, j in sorted(zip(d2, range(len(d2)))):
            if j != i:
                node, rr, cc = cand[j]
                if clear(row, col, rr, cc):
                    yield node
