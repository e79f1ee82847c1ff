"""Per-plan records: the benchmark's raw data, one Parquet file per results folder.

Every evaluation of a cell records its first :data:`~harness.training.loop.RECORD_PLANS` plans
(where each started, was headed and ended, how, in how many steps, the planned and sailed
lengths, and with moving traffic the collision-risk metrics). They are most of a run's
output, so they are kept out of ``result.json`` in a columnar, compressed file:

* a cell writes its rows to ``cells/<cell>/plans.parquet`` (atomically, *before* its
  ``result.json``, which counts them per test map in ``evaluation.<map>.recorded``);
* at the end of ``harness run`` (and by ``harness results migrate``) the folder's cells are
  packed into one ``plans.parquet`` beside ``leaderboard.csv`` (zstd; a new file renamed over
  the old one, so a killed run leaves either file whole) and the per-cell files go. A killed
  run leaves per-cell files behind; readers read them (they override the folder file's rows of
  the same cell) and the next run packs them.

:func:`load_plans` reads a whole folder, in either layout and in the JSON layout of
harness 0.x (``plan_records`` inside ``result.json``), into one DataFrame. The columns are
:data:`PLAN_COLUMNS` (docs/reference/results.md lists them with their units).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from harness.errors import HarnessError

__all__ = ["PLAN_COLUMNS", "RECORDS_NAME", "RecordsIndex", "load_plans", "pack", "plan_table",
           "read_records", "records_from_json", "write_cell_records"]

#: the records file of a folder, and of a cell not yet packed
RECORDS_NAME = "plans.parquet"
#: schema version in the file's metadata (a reader refuses a newer one). 2: positions in
#: float32 (~0.3 m at a harbour's longitude; version 1 wrote float64 and is read as 2)
SCHEMA_VERSION = "2"

#: column -> (Arrow type, unit, meaning). Positions are the env's: longitude / latitude in
#: degrees on real maps, (row, column) cells on the grid; lengths in the same units.
PLAN_COLUMNS: dict[str, tuple[str, str, str]] = {
    "cell": ("string", "", "the cell's key (result.json's `cell`)"),
    "test_map": ("string", "", "the test map (a key of result.json's `evaluation`)"),
    "plan": ("int32", "", "the plan's index in the evaluation, from 0"),
    "origin_x": ("float32", "deg lon | grid row", "where the plan started"),
    "origin_y": ("float32", "deg lat | grid col", ""),
    "destination_x": ("float32", "deg lon | grid row", "where it was headed"),
    "destination_y": ("float32", "deg lat | grid col", ""),
    "end_x": ("float32", "deg lon | grid row", "where its last episode ended"),
    "end_y": ("float32", "deg lat | grid col", ""),
    "outcome": ("string", "", "how its last episode ended: arrive_destination, hit_land, "
                "hit_obstacle, hit_vessel, vanish_target, timeout"),
    "success": ("bool", "", "whether the plan reached its destination"),
    "steps": ("int32", "env steps", "steps sailed over the plan's episodes"),
    "planned": ("float64", "deg | cells", "length of the planner's path (null: not measured)"),
    "sailed": ("float64", "deg | cells", "length of the track sailed (null: not measured)"),
    "min_distance_m": ("float64", "m", "closest centre distance to traffic (moving traffic only)"),
    "near_miss": ("int32", "0/1", "a near miss happened (moving traffic only)"),
    "encounters": ("int32", "count", "COLREG encounters classified (moving traffic only)"),
    "give_way": ("int32", "count", "of which the own vessel had to give way"),
    "compliant": ("int32", "count", "of which it gave way as the rules ask"),
}
_REQUIRED = ("cell", "test_map", "plan", "outcome", "success")
_POINTS = ("origin", "destination", "end")


def _pa():
    import pyarrow as pa

    return pa


def _schema(names: Iterable[str]):
    pa = _pa()
    return pa.schema([(n, pa.type_for_alias(PLAN_COLUMNS[n][0])) for n in names],
                     metadata={"harness.records": SCHEMA_VERSION})


def records_from_json(cell: str, test_map: str, rec: dict[str, Any]) -> dict[str, list[Any]]:
    """The columns of one evaluation's ``plan_records`` (the JSON layout ``result.json`` had,
    :func:`harness.runner.cell.plan_records_json`)."""
    n = len(rec.get("success") or [])
    cols: dict[str, list[Any]] = {"cell": [cell] * n, "test_map": [test_map] * n,
                                  "plan": list(range(n))}
    for name in _POINTS:
        pts = rec.get(name) or []
        if len(pts) == n:
            cols[f"{name}_x"] = [float(p[0]) for p in pts]
            cols[f"{name}_y"] = [float(p[1]) for p in pts]
    for name in PLAN_COLUMNS:
        if name not in cols and name in rec and len(rec[name]) == n:
            cols[name] = list(rec[name])
    return cols


def plan_table(parts: Iterable[dict[str, list[Any]]]):
    """One Arrow table of column dicts (:func:`records_from_json`), in :data:`PLAN_COLUMNS`
    order; a column some parts lack is null there."""
    pa = _pa()
    parts = [p for p in parts if p.get("cell")]
    names = [n for n in PLAN_COLUMNS if any(n in p for p in parts)]
    schema = _schema(names)
    tables = [pa.table({n: pa.array(p.get(n, [None] * len(p["cell"])), schema.field(n).type)
                        for n in names}, schema=schema) for p in parts]
    return pa.concat_tables(tables) if tables else schema.empty_table()


def _write(path: Path, table) -> None:
    """``table`` to ``path`` atomically (a ``.tmp`` beside it, renamed over): a reader never
    sees half a file, and a killed write leaves the old file whole."""
    import pyarrow.parquet as pq

    tmp = path.with_name(path.name + ".tmp")
    try:
        # dictionary pages for the repeated strings; zstd at a level that is still fast
        pq.write_table(table, tmp, compression="zstd", compression_level=19,
                       use_dictionary=True, write_statistics=False)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_cell_records(cell_dir: str | Path, cell: str, evaluation: dict[str, Any]) -> dict[str, int]:
    """Move each evaluation's ``plan_records`` (the JSON columns) out of ``evaluation`` into
    ``cell_dir/plans.parquet``; each evaluation keeps the count as ``recorded``. Returns the
    counts per test map."""
    parts, counts = [], {}
    for tmap, ev in evaluation.items():
        rec = ev.pop("plan_records", None)
        if not isinstance(rec, dict):
            continue  # none recorded, or moved out already
        part = records_from_json(cell, tmap, rec)
        counts[tmap] = ev["recorded"] = len(part["cell"])
        parts.append(part)
    if any(counts.values()):
        _write(Path(cell_dir) / RECORDS_NAME, plan_table(parts))
    return counts


def read_records(path: str | Path):
    """A records file as an Arrow table, or a one-line :class:`HarnessError` naming it and
    what is wrong (not Parquet, truncated, columns missing or of another type)."""
    import pyarrow.parquet as pq

    path = Path(path)
    try:
        if not path.is_file():
            raise HarnessError(f"records file {path} is not a regular file")
        table = pq.read_table(path)
    except HarnessError:
        raise
    except Exception as exc:  # pyarrow raises ArrowInvalid, OSError, ... for a damaged file
        line = " ".join(str(exc).split())[:160]
        raise HarnessError(f"records file {path} is damaged ({line}); `harness run --resume` "
                           "reruns its cells") from None
    meta = table.schema.metadata or {}
    version = meta.get(b"harness.records", b"").decode()
    if version and version > SCHEMA_VERSION:
        raise HarnessError(f"records file {path} has schema {version}, newer than this harness "
                           f"reads ({SCHEMA_VERSION}); upgrade vessel-harness")
    missing = [c for c in _REQUIRED if c not in table.column_names]
    pa = _pa()
    # version 1's float64 positions are read as version 2's float32
    narrowed = [f.name for f in table.schema if f.name in PLAN_COLUMNS and f.type == pa.float64()
                and pa.type_for_alias(PLAN_COLUMNS[f.name][0]) == pa.float32()]
    wrong = [f.name for f in table.schema if f.name in PLAN_COLUMNS and f.name not in narrowed
             and f.type != pa.type_for_alias(PLAN_COLUMNS[f.name][0])]
    if missing or wrong:
        what = (f"no column {', '.join(missing)}" if missing else
                f"column {', '.join(wrong)} of another type")
        raise HarnessError(f"records file {path} is damaged ({what}); `harness run --resume` "
                           "reruns its cells")
    if narrowed:
        table = table.cast(_schema(table.column_names))
    return table


class RecordsIndex:
    """Which cells of a results folder have their per-plan rows, and where: the folder's
    ``plans.parquet`` and the per-cell files not packed yet (which override it), read once.
    ``problems`` names the damaged files (their cells count as having no records)."""

    def __init__(self, out_dir: str | Path):
        self.out_dir = Path(out_dir)
        self.problems: list[str] = []
        self.folder_table = None
        self.cell_tables: dict[str, Any] = {}  # cell dirname -> table
        self._counts: dict[str, dict[str, int]] = {}  # cell key -> test map -> rows
        folder_file = self.out_dir / RECORDS_NAME
        if folder_file.exists() or folder_file.is_symlink():
            try:
                self.folder_table = read_records(folder_file)
                self._count(self.folder_table)
            except HarnessError as exc:
                self.problems.append(str(exc))
        for path in sorted(self.out_dir.glob(f"cells/*/{RECORDS_NAME}")):
            try:
                table = read_records(path)
            except HarnessError as exc:
                self.problems.append(str(exc))
                continue
            self.cell_tables[path.parent.name] = table
            for key in set(table.column("cell").to_pylist()):
                self._counts.pop(key, None)  # a staged file replaces the folder file's rows
            self._count(table)

    def _count(self, table) -> None:
        import pyarrow.compute as pc

        counts = pc.value_counts(pc.binary_join_element_wise(
            table.column("cell"), table.column("test_map"), "\x00"))
        for item in counts.to_pylist():
            cell, tmap = item["values"].split("\x00", 1)
            self._counts.setdefault(cell, {})[tmap] = item["counts"]

    def has(self, res: dict[str, Any]) -> bool:
        """Whether an ``ok`` result's records are all there: every evaluation that counts
        ``recorded`` rows has them (results of the JSON layout carry their own)."""
        have = self._counts.get(res.get("cell"), {})
        return all(have.get(tmap, 0) == ev["recorded"] for tmap, ev in res["evaluation"].items()
                   if ev.get("recorded"))

    def table(self):
        """All rows: the folder file's, with those of re-staged cells replaced."""
        pa = _pa()
        parts = []
        staged = {k for t in self.cell_tables.values() for k in set(t.column("cell").to_pylist())}
        if self.folder_table is not None:
            t = self.folder_table
            if staged:
                import pyarrow.compute as pc

                t = t.filter(pc.invert(pc.is_in(t.column("cell"), pa.array(sorted(staged)))))
            parts.append(t)
        parts.extend(self.cell_tables.values())
        if not parts:
            return plan_table([])
        return pa.concat_tables(parts, promote_options="default")


