"""AIS CSV reader (harness/ais/__init__.py)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.ais.data import AISData
from harness.ais.readers import load_ais, read_ais_csv
from harness.errors import ConfigError


def write(tmp_path, text: str, name: str = "ais.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_harness_layout_sorted(tmp_path):
    p = write(tmp_path, "mmsi,time,lon,lat,sog,cog\n"
                        "2,2020-01-01T00:00:10Z,-63.5,44.6,3.5,90\n"
                        "1,2020-01-01T00:00:05Z,-63.6,44.7,,\n"
                        "1,2020-01-01T00:00:00Z,-63.61,44.71,1,2\n")
    d = read_ais_csv(p)
    assert len(d) == 3 and d.dropped == 0
    assert d.mmsi.tolist() == [1, 1, 2]
    assert d.time.tolist() == [1577836800.0, 1577836805.0, 1577836810.0]
    assert d.positions.tolist() == [[-63.61, 44.71], [-63.6, 44.7], [-63.5, 44.6]]
    assert np.isnan(d.sog[1]) and d.sog[2] == 3.5
    assert d.vessels.tolist() == [1, 2]
    assert len(d.track(1)) == 2 and len(d.track(3)) == 0


def test_authors_layout_numeric_time_and_bad_rows(tmp_path):
    p = write(tmp_path, "MMSI,event_time,x,y,sog,cog\n"
                        "5,100,-63.5,44.6,,\n"
                        "5,50,-63.4,44.5,,\n"
                        "5,60,,44.5,,\n"
                        "5,70,-300,44.5,,\n")
    d = read_ais_csv(p)
    assert len(d) == 2 and d.dropped == 2
    assert d.time.tolist() == [50.0, 100.0]
    assert d.meta["columns"]["lon"] == "x"


def test_in_bbox(tmp_path):
    p = write(tmp_path, "mmsi,time,longitude,latitude\n1,0,-63.5,44.6\n1,1,-60,44.6\n")
    d = read_ais_csv(p)
    assert len(d.in_bbox((-63.69, -63.49, 44.58, 44.73))) == 1


@pytest.mark.parametrize("text,match", [
    ("mmsi,lon,lat\n1,2,3\n", "time"),
    ("a,b\n1,2\n", "mmsi"),
    ("mmsi,time,lon,lat\n1,yesterday-ish,2,3\n", "time"),
])
def test_bad_files(tmp_path, text, match):
    with pytest.raises(ConfigError, match=match):
        read_ais_csv(write(tmp_path, text))


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        read_ais_csv(tmp_path / "nope.csv")


def test_load_ais_sources(tmp_path):
    arr = np.array([[-63.5, 44.6], [-63.4, 44.65]])
    d = load_ais(arr)
    assert isinstance(d, AISData) and np.array_equal(d.positions, arr)
    assert load_ais(d) is d
    with pytest.raises(ConfigError):
        load_ais(np.zeros((3, 3)))


@pytest.mark.reference
def test_reference_ferry(reference_data):
    d = read_ais_csv(reference_data / "ais" / "ais_ferry_simple.csv")
    assert len(d) == 50 and d.dropped == 0
    assert d.vessels.tolist() == [316038739]
    assert np.isnan(d.sog).all() and np.isnan(d.cog).all()
    assert (np.diff(d.time) >= 0).all()
    lon_min, lon_max, lat_min, lat_max = -63.69, -63.49, 44.58, 44.73  # Halifax
    assert ((d.lon > lon_min) & (d.lon < lon_max) & (d.lat > lat_min) & (d.lat < lat_max)).all()
    # 2019-03-07T14:04:56.467Z
    assert d.time[0] == pytest.approx(1551967496.467)
