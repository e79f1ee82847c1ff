"""Built-in scenario sets (import name ``harness_plugins.scenarios``): ``imazu`` (the 22
Imazu encounter situations) and ``ais-encounters`` (close-quarters situations mined from an
AIS file). See docs/environments.md, "Scenarios"."""

from __future__ import annotations

from harness.hookspecs import hookimpl


@hookimpl
def register_scenarios() -> list[type]:
    from harness_plugins.scenarios.ais_encounters import AisEncounters
    from harness_plugins.scenarios.imazu import Imazu

    return [Imazu, AisEncounters]
