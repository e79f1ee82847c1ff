"""``mix``: several real maps as one train (or test) map, plans handed out in turn.

``{name: mix, label: three-harbours, params: {maps: [boston, rotterdam, sydney]}}`` in a
suite's ``train_maps`` trains one agent on all three (plan ``i`` on map ``i mod 3``,
:class:`harness.envs.nav.mixed.MixedMapEnv`); as a test map it pools their plans. Entries are
map names or ``{name, params}`` mappings of real (``nav``) maps. A mix has no raster of its
own: :meth:`MixMap.components` names its maps and the runner builds one environment each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from harness.config import PluginConfig, configure, hp
from harness.errors import MapError
from harness.maps import GeoMap, MapSource

MAX_MIX = 32


def _entries(raw: Any) -> list[tuple[str, dict[str, Any]]]:
    if isinstance(raw, str):
        raw = [part.strip() for part in raw.split(",") if part.strip()]
    if not isinstance(raw, (list, tuple)) or len(raw) < 2:
        raise MapError("map 'mix' needs `maps`: a list of at least two map names, e.g. "
                       "{name: mix, params: {maps: [boston, rotterdam]}}")
    if len(raw) > MAX_MIX:
        raise MapError(f"map 'mix' mixes at most {MAX_MIX} maps, got {len(raw)}")
    out: list[tuple[str, dict[str, Any]]] = []
    for item in raw:
        if isinstance(item, str):
            name, params = item, {}
        elif isinstance(item, dict) and isinstance(item.get("name"), str) \
                and set(item) <= {"name", "params"} and isinstance(item.get("params", {}), dict):
            name, params = item["name"], dict(item.get("params") or {})
        else:
            raise MapError(f"map 'mix': each entry of `maps` is a map name or "
                           f"{{name: ..., params: {{...}}}}, got {item!r}")
        if name == "mix":
            raise MapError("map 'mix' cannot contain another mix; list its maps directly")
        if (name, params) in out:
            raise MapError(f"map 'mix' lists {name!r} twice with the same parameters")
        out.append((name, params))
    return out


@dataclass
class MixConfig(PluginConfig):
    """``mix``'s parameter: the maps it mixes."""

    maps: Any = hp(None, "the maps to mix: a list of at least two real-map names or {name, params} entries")

    def __post_init__(self) -> None:
        self.maps = _entries(self.maps)


class MixMap(MapSource):
    """Several real maps as one: plans handed out in turn (train on a mix of harbours)."""

    name: ClassVar[str] = "mix"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav", "composite": True}
    Config: ClassVar[type] = MixConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "map", args, params)
        from harness.registry import get_registry

        reg = get_registry()
        for name, _ in self.config.maps:
            kind = reg.info("map", name).capabilities.get("env_kind")
            if kind != "nav":
                raise MapError(f"map 'mix' mixes real maps only; {name!r} is a {kind} map")

    def components(self) -> list[tuple[str, dict[str, Any]]]:
        """``(map name, parameters)`` of each mixed map, in plan order."""
        return list(self.config.maps)

    def build(self) -> GeoMap:
        raise MapError("map 'mix' has no raster of its own; use it in a suite's train_maps or "
                       "test_maps (its maps: " + ", ".join(n for n, _ in self.config.maps) + ")")
