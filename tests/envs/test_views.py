"""Batched local views, padded rasters and disc stamps (harness/envs/views.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.envs import views
from harness.maps import GeoMap


def naive_view(raster: np.ndarray, r: int, c: int, size: int) -> np.ndarray:
    h = size // 2
    out = np.empty((size, size), raster.dtype)
    for i in range(size):
        for j in range(size):
            out[i, j] = raster[r - h + i, c - h + j]
    return out


def test_pad_raster():
    land = np.array([[True, False], [False, False]])
    p = views.pad_raster(land, 3)
    assert p.shape == (8, 8) and p.dtype == np.uint8
    assert (p[:3] == views.LAND).all() and (p[:, -3:] == views.LAND).all()
    assert p[3, 3] == views.LAND and p[3, 4] == views.WATER and p[4, 4] == views.WATER


@pytest.mark.parametrize("size", [1, 5, 51])
def test_local_views_match_naive(size):
    rng = np.random.default_rng(0)
    raster = rng.integers(0, 256, (120, 140), dtype=np.uint8)
    h = size // 2
    rows = rng.integers(h, 120 - h, 64)
    cols = rng.integers(h, 140 - h, 64)
    out = views.local_views(raster, rows, cols, size)
    assert out.shape == (64, size, size) and out.dtype == np.uint8
    for k in range(64):
        assert np.array_equal(out[k], naive_view(raster, rows[k], cols[k], size))
    # writing into a given buffer, with a precomputed window view
    buf = np.zeros_like(out)
    views.local_views(raster, rows, cols, size, windows=views.window_view(raster, size), out=buf)
    assert np.array_equal(buf, out)
    out[0, 0, 0] ^= 1  # a copy, not a view of the raster
    assert out[0, 0, 0] != raster[rows[0] - h, cols[0] - h]


def test_local_views_refuse_edges():
    raster = np.zeros((60, 60), np.uint8)
    with pytest.raises(ValueError, match="pad"):
        views.local_views(raster, [10], [30], 51)


def test_view_maker_lonlat():
    land = np.zeros((100, 120), bool)
    land[40:60, 50:70] = True
    gm = GeoMap(land, (10.0, 10.0 + 120 * 0.01, 50.0, 51.0), 0.01, "box")
    vm = views.ViewMaker(gm, size=21, pad=12)
    lon, lat = gm.index_to_lonlat(np.array([50, 0, 99]), np.array([60, 0, 119]))
    v = vm.views(lon, lat)
    assert v.shape == (3, 21, 21)
    assert v[0, 10, 10] == views.LAND  # centre of the land block
    assert (v[1][:10] == views.LAND).all() and v[1][10, 10] == views.WATER  # map corner
    rows, cols = vm.pixel(lon, lat)
    assert rows.tolist() == [62, 12, 111] and cols.tolist() == [72, 12, 131]
    with pytest.raises(ValueError):
        views.ViewMaker(gm, size=20)


@pytest.mark.parametrize("radius", [0.3, 0.95, 2.5, 5.0])
def test_disc_pixels_exact_and_rotation_symmetric(radius):
    rng = np.random.default_rng(1)
    ys, xs = rng.uniform(10, 20, 40), rng.uniform(10, 20, 40)
    rr, cc, owner = views.disc_pixels_many(ys, xs, radius)
    for k in range(40):
        got = set(zip(rr[owner == k].tolist(), cc[owner == k].tolist()))
        want = {(math.floor(ys[k]), math.floor(xs[k]))}
        for r in range(0, 40):
            for c in range(0, 40):
                dy = min(max(ys[k], r), r + 1) - ys[k]
                dx = min(max(xs[k], c), c + 1) - xs[k]
                if dy * dy + dx * dx < radius * radius:
                    want.add((r, c))
        assert got == want
    # rotating the centre by a quarter turn in a W-wide raster rotates the stamp
    W = 40
    for y, x in zip(ys, xs):
        r1, c1 = views.disc_pixels(y, x, radius)
        r2, c2 = views.disc_pixels(W - x, y, radius)
        assert set(zip((W - 1 - c1).tolist(), r1.tolist())) == set(zip(r2.tolist(), c2.tolist()))


def test_disc_stamp_close_to_exact():
    rng = np.random.default_rng(2)
    for _ in range(200):
        y, x = rng.uniform(5, 6, 2)
        r, c = views.disc_stamp(y + 10, x + 10, 2.5)
        r2, c2 = views.disc_pixels(y + 10, x + 10, 2.5)
        a, b = set(zip(r.tolist(), c.tolist())), set(zip(r2.tolist(), c2.tolist()))
        assert len(a ^ b) <= 2  # the snap moves the centre by at most 1/510 px
        flat = views.disc_stamp_flat(y + 10, x + 10, 2.5, 100)
        assert sorted(flat.tolist()) == sorted((r * 100 + c).tolist())
    # centres at pixel centres are exact
    r, c = views.disc_stamp(7.5, 9.5, 2.5)
    assert sorted(zip(r.tolist(), c.tolist())) == [(i, j) for i in range(5, 10) for j in range(7, 12)]
