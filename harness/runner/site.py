"""``harness site DIR... --out site/``: a static leaderboard site over results folders.

One page per track — today a track is a results folder's suite (the reference folders of
the project first, then any submission) — with the summary's rows as one sortable table per
test map: agent, augmentation, the setting (traffic, planners), seeds, RATD IQM with its 95 %
interval, and the per-rule COLREG scores where the folder has them; a link to the folder's
HTML report (``harness report``, written into the site). ``index.html`` lists the tracks with
their best agent. Every link stays inside the site; the pages fetch nothing.
"""

from __future__ import annotations

import datetime as _dt
import html
import re
from pathlib import Path
from typing import Any

import pandas as pd

from harness.cache import atomic_write_text
from harness.errors import ConfigError
from harness.runner.report import PAGE_CSS, SORT_JS, sortable_table, write_report

__all__ = ["build_site"]

#: setting columns shown when they vary within a track
_SETTING = ["planner", "simplifier", "train_map", "traffic", "env", "d_max", "obstacles"]


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9-]+", "-", name.lower()).strip("-") or "track"


def _iv(df: pd.DataFrame, metric: str) -> pd.Series:
    lo, hi = df.get(f"{metric}_iqm_low"), df.get(f"{metric}_iqm_high")
    if lo is None or hi is None:
        return pd.Series([""] * len(df), index=df.index)
    return [f"[{a:.1f}, {b:.1f}]" if pd.notna(a) and pd.notna(b) else "" for a, b in zip(lo, hi)]


def _page(title: str, body: list[str]) -> str:
    return (f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{PAGE_CSS}</style><script>{SORT_JS}</script></head><body>"
            + "".join(body) + "</body></html>")


def _track_page(name: str, summary: pd.DataFrame, source: str, report: str | None) -> str:
    body = [f"<p><a href='../index.html'>all tracks</a></p><h1>{html.escape(name)}</h1>",
            f"<p class='note'>From <code>{html.escape(source)}</code>"
            + (f" — <a href='{report}'>the full report</a>" if report else "") + ".</p>"]
    rules = sorted((c[:-4] for c in summary.columns if re.fullmatch(r"rule_\d+_iqm", c)),
                   key=lambda c: int(c.split("_")[1]))
    varying = [c for c in _SETTING if c in summary and summary[c].astype(str).nunique() > 1]
    for k, (tmap, df) in enumerate(summary.groupby("test_map", sort=False)):
        df = df.sort_values("ratd_iqm", ascending=False).copy()
        df["ratd_95"] = _iv(df, "ratd")
        cols = ["label", "augmentation", *varying, "seeds", "ratd_iqm", "ratd_95", "ratd_mean"]
        cols += [f"{r}_iqm" for r in rules if df[f"{r}_iqm"].notna().any()]
        body.append(f"<h2>{html.escape(str(tmap))}</h2>")
        body.append(sortable_table(df, f"t{k}", cols))
    body.append("<p class='note'>RATD: % of plans that reached their destination, IQM over seeds "
                "with a 95 % stratified-bootstrap interval; <code>rule_N_iqm</code>: % of "
                "scored encounters that kept COLREG rule N. Click a header to sort.</p>")
    return _page(name, body)


def build_site(folders: list[str | Path], out: str | Path, reports: bool = True) -> Path:
    """Write the site for ``folders`` into ``out``; returns ``out/index.html``."""
    out = Path(out)
    if not folders:
        raise ConfigError("give at least one results folder: harness site results/reference/* --out site")
    tracks: list[dict[str, Any]] = []
    for f in map(Path, folders):
        summary_path = f / "summary.csv"
        if not summary_path.is_file():
            raise ConfigError(f"{f} has no summary.csv: not a results folder (harness run --out DIR)")
        summary = pd.read_csv(summary_path)
        name = str(summary["suite"].iloc[0]) if "suite" in summary and len(summary) else f.name
        slug = _slug(name)
        if any(t["slug"] == slug for t in tracks):
            slug = _slug(f"{name}-{len(tracks)}")
        page_dir = out / slug
        page_dir.mkdir(parents=True, exist_ok=True)
        report = None
        if reports and (f / "cells").is_dir():
            write_report(f, out=page_dir / "report.html", episodes=0)
            report = "report.html"
        atomic_write_text(page_dir / "index.html", _track_page(name, summary, str(f), report))
        best = summary.sort_values("ratd_iqm", ascending=False).iloc[0] if len(summary) else None
        tracks.append({"slug": slug, "name": name, "cells": len(summary),
                       "maps": summary["test_map"].nunique() if len(summary) else 0,
                       "best": "" if best is None else f"{best['label']} ({best['test_map']}, "
                                                       f"{best['ratd_iqm']:.1f} %)"})
    rows = "".join(f"<tr><td data-v='{html.escape(t['name'])}'><a href='{t['slug']}/index.html'>"
                   f"{html.escape(t['name'])}</a></td><td data-v='{t['maps']}'>{t['maps']}</td>"
                   f"<td data-v='{t['cells']}'>{t['cells']}</td><td data-v='{html.escape(t['best'])}'>"
                   f"{html.escape(t['best'])}</td></tr>" for t in tracks)
    head = "".join(f"<th onclick=\"sortTable('tracks', {i})\">{h}</th>"
                   for i, h in enumerate(["track", "test maps", "rows", "best RATD IQM"]))
    index = _page("vessel-harness leaderboard", [
        "<h1>vessel-harness leaderboard</h1>",
        f"<p class='note'>{len(tracks)} tracks, built {_dt.date.today().isoformat()} by "
        "<code>harness site</code>.</p>",
        f"<table class='sortable' id='tracks'><thead><tr>{head}</tr></thead><tbody>{rows}"
        "</tbody></table>"])
    atomic_write_text(out / "index.html", index)
    return out / "index.html"
