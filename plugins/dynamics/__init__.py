"""Built-in dynamics plugins (import name `harness_plugins.dynamics`): ``kinematic`` (the
paper's: an action sets the velocity), ``nomoto`` (first-order steering under a heading
autopilot) and ``nomoto-rudder`` (the same model, actions are rudder commands)."""

from __future__ import annotations

from harness.hookspecs import hookimpl


@hookimpl
def register_dynamics() -> list[type]:
    from harness_plugins.dynamics.kinematic import Kinematic
    from harness_plugins.dynamics.nomoto import Nomoto, NomotoRudder

    return [Kinematic, Nomoto, NomotoRudder]
