"""``harness new-plugin KIND NAME``: write the skeleton of a third-party plugin package.

The package has a ``pyproject.toml`` with the ``harness`` entry point, a plugin module with
the registry hook and a minimal working class of that kind, and a test that runs the
matching ``harness.testing`` check. ``pip install`` the folder and ``harness list`` shows it.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from string import Template

from harness.errors import ConfigError
from harness.kinds import KINDS, PLUGIN_KINDS

_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("new-plugin", help="write a plugin package skeleton (pyproject, module, test)",
                       description="Write the skeleton of a third-party plugin package: "
                                   "pyproject.toml with the entry point, a plugin module with a "
                                   "minimal class of KIND, and a harness.testing conformance test.",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness new-plugin agent my-agent   # writes ./harness-my-agent/\n  harness new-plugin map my-harbour --out ~/src   # writes ~/src/harness-my-harbour/")
    p.add_argument("kind", choices=list(KINDS), help="plugin kind")
    p.add_argument("name", help="plugin name: lowercase letters, digits and dashes, e.g. my-agent")
    p.add_argument("--out", default=".", metavar="DIR",
                   help="folder to create the package folder in (default: here)")
    p.add_argument("--dist", metavar="NAME",
                   help="distribution name (default: harness-NAME)")
    p.add_argument("--force", action="store_true", help="write into an existing non-empty folder")
    p.set_defaults(func=run)


def names(kind: str, name: str, dist: str | None = None) -> dict[str, str]:
    """Distribution, import package, class and module names for a new plugin."""
    if not _NAME.match(name):
        raise ConfigError(f"plugin name {name!r} is not lowercase letters, digits and single "
                          "dashes starting with a letter (e.g. 'my-agent')")
    dist = dist or (name if name.startswith("harness-") else f"harness-{name}")
    if not _NAME.match(dist):
        raise ConfigError(f"distribution name {dist!r} is not lowercase letters, digits and dashes")
    package = dist.replace("-", "_")
    words = "".join(w.capitalize() for w in name.split("-"))
    suffix = PLUGIN_KINDS[kind].class_suffix
    cls = words if words.endswith(suffix) else words + suffix
    if cls[0].isdigit():
        cls = "P" + cls
    return {"kind": kind, "name": name, "dist": dist, "package": package, "cls": cls,
            "module": kind, "hook": KINDS[kind], "check": PLUGIN_KINDS[kind].check}


def render(kind: str, name: str, dist: str | None = None) -> dict[str, str]:
    """Relative path -> file text of the skeleton (nothing is written)."""
    if kind not in KINDS:
        raise ConfigError(f"unknown plugin kind {kind!r}; kinds: {', '.join(KINDS)}")
    n = names(kind, name, dist)
    pkg = n["package"]

    def fill(template: str) -> str:
        return Template(_template(template)).substitute(n)

    return {
        "pyproject.toml": fill("pyproject.toml.tmpl"),
        "README.md": fill("README.md.tmpl"),
        f"src/{pkg}/__init__.py": fill("__init__.py.tmpl"),
        f"src/{pkg}/{n['module']}.py": fill(f"classes/{kind}.py.tmpl"),
        "tests/conftest.py": fill("conftest.py.tmpl"),
        f"tests/test_{pkg}.py": fill(f"tests/{kind}.py.tmpl"),
        **({"suite.yaml": fill("suite.yaml.tmpl")} if kind == "agent" else {}),
    }


def _template(rel: str) -> str:
    """A skeleton template shipped as package data (harness/templates/new_plugin/); the
    placeholders are $name, $dist, $package, $cls, $module, $hook, $check and $kind."""
    from importlib import resources

    return resources.files("harness").joinpath("templates/new_plugin", rel).read_text()


def write(kind: str, name: str, out: str | Path = ".", dist: str | None = None,
          force: bool = False) -> Path:
    """Write the skeleton under ``out/<dist>``; returns that folder."""
    files = render(kind, name, dist)
    n = names(kind, name, dist)
    from harness.registry import get_registry

    if name in get_registry().names(kind):
        info = get_registry().info(kind, name)
        article = "an" if kind[0] in "aeiou" else "a"
        raise ConfigError(f"{article} {kind} called {name!r} already exists ({info.distribution}); "
                          "plugin names must be unique within a kind, choose another")
    root = Path(out) / n["dist"]
    if root.exists() and any(root.iterdir()) and not force:
        raise ConfigError(f"{root} exists and is not empty; choose another --out or use --force")
    try:
        for rel, text in files.items():
            path = root / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    except OSError as exc:
        raise ConfigError(f"cannot write the skeleton to {root}: {exc.strerror or exc}") from None
    return root


def run(args: argparse.Namespace) -> int:
    root = write(args.kind, args.name, args.out, args.dist, args.force)
    n = names(args.kind, args.name, args.dist)
    print(f"wrote {args.kind} plugin {args.name!r} ({n['cls']} in "
          f"src/{n['package']}/{n['module']}.py) to {root}/")
    print("next:")
    print(f"  pip install -e {root}        # register it (entry point group 'harness')")
    print(f"  harness list --kind {args.kind}   # shows {args.name} from {n['dist']}")
    print(f"  pytest {root}/tests          # the harness.testing conformance check")
    if args.kind == "agent":
        print(f"  harness run {root}/suite.yaml   # a tiny suite: {args.name} beside random and greedy")
    return 0
