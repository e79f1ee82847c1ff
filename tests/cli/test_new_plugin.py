"""`harness new-plugin`: the skeleton of every kind parses, is ruff-clean, declares its entry
point, and its plugin class passes the harness.testing check (imported directly, no install)."""

from __future__ import annotations

import ast
import importlib
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from harness.cli import main
from harness.cli.new_plugin import names
from harness.kinds import KINDS
from harness.testing import check_plugin


def _ruff() -> list[str] | None:
    exe = Path(sys.executable).with_name("ruff")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("ruff")
    return [found] if found else None


@pytest.mark.parametrize("kind", list(KINDS))
def test_skeleton_is_valid_and_conforms(kind, tmp_path, monkeypatch, capsys):
    name = f"skel-{kind}"
    assert main(["new-plugin", kind, name, "--out", str(tmp_path)]) == 0
    n = names(kind, name)
    root = tmp_path / n["dist"]
    assert str(root) in capsys.readouterr().out
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())
    pkg = n["package"]
    assert files == sorted(["README.md", "pyproject.toml", f"src/{pkg}/__init__.py",
                            f"src/{pkg}/{kind}.py", "tests/conftest.py", f"tests/test_{pkg}.py",
                            *(["suite.yaml"] if kind == "agent" else [])])
    for py in root.rglob("*.py"):
        ast.parse(py.read_text(), filename=str(py))
    text = (root / "pyproject.toml").read_text()
    if sys.version_info >= (3, 11):
        meta = importlib.import_module("tomllib").loads(text)
        assert meta["project"]["name"] == n["dist"]
        assert meta["project"]["entry-points"]["harness"] == {name: pkg}
    assert f'[project.entry-points.harness]\n{name} = "{pkg}"' in text
    ruff = _ruff()
    if ruff is not None:
        out = subprocess.run([*ruff, "check", "--no-cache", str(root)], capture_output=True,
                             text=True, cwd=root)
        assert out.returncode == 0, out.stdout + out.stderr
    # import the package from src/ (as its conftest does) and run its hook and check
    monkeypatch.syspath_prepend(str(root / "src"))
    monkeypatch.syspath_prepend(str(root / "tests"))
    try:
        plugin = importlib.import_module(pkg)
        (cls,) = getattr(plugin, KINDS[kind])()
        assert cls.__name__ == n["cls"] and cls.name == name
        check_plugin(kind, cls)
        test_mod = importlib.import_module(f"test_{pkg}")
        test_mod.test_conforms()  # the generated test itself
        if kind == "agent":  # the skeleton learns: far above random on the grid in 200 plans
            test_mod.test_learns_on_the_grid()
            suite = (root / "suite.yaml").read_text()
            assert f"- {{name: {name}}}" in suite and "- {name: greedy}" in suite
    finally:
        for mod in [m for m in sys.modules if m == pkg or m.startswith(f"{pkg}.")
                    or m == f"test_{pkg}"]:
            del sys.modules[mod]


def test_names():
    n = names("agent", "wall-hugger")
    assert (n["dist"], n["package"], n["cls"]) == ("harness-wall-hugger", "harness_wall_hugger",
                                                  "WallHuggerAgent")
    assert names("map", "harness-foo-map")["dist"] == "harness-foo-map"
    assert names("map", "foo-map")["cls"] == "FooMap"
    assert names("planner", "x", dist="my-planners")["package"] == "my_planners"


@pytest.mark.parametrize("args, message", [
    (["agent", "Bad_Name"], "is not lowercase letters"),
    (["agent", "random"], "already exists"),
    (["planner", "ok-name", "--dist", "Bad Dist"], "distribution name"),
])
def test_bad_input_is_one_line(args, message, tmp_path, capsys):
    assert main(["new-plugin", *args, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_refuses_non_empty_folder_unless_forced(tmp_path, capsys):
    assert main(["new-plugin", "simplifier", "twice", "--out", str(tmp_path)]) == 0
    assert main(["new-plugin", "simplifier", "twice", "--out", str(tmp_path)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert main(["new-plugin", "simplifier", "twice", "--out", str(tmp_path), "--force"]) == 0


def test_unknown_kind_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["new-plugin", "widget", "x"])
    assert exc.value.code == 2
