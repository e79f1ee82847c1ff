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
                                   "minimal class of KIND, and a harness.testing conformance test.")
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
    sub = {k: Template(v).substitute(n) for k, v in _COMMON.items()}
    pkg = n["package"]
    return {
        "pyproject.toml": sub["pyproject"],
        "README.md": sub["readme"],
        f"src/{pkg}/__init__.py": sub["init"],
        f"src/{pkg}/{n['module']}.py": Template(_CLASSES[kind]).substitute(n),
        "tests/conftest.py": Template(_CONFTEST).substitute(n),
        f"tests/test_{pkg}.py": Template(_TESTS[kind]).substitute(n),
    }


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
    return 0


# -- templates ($name, $dist, $package, $cls, $module, $hook, $check, $kind) --------------

_COMMON = {
    "pyproject": '''\
[build-system]
requires = ["setuptools>=64"]
build-backend = "setuptools.build_meta"

[project]
name = "$dist"
version = "0.1.0"
description = "A vessel-harness $kind plugin: $name"
requires-python = ">=3.10"
dependencies = ["vessel-harness>=0.1"]

[project.optional-dependencies]
test = ["pytest>=7.4"]

# the harness finds plugins through this entry-point group
[project.entry-points.harness]
$name = "$package"

[tool.setuptools.packages.find]
where = ["src"]

[tool.pytest.ini_options]
testpaths = ["tests"]

[tool.ruff]
line-length = 100
target-version = "py310"

[tool.ruff.lint]
select = ["E", "F", "W", "I", "B", "UP", "SIM"]
ignore = ["E501", "B905"]

[tool.ruff.lint.isort]
known-first-party = ["$package"]
known-third-party = ["harness"]
''',
    "readme": '''\
# $dist

A vessel-harness $kind plugin: `$name` (class `$cls` in
`src/$package/$module.py`).

```sh
pip install -e .                 # registers the plugin (entry point group "harness")
harness list --kind $kind        # shows $name with distribution $dist
pytest                           # harness.testing.$check conformance check
```

See the harness's docs/plugins.md for the $kind protocol, capability flags and naming rules.
''',
    "init": '''\
"""$dist: the harness calls the hook below (found through the `harness` entry point)."""

from __future__ import annotations

from harness import hookimpl


@hookimpl
def $hook() -> list[type]:
    from $package.$module import $cls

    return [$cls]
''',
}

_CONFTEST = '''\
"""Run the tests from the source tree too: without the installed package, use src/."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

if importlib.util.find_spec("$package") is None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
'''

_TESTS = {
    "agent": '''\
"""The agent passes the harness's conformance check."""

from harness.testing import check_agent

from $package.agent import $cls


def test_conforms():
    check_agent($cls)
''',
    "map": '''\
"""The map passes the harness's conformance check."""

from harness.testing import check_map

from $package.map import $cls


def test_conforms():
    m = check_map($cls, expect_land=[(-63.5545, 44.6445)], expect_water=[(-63.59, 44.69)])
    assert m.shape == (100, 100)
''',
    "planner": '''\
"""The planner passes the harness's conformance check."""

from harness.testing import check_planner

from $package.planner import $cls


def test_conforms():
    check_planner($cls)
''',
    "simplifier": '''\
"""The simplifier passes the harness's conformance check."""

from harness.testing import check_simplifier

from $package.simplifier import $cls


def test_conforms():
    check_simplifier($cls)
    check_simplifier($cls, stride=1)
''',
    "augmentation": '''\
"""The augmentation passes the harness's conformance check."""

from harness.testing import check_augmentation

from $package.augmentation import $cls


def test_conforms():
    check_augmentation($cls)
''',
}

