"""AIS traffic (harness/ais/__init__.py): layouts, cleaning report, resampling, NMEA, synthetic traffic, CLI."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from harness.ais.data import (
    KNOT_DEG_LAT_PER_S,
    SYNTHETIC_MMSI,
    AISData,
    distance_nm,
    knots_to_deg_per_s,
)
from harness.ais.readers import read_ais, read_ais_csv, write_ais_csv
from harness.ais.synth import synthetic_traffic
from harness.ais.tracks import Tracks, clean_ais, load_traffic, resample_tracks
from harness.cli import main
from harness.errors import ConfigError, HarnessError
from harness.maps import GeoMap

# a 20 x 20 px test map, 0.001 deg/px: water except a land block in the north-east corner
LAND = np.zeros((20, 20), bool)
LAND[:5, 15:] = True
GEO = GeoMap(LAND, (-63.60, -63.58, 44.60, 44.62), 0.001, "test-sea")


def write(tmp_path, text: str, name: str = "ais.csv"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


# -- layouts --------------------------------------------------------------------------

LAYOUTS = {
    "harness": ("mmsi,time,lon,lat,sog,cog\n"
                "316000001,2020-01-01T00:00:00Z,-63.595,44.605,10,45\n"
                "316000001,2020-01-01T00:01:00Z,-63.594,44.606,10,45\n"),
    "authors": ("mmsi,event_time,x,y,sog,cog\n"
                "316000001,2020-01-01T00:00:00.000Z,-63.595,44.605,10,45\n"
                "316000001,2020-01-01T00:01:00.000Z,-63.594,44.606,10,45\n"),
    "marinecadastre": (
        "MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,IMO,CallSign,VesselType,Status,"
        "Length,Width,Draft,Cargo,TransceiverClass\n"
        "316000001,2020-01-01T00:00:00,44.605,-63.595,10.0,45.0,44,FERRY,,CX,60,0,50,12,3,,A\n"
        "316000001,2020-01-01T00:01:00,44.606,-63.594,10.0,45.0,44,FERRY,,CX,60,0,50,12,3,,A\n"),
    "plain": ("mmsi,time,lon,lat\n"
              "316000001,1577836800,-63.595,44.605\n"
              "316000001,1577836860,-63.594,44.606\n"),
}


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_layouts_read_the_same_reports(tmp_path, layout):
    d = read_ais(write(tmp_path, LAYOUTS[layout]))
    assert d.report.format == layout
    assert d.mmsi.tolist() == [316000001, 316000001]
    assert d.time.tolist() == [1577836800.0, 1577836860.0]
    assert d.positions.tolist() == [[-63.595, 44.605], [-63.594, 44.606]]
    if layout != "plain":
        assert d.sog.tolist() == [10.0, 10.0] and d.cog.tolist() == [45.0, 45.0]
    else:
        assert np.isnan(d.sog).all()
    assert d.report.rows == 2 and d.report.kept == 2 and d.report.dropped_total == 0


# -- bad rows: counted, never fatal --------------------------------------------------

BAD = """\
mmsi,time,lon,lat,sog,cog
316000001,2020-01-01T00:00:00Z,-63.595,44.605,10,0
316000001,2020-01-01T00:00:30Z,-63.595,44.6055,10,0
316000001,2020-01-01T00:00:30Z,-63.590,44.6100,10,0
316000001,2020-01-01T00:01:00Z,-63.595,44.6060,10,0
316000001,2020-01-01T00:01:30Z,-63.581,44.6195,10,0
316000001,2020-01-01T00:02:00Z,-63.595,44.6070,10,0
316000001,2020-01-01T00:30:00Z,-63.595,44.6080,10,0
316000001,2020-01-01T00:30:30Z,-63.595,44.6085,10,0
316000002,2020-01-01T00:00:00Z,-63.650,44.600,3,
316000002,2020-01-01T00:00:10Z,-63.599,44.601,3,
316000002,2020-01-01T00:00:20Z,-63.598,44.601,3,
abc,2020-01-01T00:00:00Z,-63.59,44.61,,
0,2020-01-01T00:00:00Z,-63.59,44.61,,
-5,2020-01-01T00:00:00Z,-63.59,44.61,,
1234567890,2020-01-01T00:00:00Z,-63.59,44.61,,
12.5,2020-01-01T00:00:00Z,-63.59,44.61,,
316000003,not-a-time,-63.59,44.61,,
316000003,,-63.59,44.61,,
316000003,2020-01-01T00:00:00Z,181,91,,
316000003,2020-01-01T00:00:01Z,0,0,,
316000003,2020-01-01T00:00:02Z,,44.61,,
316000003,2020-01-01T00:00:03Z,-63.59,95,,
316000003,2020-01-01T00:00:04Z,east,44.61,,
316000004,2020-01-01T00:00:00Z,-63.59,44.61,1,2,3,4,5
"""


def test_every_kind_of_bad_row_is_counted(tmp_path):
    d = read_ais(write(tmp_path, BAD))
    r = d.report
    assert r.rows == 24
    assert r.dropped == {"unparseable": 1, "bad_mmsi": 5, "bad_time": 2, "bad_position": 5,
                         "duplicate": 1}
    assert r.kept == len(d) == 10 and d.dropped == 14
    assert set(d.vessels.tolist()) == {316000001, 316000002}
    # the first of two reports with the same vessel and time wins
    i = np.flatnonzero((d.mmsi == 316000001) & (d.time == 1577836830.0))
    assert d.lat[i].tolist() == [44.6055]
    assert "14 dropped" in str(r) and "5 bad mmsi" in str(r)

    c = clean_ais(d, GEO, max_speed_kn=50.0)
    rc = c.report
    assert rc.dropped["outside_map"] == 1  # 316000002 at lon -63.65
    assert rc.dropped["on_land"] == 1  # 316000001 in the land corner
    assert "jump" not in rc.dropped
    assert len(c) == 8 and rc.kept == 8 and d.report.kept == 10  # the input is not changed
    # a report far away 30 s later is a jump (10 km in 30 s)
    j = clean_ais(d, None, max_speed_kn=50.0)
    assert j.report.dropped["jump"] == 2 and j.report.dropped.get("outside_map") is None
    assert j.track(316000002).lon.tolist() == [-63.599, -63.598]  # the first report was the outlier

    tr = resample_tracks(c, 30.0, max_gap_s=600.0)
    assert tr.report.gaps == 1  # 00:02 -> 00:30
    assert tr.report.tracks == len(tr) == 2
    assert tr.report.short_tracks == 1  # 316000002: 00:00:10-00:00:20 holds no 30 s step
    tr = resample_tracks(c, 10.0, max_gap_s=600.0)
    assert tr.report.tracks == 3 and tr.report.short_tracks == 0
    assert sorted(tr.mmsi.tolist()) == [316000001, 316000001, 316000002]


def test_no_usable_rows_and_unreadable_files_are_clear_errors(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        read_ais(tmp_path / "nope.csv")
    with pytest.raises(ConfigError, match="empty"):
        read_ais(write(tmp_path, ""))
    with pytest.raises(ConfigError, match="no usable position reports"):
        read_ais(write(tmp_path, "mmsi,time,lon,lat\n"))
    with pytest.raises(ConfigError, match="no usable position reports.*bad position"):
        read_ais(write(tmp_path, "mmsi,time,lon,lat\n1,0,500,500\n2,1,,\n"))
    with pytest.raises(ConfigError, match="no column for time"):
        read_ais(write(tmp_path, "mmsi,lon,lat\n1,2,3\n"))
    bad = tmp_path / "bin.csv"
    bad.write_bytes(b"\xff\xfe\x00\x01garbage\x00")
    with pytest.raises(HarnessError):
        read_ais(bad)
    d = read_ais(write(tmp_path, "mmsi,time,lon,lat\n1,0,-70,44.6\n"))
    with pytest.raises(ConfigError, match="no usable position reports on map 'test-sea'"):
        clean_ais(d, GEO)
    with pytest.raises(ConfigError, match="covers a whole time step"):
        resample_tracks(read_ais(write(tmp_path, "mmsi,time,lon,lat\n1,1,-63.59,44.61\n"
                                                  "1,2,-63.59,44.61\n")), 60.0)


# -- resampling ---------------------------------------------------------------------


def test_resampling_interpolates_linearly_in_time(tmp_path):
    p = write(tmp_path, "mmsi,time,lon,lat\n"
                        "7,0,-63.5950,44.6050\n"
                        "7,100,-63.5850,44.6150\n"
                        "7,130,-63.5850,44.6180\n"
                        "8,45,-63.5900,44.6100\n"
                        "8,85,-63.5900,44.6140\n")
    tr = resample_tracks(read_ais(p), 20.0)
    assert isinstance(tr, Tracks) and tr.t0 == 0.0 and tr.time_step == 20.0
    i7, i8 = int(np.flatnonzero(tr.mmsi == 7)[0]), int(np.flatnonzero(tr.mmsi == 8)[0])
    assert tr.start[i7] == 0 and tr.length[i7] == 7  # t = 0, 20, ..., 120
    np.testing.assert_allclose(tr.track(i7)[:6, 0], -63.595 + 0.0001 * np.arange(0, 101, 20))
    np.testing.assert_allclose(tr.track(i7)[6], [-63.585, 44.617])  # 2/3 of the way to 130 s
    assert tr.start[i8] == 3 and tr.length[i8] == 2  # t = 60, 80
    np.testing.assert_allclose(tr.track(i8)[:, 1], [44.6115, 44.6135])
    np.testing.assert_allclose(tr.times(i8), [60.0, 80.0])
    assert tr.counts().tolist() == [1, 1, 1, 2, 2, 1, 1]
    assert sorted(tr.present(3).tolist()) == sorted([i7, i8])
    np.testing.assert_allclose(tr.positions(4, np.array([i8])), [[-63.59, 44.6135]])


def test_units_knots_to_degrees():
    east, north = knots_to_deg_per_s(1.0, 0.0)
    assert north == pytest.approx(1 / 216_000) and east == pytest.approx(1 / 216_000)
    east, north = knots_to_deg_per_s(10.0, 60.0)
    assert north == pytest.approx(10 * KNOT_DEG_LAT_PER_S)
    assert east == pytest.approx(2 * north)  # cos(60 deg) = 1/2
    assert distance_nm(0.0, 0.0, 0.0, 1.0) == pytest.approx(60.0)  # 1 deg latitude = 60 nm


# -- NMEA ---------------------------------------------------------------------------


def _checksum(body: str) -> str:
    cs = 0
    for ch in body:
        cs ^= ord(ch)
    return f"{cs:02X}"


def test_nmea_sentences_with_every_kind_of_bad_line(tmp_path):
    pytest.importorskip("pyais")
    from pyais.encode import encode_dict

    from harness.ais.readers import iter_sentences

    src = AISData(np.array([316000001, 316000001, 316000002], np.int64),
                  np.array([1551967496.0, 1551967526.0, 1551967500.0]),
                  np.array([-63.5685, -63.5690, -63.5712]), np.array([44.6553, 44.6560, 44.6601]),
                  np.array([10.2, 10.4, 3.0]), np.array([90.5, 91.0, 180.0]))
    good = list(iter_sentences(src))
    s0 = encode_dict({"type": 1, "mmsi": 316000003, "lon": -63.57, "lat": 44.65},
                     talker_id="AI", sentence_type="VDM")[0]
    s1 = encode_dict({"type": 18, "mmsi": 316000004, "lon": -63.58, "lat": 44.64, "speed": 4.0},
                     talker_id="AI", sentence_type="VDM")[0]
    static = encode_dict({"type": 5, "mmsi": 316000001, "shipname": "FERRY"},
                         talker_id="AI", sentence_type="VDM")
    na = encode_dict({"type": 1, "mmsi": 316000005, "lon": 181.0, "lat": 91.0},
                     talker_id="AI", sentence_type="VDM")[0]
    broken = good[0][:-2] + ("00" if not good[0].endswith("00") else "11")
    lines = [
        *good,
        f"2019-03-07T14:05:00Z {s0}",  # leading ISO time
        f"{s1},1551967510",  # trailing unix time
        *(f"\\c:1551967496*{_checksum('c:1551967496')}\\{s}" for s in static),  # 2 fragments
        s0,  # no time at all
        broken,  # bad checksum
        "this is not nmea",
        f"\\c:1551967497*{_checksum('c:1551967497')}\\{na}",  # position not available
        good[0],  # the same report again
    ]
    p = tmp_path / "feed.nmea"
    p.write_text("\n".join(lines) + "\n")
    d = read_ais(p)
    r = d.report
    assert r.format == "nmea"
    assert r.rows == len(lines)
    assert r.dropped == {"not_position": 1, "no_time": 1, "bad_checksum": 1, "unparseable": 1,
                         "bad_position": 1, "duplicate": 1}
    assert len(d) == 5 and sorted(set(d.mmsi.tolist())) == [316000001, 316000002, 316000003,
                                                             316000004]
    f = d.track(316000001)
    np.testing.assert_allclose(f.positions, src.positions[:2], atol=2e-6)  # 1/10000 minute
    assert f.time.tolist() == [1551967496.0, 1551967526.0]
    np.testing.assert_allclose(f.sog, [10.2, 10.4])
    assert d.track(316000003).time.tolist() == [1551967500.0]
    assert d.track(316000004).time.tolist() == [1551967510.0]
    assert read_ais(p, format="nmea").report.as_dict() == r.as_dict()


def test_nmea_without_any_time_is_a_clear_error(tmp_path):
    pytest.importorskip("pyais")
    p = tmp_path / "bare.txt"
    p.write_text("!AIVDM,1,1,,A,13HOI:0P0000VOHLCnHQKwvL05Ip,0*23\n"
                 "!AIVDM,1,1,,B,177KQJ5000G?tO`K>RA1wUbN0TKH,0*5C\n")
    with pytest.raises(ConfigError, match="carry no time"):
        read_ais(p)


# -- synthetic traffic --------------------------------------------------------------


@pytest.fixture(scope="module")
def halifax():
    from harness.maps import load_map

    return load_map("halifax")


def test_synthetic_traffic_sails_water_at_realistic_speeds(halifax, tmp_path):
    d = synthetic_traffic(halifax, 8, 1800.0, seed=3, report_interval=10.0)
    assert d.meta["synthetic"] and "SYNTHETIC" in d.report.notes[0]
    assert set(d.vessels.tolist()) == set(range(SYNTHETIC_MMSI, SYNTHETIC_MMSI + 8))
    assert not halifax.is_land(d.lon, d.lat).any()
    same = d.mmsi[1:] == d.mmsi[:-1]
    kn = distance_nm(d.lon[:-1], d.lat[:-1], d.lon[1:], d.lat[1:])[same] / (np.diff(d.time)[same] / 3600)
    assert kn.max() <= 15.0 * (1 + 1e-6)  # along the path; a chord across a turn is shorter
    assert 5.0 <= np.median(kn) <= 15.0
    assert ((d.sog >= 5.0) & (d.sog <= 15.0)).all()
    again = synthetic_traffic(halifax, 8, 1800.0, seed=3, report_interval=10.0)
    assert np.array_equal(again.positions, d.positions)
    other = synthetic_traffic(halifax, 8, 1800.0, seed=4, report_interval=10.0)
    assert not np.array_equal(other.positions[:10], d.positions[:10])
    # round trip through the CSV layout
    path = write_ais_csv(d, tmp_path / "synth.csv")
    back = read_ais_csv(path)
    assert back.report.format == "harness" and back.meta.get("synthetic")
    np.testing.assert_allclose(back.positions, d.positions, atol=1e-7)
    np.testing.assert_allclose(back.time, d.time, atol=1e-3)
    tracks = load_traffic(path, halifax, 20.0)
    assert len(tracks) == 8 and tracks.counts().max() == 8
    assert tracks.report.dropped_total == 0


@pytest.mark.reference
def test_reference_ferry_traffic(reference_data, halifax):
    path = reference_data / "ais" / "ais_ferry_simple.csv"
    tracks = load_traffic(path, halifax, 20.0)
    r = tracks.report
    assert r.rows == 50 and r.format == "authors"
    assert r.kept + r.dropped_total == 50
    assert r.dropped.get("on_land", 0) > 0  # the ferry docks: its berths are land on the raster
    assert set(r.dropped) <= {"on_land", "outside_map", "jump"}
    assert len(tracks) >= 1 and set(tracks.mmsi.tolist()) == {316038739}
    assert r.gaps >= 1  # reports minutes to an hour apart
    assert (tracks.length >= 1).all()
    lon_min, lon_max, lat_min, lat_max = halifax.bbox
    p = tracks.lonlat
    assert ((p[:, 0] > lon_min) & (p[:, 0] < lon_max) & (p[:, 1] > lat_min)
            & (p[:, 1] < lat_max)).all()


# -- CLI ----------------------------------------------------------------------------


def test_cli_synth_show_check(tmp_path, capsys):
    out = tmp_path / "traffic.csv"
    assert main(["ais", "synth", "--map", "halifax", "--vessels", "5", "--duration", "600",
                 "--out", str(out)]) == 0
    assert "SYNTHETIC traffic, 5 vessels" in capsys.readouterr().out
    assert out.read_text().startswith("mmsi,time,lon,lat,sog,cog\n900000001,2020-01-01T00:00:00")
    png = tmp_path / "traffic.png"
    assert main(["ais", "show", str(out), "--map", "halifax", "--out", str(png), "--raw"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = capsys.readouterr().out
    assert "5 tracks" in text and "SYNTHETIC" in text
    assert main(["ais", "check", str(out), "--map", "halifax"]) == 0
    assert "at most 5 vessels at once" in capsys.readouterr().out
    assert main(["ais", "check", str(tmp_path / "missing.csv"), "--map", "halifax"]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["ais", "synth", "--map", "halifax", "--speed", "fast", "--out", str(out)]) == 2
    assert main(["ais", "check", str(out), "--map", "toy-horizontal"]) == 2
    assert "grid-world" in capsys.readouterr().err


def _off_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance (degrees) of each point to the polyline ``line``."""
    a, b = line[:-1][None], line[1:][None]
    p = points[:, None]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-30), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1).min(1)


