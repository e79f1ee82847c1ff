"""The paper's 10 x 10 grid-world maps with walls (its "motivating experiment").

Three families: ``toy-horizontal`` (horizontal wall segments), ``toy-vertical`` (the
horizontal layouts rotated by 90 degrees, ``np.rot90``) and ``toy-diagonal`` (diagonal
wall segments). ``seed`` picks one layout; :meth:`ToyMap.generate` draws a random layout
of the family (the grid-world environment can draw a new one per episode).

Guarantee: in every layout all free cells are connected through up/down/left/right
moves (layouts are redrawn until they are), so a path exists between any two free
cells. A wall cell is ``True`` (land); the map edge counts as a wall too. The GeoMap
puts the grid on bbox (0, 10, 0, 10) at resolution 1.0: cell ``(row, col)`` has its
centre at x = col + 0.5, y = 9.5 - row.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, configure, hp
from harness.errors import ConfigError
from harness.maps import GeoMap, MapSource

SIZE = 10
_MAX_TRIES = 1000


def free_cells_connected(walls: np.ndarray) -> bool:
    """True when the free cells form one 4-connected region (and there are at least two)."""
    free = ~np.asarray(walls, dtype=bool)
    if free.sum() < 2:
        return False
    from scipy import ndimage  # here: importing scipy costs `harness list` a third of a second

    _, n = ndimage.label(free)  # default structure: 4-connectivity
    return n == 1


def _horizontal(rng: np.random.Generator) -> np.ndarray:
    """1-3 horizontal walls on distinct, non-adjacent inner rows, each 3-8 cells long."""
    walls = np.zeros((SIZE, SIZE), dtype=bool)
    n_walls = int(rng.integers(1, 4))
    rows = rng.permutation(np.arange(1, SIZE - 1))
    chosen: list[int] = []
    for r in rows:
        if all(abs(int(r) - c) > 1 for c in chosen):
            chosen.append(int(r))
        if len(chosen) == n_walls:
            break
    for r in chosen:
        length = int(rng.integers(3, SIZE - 1))
        start = int(rng.integers(0, SIZE - length + 1))
        walls[r, start:start + length] = True
    return walls


def _diagonal(rng: np.random.Generator) -> np.ndarray:
    """1-2 diagonal walls (either direction), each 3-7 cells long."""
    walls = np.zeros((SIZE, SIZE), dtype=bool)
    for _ in range(int(rng.integers(1, 3))):
        length = int(rng.integers(3, SIZE - 2))
        r0 = int(rng.integers(0, SIZE - length + 1))
        c0 = int(rng.integers(0, SIZE - length + 1))
        idx = np.arange(length)
        if rng.random() < 0.5:
            walls[r0 + idx, c0 + idx] = True
        else:
            walls[r0 + idx, c0 + length - 1 - idx] = True
    return walls


@dataclass
class ToyConfig(PluginConfig):
    """A grid map's parameter: which layout of the family."""

    seed: int = hp(0, "the layout: the family's generator seeded with it (>= 0)")

    def __post_init__(self) -> None:
        try:
            seed = int(self.seed)
        except (TypeError, ValueError):
            raise ConfigError(f"seed must be an integer, got {self.seed!r}") from None
        if seed < 0:
            raise ConfigError(f"seed must be >= 0, got {self.seed}")
        self.seed = seed


class ToyMap(MapSource):
    """Base of the 10 x 10 grid maps; subclasses set ``name`` and ``_draw``."""

    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "grid"}
    size: ClassVar[int] = SIZE
    Config: ClassVar[type] = ToyConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "map", args, params)
        self.seed = self.config.seed

    @staticmethod
    def _draw(rng: np.random.Generator) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def generate(cls, rng: np.random.Generator) -> np.ndarray:
        """A random ``(10, 10)`` bool wall layout of this family; free cells all connected."""
        for _ in range(_MAX_TRIES):
            walls = cls._draw(rng)
            if free_cells_connected(walls):
                return walls
        raise RuntimeError(f"{cls.__name__}: no connected layout in {_MAX_TRIES} draws")  # pragma: no cover

    def build(self) -> GeoMap:
        walls = self.generate(np.random.default_rng(self.seed))
        return GeoMap(walls, (0.0, float(SIZE), 0.0, float(SIZE)), 1.0, self.name)


class ToyHorizontal(ToyMap):
    """10 x 10 grid world with horizontal walls (the paper's training family)."""

    name: ClassVar[str] = "toy-horizontal"
    _draw = staticmethod(_horizontal)


class ToyVertical(ToyMap):
    """10 x 10 grid world with vertical walls: the horizontal layouts rotated by 90 degrees."""

    name: ClassVar[str] = "toy-vertical"

    @classmethod
    def generate(cls, rng: np.random.Generator) -> np.ndarray:
        """``np.rot90`` of :meth:`ToyHorizontal.generate` with the same generator state."""
        return np.rot90(ToyHorizontal.generate(rng)).copy()


class ToyDiagonal(ToyMap):
    """10 x 10 grid world with diagonal walls."""

    name: ClassVar[str] = "toy-diagonal"
    _draw = staticmethod(_diagonal)