def _json_parts(results: Iterable[dict[str, Any]]) -> list[dict[str, list[Any]]]:
    return [records_from_json(res["cell"], tmap, ev["plan_records"])
            for res in results for tmap, ev in res.get("evaluation", {}).items()
            if isinstance(ev.get("plan_records"), dict)]


def pack(out_dir: str | Path, keep: Iterable[str] | None = None) -> int:
    """Pack a folder's per-cell records files into its ``plans.parquet`` (call with the
    folder's lock held). ``keep``: the cell keys whose rows stay (default: those of every
    readable ``result.json`` under ``cells/``); rows of other cells are dropped. Returns the
    rows written; a damaged per-cell file is left where it is (``--resume`` reruns its cell)."""
    pa = _pa()
    out = Path(out_dir)
    index = RecordsIndex(out)
    if keep is None:
        from harness.runner.results import read_result

        keep = set()
        for path in out.glob("cells/*/result.json"):
            res, _ = read_result(path)
            if res is not None and res.get("status") == "ok":
                keep.add(res["cell"])
    if not index.cell_tables and index.folder_table is None:
        return 0
    stats = {name: (out / "cells" / name / RECORDS_NAME).stat() for name in index.cell_tables}
    table = index.table()
    import pyarrow.compute as pc

    table = table.filter(pc.is_in(table.column("cell"), pa.array(sorted(keep), pa.string())))
    table = table.cast(_schema(table.column_names))
    if index.folder_table is not None or table.num_rows:
        _write(out / RECORDS_NAME, table)
    for name, st in stats.items():  # only the files packed (a rewritten one stays)
        path = out / "cells" / name / RECORDS_NAME
        with contextlib.suppress(OSError):
            now = path.stat()
            if (now.st_mtime_ns, now.st_size) == (st.st_mtime_ns, st.st_size):
                path.unlink()
    return table.num_rows