_CLASSES = {
    "agent": '''\
"""`$name`: an agent plugin (see harness.agent for the protocol the training loop uses)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from harness.agent import AgentConfig, BaseAgent, check_range, hp


@dataclass
class ${cls}Config(AgentConfig):
    # every hyper-parameter: a typed field with a default and a doc string
    repeat: int = hp(1, "steps to repeat each random action")

    def __post_init__(self) -> None:
        check_range("agent '$name'", "repeat", self.repeat, 1, None)


class $cls(BaseAgent):
    """Random actions, each repeated `repeat` steps (replace with your policy)."""

    name: ClassVar[str] = "$name"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": False}
    Config: ClassVar[type] = ${cls}Config

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: Any = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        self.last: Any = None
        self.left = 0

    def begin_episode(self) -> None:
        self.left = 0

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        # obs: uint8 (channels, height, width) local view, the vessel at the centre
        if self.left == 0:
            self.last, self.left = self.random_action(), self.config.repeat
        self.left -= 1
        return self.last

    # checkpoints: everything act() depends on (BaseAgent adds config and RNG state)
    def _state(self) -> dict[str, Any]:
        last = self.last if self.last is None or self.action_type == "discrete" else list(
            map(float, self.last))
        return {"last": last, "left": self.left}

    def _load_state(self, state: dict[str, Any]) -> None:
        last = state["last"]
        if last is not None and self.action_type == "continuous":
            last = np.asarray(last, dtype=np.float32)
        self.last, self.left = last, int(state["left"])
''',
    "map": '''\
"""`$name`: a map plugin (see harness.maps: row 0 is north, column 0 west)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from harness.maps import GeoMap, MapSource, check_bbox, raster_shape


class $cls(MapSource):
    """A square basin with an island (replace build() with your data source)."""

    name: ClassVar[str] = "$name"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}

    def __init__(self, bbox: Any = "-63.60,-63.50,44.60,44.70", resolution: float = 0.001):
        self.bbox = check_bbox(bbox)  # one-line ConfigError on bad input
        self.shape = raster_shape(self.bbox, resolution)
        self.resolution = float(resolution)

    def build(self) -> GeoMap:
        h, w = self.shape
        land = np.ones((h, w), dtype=bool)  # True = land
        land[h // 20:h - h // 20, w // 20:w - w // 20] = False  # the basin
        rr, cc = np.ogrid[:h, :w]
        land[(rr - 0.55 * h) ** 2 + (cc - 0.45 * w) ** 2 <= (0.1 * min(h, w)) ** 2] = True
        return GeoMap(land, self.bbox, self.resolution, self.name)

    def cache_key(self) -> dict[str, Any] | None:
        # return a dict of everything that determines the raster to cache it on disk
        return None
''',
    "planner": '''\
"""`$name`: a path planner plugin (see harness.planning.PathPlanner)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import scipy.sparse as sp
from harness.maps import GeoMap
from harness.planning import PathPlanner, PlanResult
from scipy.sparse.csgraph import dijkstra


class $cls(PathPlanner):
    """Dijkstra over the water pixels, 8-connected (replace with your algorithm)."""

    name: ClassVar[str] = "$name"
    capabilities: ClassVar[dict[str, Any]] = {"precompute": "graph"}

    def __init__(self) -> None:
        self.geomap: GeoMap | None = None

    def prepare(self, geomap: GeoMap) -> $cls:
        """Build the pixel graph once per map."""
        self.geomap = geomap
        water = geomap.water
        h, w = water.shape
        pad = np.zeros((h + 2, w + 2), dtype=bool)  # outside the map is not water
        pad[1:-1, 1:-1] = water

        def moved(dr: int, dc: int) -> np.ndarray:  # water[r + dr, c + dc] for every (r, c)
            return pad[1 + dr:h + 1 + dr, 1 + dc:w + 1 + dc]

        src, dst, cost = [], [], []
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            ok = water & moved(dr, dc)
            if dr and dc:  # a diagonal step passes a pixel corner: all four pixels must be water
                ok &= moved(dr, 0) & moved(0, dc)
            r, c = np.nonzero(ok)
            src.append(r * w + c)
            dst.append((r + dr) * w + (c + dc))
            cost.append(np.full(r.size, np.hypot(dr, dc) * geomap.resolution))
        s, d, c = np.concatenate(src), np.concatenate(dst), np.concatenate(cost)
        self.graph = sp.csr_matrix((c, (s, d)), shape=(h * w, h * w))
        return self

    def plan(self, start: tuple[float, float], goal: tuple[float, float]) -> PlanResult:
        """Never raises for bad points: unreachable results carry the reason."""
        m = self.geomap
        if m is None:
            return PlanResult.unreachable("call prepare(geomap) first")
        pts = np.asarray([start, goal], dtype=float)
        if not np.isfinite(pts).all():
            return PlanResult.unreachable("start and goal must be finite lon/lat")
        if m.is_land(*pts[0]) or m.is_land(*pts[1]):
            return PlanResult.unreachable("start or goal is on land or outside the map")
        rows, cols = m.lonlat_to_index(pts[:, 0], pts[:, 1])
        a, b = int(rows[0] * m.width + cols[0]), int(rows[1] * m.width + cols[1])
        dist, pred = dijkstra(self.graph, directed=False, indices=a, return_predecessors=True)
        if not np.isfinite(dist[b]):
            return PlanResult.unreachable("start and goal are in unconnected water")
        nodes = [b]
        while nodes[-1] != a:
            nodes.append(int(pred[nodes[-1]]))
        r, c = np.divmod(np.asarray(nodes[::-1]), m.width)
        lon, lat = m.index_to_lonlat(r, c)
        path = np.vstack([pts[:1], np.column_stack([lon, lat]), pts[1:]])
        length = float(np.hypot(*np.diff(path, axis=0).T).sum())
        return PlanResult(path, True, length_deg=length, meta={"planner": self.name})
''',
    "simplifier": '''\
"""`$name`: a path simplifier plugin (see harness.planning.Simplifier)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from harness.errors import ConfigError
from harness.maps import GeoMap
from harness.planning import Simplifier


class $cls(Simplifier):
    """Keep every `stride`-th point and the last one (replace with your algorithm)."""

    name: ClassVar[str] = "$name"
    capabilities: ClassVar[dict[str, Any]] = {"needs_map": False}

    def __init__(self, stride: int = 5) -> None:
        if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
            raise ConfigError(f"simplifier '$name': stride must be an integer >= 1, got {stride!r}")
        self.stride = stride

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        n = len(path)
        if n <= 2:
            return np.arange(n)
        keep = np.arange(0, n, self.stride)
        return keep if keep[-1] == n - 1 else np.append(keep, n - 1)
''',
    "augmentation": '''\
"""`$name`: a replay augmentation plugin (see harness.augment.Augmentation)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

from harness.augment import ActionGeometry, BaseAugmentation, Transition, transform_transition


class $cls(BaseAugmentation):
    """Store each transition and its copy turned by 180 degrees (state, next state, action)."""

    name: ClassVar[str] = "$name"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"}}
    stage: ClassVar[int] = 10  # 0: relabels goals (runs first), 10: geometric symmetry

    def __init__(self) -> None:
        self.geom: ActionGeometry | None = None

    def bind(self, env: Any) -> None:
        # called once before training: precompute how actions transform
        self.geom = ActionGeometry(env)

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        if self.geom is None:
            self.bind(env)
        out: list[Transition] = []
        for t in episode:
            out.append(t)
            # symmetry (flip east-west first?, quarter turns counter-clockwise)
            out.append(transform_transition(t, (False, 2), self.geom, self.name))
        return out
''',
}
