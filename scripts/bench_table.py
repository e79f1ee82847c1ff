#!/usr/bin/env python
"""Print a pytest-benchmark JSON (``make bench`` writes results/benchmarks/latest.json) as a
markdown table: median, min, rounds and the rates the benchmarks put in ``extra_info``.

    .venv/bin/python scripts/bench_table.py [results/benchmarks/latest.json] [-k substring]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def human(seconds: float) -> str:
    if seconds >= 1:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds * 1e6:.1f} µs"


def extra(info: dict) -> str:
    parts = []
    for k, v in info.items():
        if isinstance(v, float):
            v = f"{v:,.3g}" if abs(v) < 100 else f"{v:,.0f}"
        elif isinstance(v, int):
            v = f"{v:,}"
        parts.append(f"{k}={v}")
    return ", ".join(parts)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("json", nargs="?", type=Path, default=Path("results/benchmarks/latest.json"))
    p.add_argument("-k", default="", help="only benchmarks whose name contains this")
    args = p.parse_args()
    data = json.loads(args.json.read_text())
    m = data.get("machine_info", {})
    cpu = m.get("cpu", {}).get("brand_raw") or m.get("processor", "")
    print(f"{data.get('datetime', '')} — {cpu}, {m.get('cpu', {}).get('count', '?')} cores, "
          f"Python {m.get('python_version', '?')}\n")
    print("| benchmark | median | min | rounds | extra |")
    print("| --- | ---: | ---: | ---: | --- |")
    for b in sorted(data["benchmarks"], key=lambda b: b["fullname"]):
        if args.k not in b["fullname"]:
            continue
        s = b["stats"]
        name = b["fullname"].split("::", 1)[-1]
        file = Path(b["fullname"].split("::", 1)[0]).stem.removeprefix("test_bench_")
        print(f"| {file}: {name} | {human(s['median'])} | {human(s['min'])} | {s['rounds']} | "
              f"{extra(b.get('extra_info', {}))} |")


if __name__ == "__main__":
    main()
