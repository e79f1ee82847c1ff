"""vessel-harness: benchmark harness for deep-RL autonomous-vessel navigation agents."""

from __future__ import annotations

import sys

from harness.hookspecs import hookimpl

__version__ = "0.1.0"
__all__ = ["__version__", "hookimpl"]


# -- Gymnasium registration ------------------------------------------------------------
# ``import harness`` registers harness/VesselNav-v0 and harness/GridWorld-v0 without
# importing Gymnasium itself (that would make every `harness` command ~0.15 s slower): when
# Gymnasium is already loaded the ids are registered now, otherwise right after Gymnasium's
# own import finishes (a one-shot import hook that removes itself).
def _register_gymnasium_envs() -> None:
    from harness.envs import register_envs

    register_envs()


class _GymnasiumImportHook:
    """Meta-path finder that registers the harness envs once ``gymnasium`` is imported."""

    @classmethod
    def find_spec(cls, name: str, path: object = None, target: object = None) -> object:
        if name != "gymnasium":
            return None
        import importlib.util

        if cls in sys.meta_path:
            sys.meta_path.remove(cls)  # type: ignore[arg-type]
        spec = importlib.util.find_spec(name)
        loader = getattr(spec, "loader", None)
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        original = loader.exec_module

        def exec_module(module: object) -> None:
            original(module)
            _register_gymnasium_envs()

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


if "gymnasium" in sys.modules:
    _register_gymnasium_envs()
elif _GymnasiumImportHook not in sys.meta_path:
    sys.meta_path.insert(0, _GymnasiumImportHook)  # type: ignore[arg-type]
