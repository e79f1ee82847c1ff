"""``harness list``: every plugin with its distribution; broken ones flagged."""

from __future__ import annotations

import argparse
import json

from harness.kinds import KINDS
from harness.registry import get_registry


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("list", help="show every plugin with the distribution it came from",
                       description="Every plugin the registry found (built-in and installed packages): "
                                   "kind, name, the distribution it came from, what it can do; broken "
                                   "plugins are listed with their error.",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness list\n  harness list --kind agent --json\n  harness list --params dqn\n  harness list --check")
    p.add_argument("--kind", choices=sorted(KINDS), help="only this kind")
    p.add_argument("--json", action="store_true", help="print a JSON list of objects")
    p.add_argument("--check", action="store_true",
                   help="also import the plugins declared without importing them (the learning "
                   "agents): one that fails to import is listed as BROKEN (slower: loads torch)")
    p.add_argument("--hyperparameters", metavar="AGENT",
                   help="an agent's hyper-parameters: the Config defaults (preset 'paper' for "
                   "the built-in agents) and every preset's values per map family (grid, nav)")
    p.add_argument("--params", metavar="NAME",
                   help="any plugin's parameters: name, default, type and doc of its Config "
                   "(an agent: as --hyperparameters; --kind picks the kind where a name is "
                   f"taken by several, e.g. none; {GRID_ENV} for the grid-world env's settings)")
    p.set_defaults(func=run)


def _caps_text(caps: dict) -> str:
    parts = []
    for k, v in caps.items():
        parts.append(f"{k}={'/'.join(v) if isinstance(v, list) else v}")
    return " ".join(parts)


def _hyperparameters(reg, name: str, as_json: bool) -> int:
    from harness.agents import agent_hyperparameters, agent_presets
    from harness.agents.config import FAMILIES

    cls = reg.get("agent", name)
    hps = agent_hyperparameters(cls)
    presets = agent_presets(cls)
    if as_json:
        print(json.dumps({"agent": name, "hyperparameters": hps, "presets": presets},
                         indent=2, default=str))
        return 0
    cols = [(p, f) for p in presets for f in FAMILIES]
    headers = ["hyper-parameter", "Config default", *(f"{p}/{f}" for p, f in cols), "doc"]
    table = []
    for h in hps:
        row = [h["name"], str(h["default"])]
        for p, f in cols:
            v = presets[p][f][h["name"]]
            row.append(str(v) if v != h["default"] else ".")
        table.append([*row, h["doc"]])
    widths = [max(len(hd), *(len(r[i]) for r in table)) for i, hd in enumerate(headers)]
    widths[-1] = 0
    print(f"agent {name!r}: preset values per map family ('.' = the Config default); "
          "a suite's `params` override them, `params: {preset: NAME}` picks a preset "
          "(default: 'default'; 'auto' is the same)")
    print("  ".join(hd.ljust(w) for hd, w in zip(headers, widths)).rstrip())
    for r in table:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    return 0


#: where a suite sets each kind's parameters
WHERE = {"planner": "a planner pair's planner_params (harness plan: --planner-param)",
         "simplifier": "a planner pair's simplifier_params (harness plan: --simplifier-param)",
         "map": "a map entry's params, {name: NAME, params: {...}} (harness map: --param)",
         "augmentation": "an augmentation entry's params, {name: NAME, params: {...}}",
         "dynamics": "the suite's env: {dynamics: NAME, dynamics_params: {...}}",
         "scenario": "a test_maps entry, {name: NAME, params: {...}}",
         "env": "the suite's env (or an agent's env)"}
#: the name ``harness list --params`` knows the grid-world env's settings by
GRID_ENV = "GridWorld-v0"
#: ... and the vessel-navigation env's (its keywords, documented in its docstring)
NAV_ENV = "VesselNav-v0"


def _param_rows(reg, name: str, kind: str | None) -> list[tuple[str, list[dict]]]:
    """``[(kind, parameters)]`` of every plugin called ``name`` (of ``kind`` when given)."""
    from harness.config import config_params, plugin_params

    if name in (GRID_ENV, f"harness/{GRID_ENV}") and kind in (None, "env"):
        from harness.envs.grid_world import GridSettings

        return [("env", config_params(GridSettings))]
    if name in (NAV_ENV, f"harness/{NAV_ENV}") and kind in (None, "env"):
        from harness.envs.nav.env import VesselNavEnv
        from harness.envs.nav.settings import documented_params

        return [("env", documented_params(VesselNavEnv))]
    kinds = [kind] if kind else [k for k in KINDS if name in reg.names(k)]
    if not kinds:
        import difflib

        from harness.errors import ConfigError

        names = sorted({n for k in KINDS for n in reg.names(k)} | {GRID_ENV, NAV_ENV})
        close = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ConfigError(f"no plugin is called {name!r} (`harness list` shows them){hint}")
    return [(k, plugin_params(reg.get(k, name))) for k in kinds]


def _params(reg, name: str, kind: str | None, as_json: bool) -> int:
    rows = _param_rows(reg, name, kind)
    if [k for k, _ in rows] == ["agent"]:
        return _hyperparameters(reg, name, as_json)
    if as_json:
        out = [{"kind": k, "name": name, "params": ps} for k, ps in rows]
        print(json.dumps(out[0] if len(out) == 1 else out, indent=2, default=str))
        return 0
    for i, (k, ps) in enumerate(rows):
        if k == "agent":
            _hyperparameters(reg, name, False)
            continue
        if i:
            print()
        print(f"{k} {name!r}: {len(ps)} parameter(s), set in {WHERE.get(k, 'its params')}")
        table = [[p["name"], repr(p["default"]), p["type"], p["doc"]] for p in ps]
        headers = ["parameter", "default", "type", "doc"]
        if not table:
            continue
        widths = [max(len(h), *(len(r[c]) for r in table)) for c, h in enumerate(headers)]
        widths[-1] = 0
        print("  ".join(h.ljust(w) for h, w in zip(headers, widths)).rstrip())
        for r in table:
            print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    return 0


def run(args: argparse.Namespace) -> int:
    reg = get_registry()
    if getattr(args, "hyperparameters", None):
        return _hyperparameters(reg, args.hyperparameters, args.json)
    if getattr(args, "params", None):
        return _params(reg, args.params, args.kind, args.json)
    if args.check:
        reg.load_declared()
    rows = reg.listing(args.kind)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    headers = ["kind", "name", "distribution", "capabilities", "description"]
    table = []
    for r in rows:
        dist = f"{r['distribution']} {r['version']}".strip()
        name = r["name"] if r["status"] == "ok" else f"{r['name']} [{r['status'].upper()}]"
        table.append([r["kind"], name, dist, _caps_text(r["capabilities"]), r["description"]])
    widths = [max(len(h), *(len(row[i]) for row in table)) if table else len(h)
              for i, h in enumerate(headers)]
    widths[-1] = len(headers[-1])
    print("  ".join(h.ljust(w) for h, w in zip(headers, widths)).rstrip())
    for row in table:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
    if reg.broken or reg.conflicts():
        print(f"\n{len(reg.broken)} broken plugin(s), {len(reg.conflicts())} conflicting; "
              "details with --json")
    return 0
