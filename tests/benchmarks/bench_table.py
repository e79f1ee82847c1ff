"""Print a pytest-benchmark JSON (``make bench`` writes results/benchmarks/latest.json) as a
markdown table: median, min, rounds and the rates the benchmarks put in ``extra_info``.

    .venv/bin/python -m tests.benchmarks.bench_table [results/benchmarks/latest.json] [-k substring]

(in the checkout's root). pytest-benchmark's own tables (``pytest-benchmark compare``,
``--benchmark-columns``) have no ``extra_info`` column and no Markdown, hence this.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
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


def render(data: dict, k: str = "") -> str:
    """The Markdown of a pytest-benchmark JSON document (only names containing ``k``)."""
    m = data.get("machine_info", {})
    cpu = m.get("cpu", {}).get("brand_raw") or m.get("processor", "")
    lines = [f"{data.get('datetime', '')} — {cpu}, {m.get('cpu', {}).get('count', '?')} cores, "
             f"Python {m.get('python_version', '?')}", "",
             "| benchmark | median | min | rounds | extra |",
             "| --- | ---: | ---: | ---: | --- |"]
    for b in sorted(data["benchmarks"], key=lambda b: b["fullname"]):
        if k not in b["fullname"]:
            continue
        s = b["stats"]
        name = b["fullname"].split("::", 1)[-1]
        file = Path(b["fullname"].split("::", 1)[0]).stem.removeprefix("test_bench_")
        lines.append(f"| {file}: {name} | {human(s['median'])} | {human(s['min'])} | {s['rounds']} | "
                     f"{extra(b.get('extra_info', {}))} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.benchmarks.bench_table",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("json", nargs="?", type=Path, default=Path("results/benchmarks/latest.json"))
    p.add_argument("-k", default="", help="only benchmarks whose name contains this")
    args = p.parse_args(argv)
    try:
        data = json.loads(args.json.read_text())
        text = render(data, args.k)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"bench_table: error: {args.json}: not a pytest-benchmark JSON file ({exc!r}); "
              "write one with `make bench`", file=sys.stderr)
        return 2
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