@pytest.mark.parametrize("pattern, n_lanes", [("head-on", 1), ("crossing", 2), ("lanes", 3)])
def test_synthetic_flow_patterns_sail_fixed_lanes_both_ways(halifax, pattern, n_lanes):
    d = synthetic_traffic(halifax, 12, 1800.0, seed=3, report_interval=20.0, pattern=pattern)
    assert pattern in d.source and "flows on fixed planner lanes" in d.report.notes[0]
    lanes = [np.asarray(x) for x in d.meta["lanes"]]
    assert len(lanes) == n_lanes and len(d.vessels) == 12
    assert not halifax.is_land(d.lon, d.lat).any()
    diag = np.hypot(np.diff(halifax.bbox[:2])[0], np.diff(halifax.bbox[2:])[0])
    for lane in lanes:  # a lane is at least a third of the map's diagonal end to end
        assert np.hypot(*(lane[-1] - lane[0])) >= diag / 3 - 1e-9
    for k, m in enumerate(d.vessels.tolist()):
        pts = d.positions[d.mmsi == m]
        assert _off_polyline(pts, lanes[k % n_lanes]).max() < 1e-9  # on its own lane
        if n_lanes > 1:
            assert _off_polyline(pts, lanes[(k + 1) % n_lanes]).max() > 1e-4  # not the other's
    assert 5.0 <= d.sog.min() and d.sog.max() <= 15.0
    if pattern == "head-on":  # every other vessel the other way along the one lane
        lane = lanes[0]
        seg = np.linalg.norm(np.diff(lane, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg)])

        def along(p):  # arc length of the lane's point nearest p
            a, b = lane[:-1], lane[1:]
            t = np.clip(((p - a) * (b - a)).sum(1) / np.maximum(seg ** 2, 1e-30), 0, 1)
            k = int(np.argmin(np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1)))
            return cum[k] + t[k] * seg[k]

        ways = [np.sign(along(pts[1]) - along(pts[0]))
                for pts in (d.positions[d.mmsi == m] for m in d.vessels[:6].tolist())]
        assert ways[0::2].count(ways[0]) >= 2 and ways[1::2].count(-ways[0]) >= 2


def test_bad_synthetic_pattern(halifax):
    from harness.errors import ConfigError

    with pytest.raises(ConfigError, match="traffic pattern must be one of"):
        synthetic_traffic(halifax, 2, 600.0, pattern="zigzag")
