"""``sar`` — State-Action Rotation (the paper's Algorithm 1).

Each transition is stored with its copies rotated by 90, 180 and 270 degrees
counter-clockwise: state and next state with ``np.rot90(obs, k, axes=(-2, -1))`` (row 0 =
north), the action with the environment's ``rotate_action`` (8 compass moves, the
grid-world's 4 moves, or the (v_east, v_north) vector turned by k x 90 degrees). Reward and
termination are unchanged (the reward depends only on distances). 4 stored per step.
``mode="sample"`` stores once and rotates at sampling time (see ``symmetry.py``).
"""

from __future__ import annotations

from typing import ClassVar

from harness.augment import Symmetry
from harness_plugins.augmentations.symmetry import SymmetryAugmentation


class SAR(SymmetryAugmentation):
    """State-Action Rotation: store each transition rotated by 0/90/180/270 degrees."""

    name: ClassVar[str] = "sar"
    symmetries: ClassVar[tuple[Symmetry, ...]] = tuple((False, k) for k in range(4))
