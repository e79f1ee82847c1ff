"""``d4`` — all 8 symmetries of the square: 4 rotations x (no reflection, east-west mirror).

A mirrored transition flips state and next state left-right (east <-> west) before the
rotation and maps the action accordingly (discrete: the move with the mirrored direction;
continuous: v_east negated). Valid because the reward depends only on distances and the
maps' physics has no handedness. ``mode="store"`` stores 8 copies per step (8 x memory);
``mode="sample"`` stores each transition once and applies one random symmetry per sampled
transition (see ``symmetry.py`` for how that differs from storing copies).
"""

from __future__ import annotations

from typing import ClassVar

from harness.augment import Symmetry
from harness_plugins.augmentations.symmetry import SymmetryAugmentation


class D4(SymmetryAugmentation):
    """All 8 rotations and reflections, stored (mode='store') or drawn when sampling."""

    name: ClassVar[str] = "d4"
    symmetries: ClassVar[tuple[Symmetry, ...]] = tuple((f, k) for f in (False, True)
                                                       for k in range(4))