def extract_cell(out_dir: str | Path, dirname: str, cell: str, dest_dir: str | Path) -> None:
    """Copy one cell's rows from the folder's ``plans.parquet`` to ``dest_dir/plans.parquet``
    (before the cell's folder moves to ``superseded/``: its records go with it)."""
    folder_file = Path(out_dir) / RECORDS_NAME
    if (Path(dest_dir) / RECORDS_NAME).exists() or not folder_file.exists():
        return
    import pyarrow.compute as pc

    try:
        t = read_records(folder_file)
    except HarnessError:
        return
    t = t.filter(pc.equal(t.column("cell"), cell))
    if t.num_rows:
        _write(Path(dest_dir) / RECORDS_NAME, t)


def load_plans(out_dir: str | Path):
    """Every per-plan record of a results folder as one pandas DataFrame, one row per cell,
    test map and recorded plan (columns: :data:`PLAN_COLUMNS`), joined with the cell's
    ``agent``, ``label``, ``augmentation``, ``seed`` and ``train_map``. Reads the Parquet
    layout (packed or not) and the JSON layout of older results::

        import harness.results
        df = harness.results.load_plans("results/reference/harbours")
        df.groupby(["label", "test_map"]).success.mean()
    """
    import pandas as pd

    from harness.runner.leaderboard import read_results

    out = Path(out_dir)
    if not out.is_dir():
        raise HarnessError(f"{out} is not a results folder; give the --out DIR of a `harness run`")
    results = read_results(out)
    index = RecordsIndex(out)
    if index.problems:
        raise HarnessError(index.problems[0])
    pa = _pa()
    table = pa.concat_tables([index.table(), plan_table(_json_parts(results))],
                             promote_options="default")
    df = table.to_pandas()
    cells = pd.DataFrame([{"cell": r["cell"], "agent": r["config"]["agent"]["name"],
                           "label": r["config"]["agent"]["display"],
                           "augmentation": r["config"]["augmentation"]["name"],
                           "seed": r["config"]["seed"],
                           "train_map": r["config"]["train_map"].get("label")
                           or r["config"]["train_map"]["name"]}
                          for r in results if r.get("status") == "ok"],
                         columns=["cell", "agent", "label", "augmentation", "seed", "train_map"])
    return df.merge(cells, on="cell", how="inner")


def attach(results: list[dict[str, Any]], index: RecordsIndex) -> None:
    """Put each evaluation's rows back as ``plan_records`` columns (the JSON layout) for the
    readers that draw single plans (the report's failure maps)."""
    if not any(ev.get("recorded") for r in results for ev in r.get("evaluation", {}).values()):
        return
    by_key = {r["cell"]: r for r in results}
    df = index.table().to_pandas()
    for (cell, tmap), g in df.groupby(["cell", "test_map"], sort=False):
        ev = by_key.get(cell, {}).get("evaluation", {}).get(tmap)
        if ev is not None:
            g = g.sort_values("plan")
            rec = {p: g[[f"{p}_x", f"{p}_y"]].to_numpy().tolist() for p in _POINTS
                   if f"{p}_x" in g}
            for col in ("outcome", "success", "steps", "planned", "sailed"):
                if col in g:
                    rec[col] = [None if v != v else v for v in g[col].tolist()]
            ev["plan_records"] = rec

