"""``none`` — store each transition as it happened (standard experience replay)."""

from __future__ import annotations

from typing import Any, ClassVar

from harness.augment import BaseAugmentation


class NoAugmentation(BaseAugmentation):
    """Store the episode's transitions unchanged."""

    name: ClassVar[str] = "none"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"}}
    stage: ClassVar[int] = 10
