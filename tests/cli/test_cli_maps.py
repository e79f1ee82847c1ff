"""``harness map export|show`` and the shared ``--param`` parser."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.cli import main
from harness.cli.common import parse_params, parse_value
from harness.errors import ConfigError
from harness.maps import load_map


def _export(tmp_path: Path, *args: str) -> tuple[int, Path]:
    out = tmp_path / "m.npz"
    return main(["map", "export", *args, "--out", str(out)]), out


def test_export_halifax_writes_the_arrays(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    rc, out = _export(tmp_path, "halifax", "--resolution", "0.0005")
    assert rc == 0 and "400 x 300" in capsys.readouterr().out
    with np.load(out, allow_pickle=False) as z:
        assert set(z.files) == {"land", "bbox", "resolution"}
        land, bbox, res = z["land"], z["bbox"], float(z["resolution"])
    assert land.dtype == bool and land.shape == (300, 400)
    assert bbox.tolist() == [-63.69, -63.49, 44.58, 44.73] and res == 0.0005
    assert land[0, 0] and not land[-1, -1], "row 0 is north: NW land, SE harbour mouth"
    assert np.array_equal(land, load_map("halifax", resolution=0.0005).land)
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"], "no temporary files left"


def test_export_montreal_has_water(tmp_path: Path) -> None:
    rc, out = _export(tmp_path, "montreal", "--param", "resolution=0.0005")
    assert rc == 0
    with np.load(out) as z:
        assert z["land"].shape == (400, 800) and 1 - z["land"].mean() >= 0.25


def test_export_gshhs_with_negative_bbox(tmp_path: Path) -> None:
    rc, out = _export(tmp_path, "gshhs", "--param", "bbox=-63.6,-63.5,44.6,44.7",
                      "--param", "resolution=1e-3")
    assert rc == 0
    with np.load(out) as z:
        assert z["land"].shape == (100, 100) and z["bbox"].tolist() == [-63.6, -63.5, 44.6, 44.7]


def test_export_overwrites_existing_file(tmp_path: Path) -> None:
    out = tmp_path / "m.npz"
    out.write_bytes(b"old")
    assert main(["map", "export", "toy-horizontal", "--out", str(out)]) == 0
    with np.load(out) as z:
        assert z["land"].shape == (10, 10) and float(z["resolution"]) == 1.0


@pytest.mark.parametrize("name", ["halifax", "toy-diagonal"])
def test_show_draws_a_png(name: str, tmp_path: Path) -> None:
    out = tmp_path / f"{name}.png"
    assert main(["map", "show", name, "--resolution" if name == "halifax" else "--dpi",
                 "0.001" if name == "halifax" else "50", "--out", str(out)]) == 0
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000


def _bad(argv: list[str], capsys: pytest.CaptureFixture, match: str) -> None:
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines[-1].startswith("harness: error:") and match in lines[-1], err


@pytest.mark.parametrize("args, match", [
    (["nope"], "unknown map 'nope'"),
    (["halifx"], "did you mean 'halifax'"),
    (["gshhs", "--param", "bbox=-63.5,-63.6,44.6,44.7"], "inverted"),
    (["gshhs", "--param", "bbox=-200,-63.6,44.6,44.7"], "out of range"),
    (["gshhs", "--param", "bbox=1,2"], "four"),
    (["gshhs"], "needs a bounding box"),
    (["halifax", "--resolution", "0"], "positive"),
    (["halifax", "--resolution", "-0.001"], "positive"),
    (["halifax", "--param", "resolution=abc"], "resolution must be a number"),
    (["halifax", "--resolution", "0.000001"], "exceeds the limit"),
    (["gshhs", "--param", "bbox=-63.3,-63.2,45.0,45.1", "--resolution", "0.001"], "no water"),
    (["halifax", "--param", "colour=red"], "no parameter 'colour'"),
    (["halifax", "--param", "resolution"], "not KEY=VALUE"),
    (["shapefile", "--param", "path=/no/such/file.shp"], "not found"),
    (["shapefile"], "needs a file"),
    (["image", "--param", "path=/no/such/file.png", "--param", "bbox=0,1,0,1"], "not found"),
    (["image", "--param", "path=x.npy"], "bounding box"),
    (["toy-horizontal", "--param", "seed=-3"], "seed"),
])
def test_export_bad_input_is_one_line_exit_2(args: list[str], match: str,
                                             capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    _bad(["map", "export", *args, "--out", str(tmp_path / "x.npz")], capsys, match)
    assert not (tmp_path / "x.npz").exists()


def test_unreadable_files_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    shp = tmp_path / "broken.shp"
    shp.write_bytes(b"\x00" * 100)
    _bad(["map", "export", "shapefile", "--param", f"path={shp}", "--param", "bbox=0,1,0,1",
          "--out", str(tmp_path / "a.npz")], capsys, "cannot read shapefile")
    png = tmp_path / "broken.png"
    png.write_bytes(b"\x89PNG not really")
    _bad(["map", "show", "image", "--param", f"path={png}", "--param", "bbox=0,1,0,1",
          "--out", str(tmp_path / "a.png")], capsys, "cannot read")


def test_unwritable_output_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    _bad(["map", "export", "toy-horizontal", "--out", str(blocker / "m.npz")], capsys, "cannot write")


def test_show_bad_dpi_and_missing_action(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _bad(["map", "show", "toy-horizontal", "--dpi", "0", "--out", str(tmp_path / "a.png")],
         capsys, "--dpi")
    with pytest.raises(SystemExit) as exc:
        main(["map"])
    assert exc.value.code == 2


# -- the --param parser -----------------------------------------------------------------
def test_parse_params_types() -> None:
    got = parse_params(["resolution=0.0005", "seed=3", "bbox=-63.6,-63.5,44.6,44.7",
                        "box=[-1, 2.5]", "flag=true", "name=halifax", "small=1e-4",
                        "neg=-2", "empty=", "path=C:/maps/a b.shp", "text=a: b: c"])
    assert got == {"resolution": 0.0005, "seed": 3, "bbox": "-63.6,-63.5,44.6,44.7",
                   "box": [-1, 2.5], "flag": True, "name": "halifax", "small": 1e-4,
                   "neg": -2, "empty": None, "path": "C:/maps/a b.shp", "text": "a: b: c"}
    assert parse_params(["a=1", "a=2"]) == {"a": 2}
    assert parse_params(None) == {}
    assert parse_value("!!python/object:os.system ls") == "!!python/object:os.system ls"


@pytest.mark.parametrize("item", ["noequals", "=1", "bad key=1", "1a=2"])
def test_parse_params_rejects_malformed(item: str) -> None:
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        parse_params([item])
