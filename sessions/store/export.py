"""Export every table of a store as CSV (and Parquet when pyarrow is installed).

The export is atomic: all tables are read in one read transaction (one consistent
snapshot, even while a study is writing), written into a hidden temporary folder beside
the target, and a ``manifest.json`` with every table's row count is written last; only
then is the folder renamed into place. A killed export leaves no folder that looks
complete: the target does not exist, and the partial one has no manifest.
"""

from __future__ import annotations

import base64
import contextlib
import csv
import importlib.util
import json
import os
import shutil
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from domains.registry import DomainNotAvailable, get_plugin
from sessions.store import TABLES, Reader, StoreError, provenance
from sessions.store.codebook import CODEBOOK, EPOCH_COLUMNS, TIDY_CODEBOOK
from sessions.store.tidy import ANSWER_COLUMNS, tidy_rows

MANIFEST = "manifest.json"


def check_export_target(out_dir: str | Path) -> Path:
    """The target folder must not exist yet (or be empty), and its parent must."""
    out = Path(out_dir)
    if out.exists() and not (out.is_dir() and not any(out.iterdir())):
        what = "folder is not empty" if out.is_dir() else "is a file"
        raise StoreError(f"--out {out}: already exists and {what}; choose a new folder")
    if not out.parent.is_dir():
        raise StoreError(f"--out {out}: its folder {out.parent} does not exist")
    return out


def _iso(value: Any) -> str | None:
    if value is None:
        return None
    return datetime.fromtimestamp(float(value), tz=UTC).isoformat(timespec="milliseconds")


PID_AFTER = {"episodes": "participant_id", "questionnaire_answers": "participant_id", "steps": "episode_id"}
"""Tables whose rows name their participant by a row id: each gets the study's participant id
(``pid``) right after that column."""


def _with_pid(store: Reader, table: str, rows: list[dict], columns: list[str]) -> list[str]:
    """Add ``pid`` in place to the rows of a table that names its participant by row id (so
    every exported row carries the participant's id); the columns with it."""
    after = PID_AFTER.get(table)
    if after is None or after not in columns or "pid" in columns:
        return columns
    if table == "steps":
        sql = "SELECT e.id AS id, p.pid AS pid FROM episodes e JOIN participants p ON p.id = e.participant_id"
    else:
        sql = "SELECT id, pid FROM participants"
    pid_of = {r["id"]: r["pid"] for r in store.query(sql)}
    for r in rows:
        r["pid"] = pid_of.get(r[after])
    at = columns.index(after) + 1
    return [*columns[:at], "pid", *columns[at:]]


def _readable(store: Reader, table: str, rows: list[dict], columns: list[str]) -> list[str]:
    """Add readable twins in place: ``<time>_iso`` beside each epoch column, and for steps
    the observations' names (the domain codec's ``describe``). Returns the new columns."""
    added = []
    for col in EPOCH_COLUMNS.get(table, ()):
        if col in columns:
            added.append(f"{col}_iso")
            for r in rows:
                r[f"{col}_iso"] = _iso(r[col])
    if table == "steps":
        codec_of = {}  # episode id -> the codec of its study's domain
        for r in store.query("""SELECT e.id AS id, s.domain AS domain FROM episodes e
                                JOIN participants p ON p.id = e.participant_id JOIN studies s ON s.id = p.study_id"""):
            try:
                codec_of[r["id"]] = get_plugin(r["domain"]).codec
            except DomainNotAvailable:
                codec_of[r["id"]] = None
        for col in ("ambient", "shown"):
            added.append(f"{col}_name")
            for r in rows:
                codec = codec_of.get(r["episode_id"])
                r[f"{col}_name"] = codec.describe(json.loads(r[col])) if codec is not None else None
    order = []
    for c in columns:  # each twin right after its column
        order.append(c)
        order += [a for a in added if a.rsplit("_", 1)[0] == c]
    return order


def write_tables(store: Reader, folder: Path) -> dict[str, int]:
    """Every table of ``store`` as CSV (+ Parquet) in ``folder``, from one snapshot, with
    readable twins of times and observations and ``codebook.csv``; the manifest last.
    Returns the row counts."""
    parquet = importlib.util.find_spec("pyarrow") is not None
    counts: dict[str, int] = {}
    with store.snapshot():
        present = store.tables()
        for table in TABLES:
            if table in present:
                columns = store.columns(table)
                rows = [
                    {k: (base64.b64encode(v).decode("ascii") if isinstance(v, (bytes, memoryview)) else v) for k, v in r.items()}
                    for r in store.query(f"SELECT * FROM {table}")
                ]  # artifacts (state dicts) as base64 text
            else:  # an older schema, read as it is: the table's columns, no rows
                columns, rows = [c for c in CODEBOOK[table] if not c.endswith("_iso")], []
            columns = _readable(store, table, rows, _with_pid(store, table, rows, columns))
            _write(folder, table, rows, columns, parquet)
            counts[table] = len(rows)
        counts["provenance"] = write_provenance(store, folder / "provenance.csv")
        episodes, episode_columns, answers = tidy_rows(store, _iso)
    _write(folder, "tidy_episodes", episodes, episode_columns, parquet)
    _write(folder, "tidy_answers", answers, list(ANSWER_COLUMNS), parquet)
    counts["tidy_episodes"], counts["tidy_answers"] = len(episodes), len(answers)
    with (folder / "codebook.csv").open("w", newline="", encoding="utf-8") as fh:
        rows_out = csv.writer(fh)
        rows_out.writerow(["file", "column", "meaning"])
        for table, cols in {**CODEBOOK, **TIDY_CODEBOOK}.items():
            for col, meaning in cols.items():
                rows_out.writerow([f"{table}.csv" if table != "manifest" else "manifest.json", col, meaning])
    manifest = {
        "source": str(store.path),
        "schema_version": store.schema_version,
        "exported": time.time(),
        "rows": counts,
        "files": sorted(p.name for p in folder.iterdir()),
    }
    tmp = folder / f".{MANIFEST}.tmp"
    tmp.write_text(json.dumps(manifest, indent=2), encoding="utf-8")
    os.replace(tmp, folder / MANIFEST)
    return counts


def _write(folder: Path, table: str, rows: list[dict], columns: list[str], parquet: bool) -> None:
    """One table as ``<table>.csv`` (+ ``.parquet``)."""
    with (folder / f"{table}.csv").open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    if parquet:
        import pyarrow as pa
        import pyarrow.parquet as pq

        pq.write_table(pa.Table.from_pylist(rows) if rows else pa.table({c: [] for c in columns}), folder / f"{table}.parquet")


def write_provenance(store: Reader, path: Path) -> int:
    """Every run of every study with the versions that ran it (`sessions.store.provenance`), as CSV;
    only the header for a store from before schema 5. Returns the row count."""
    names = {r["id"]: r["name"] for r in store.query("SELECT id, name FROM studies")}
    rows = provenance.table(store.runs(), names)
    for r in rows:
        r["started_iso"] = _iso(r["started"])
    columns = list(CODEBOOK["provenance"])
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    return len(rows)


@contextlib.contextmanager
def atomic_folder(out_dir: str | Path):
    """Yield a hidden temporary folder beside ``out_dir``; renamed to ``out_dir`` when the
    block succeeds, removed when it fails (a killed process leaves only the hidden one)."""
    out = check_export_target(out_dir)
    partial = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        yield partial
        if out.is_dir():
            out.rmdir()  # empty (checked above)
        os.rename(partial, out)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise


def export_store(store: Reader, out_dir: str | Path) -> list[Path]:
    """Write the store's tables into the new folder ``out_dir``, atomically; the files written."""
    with atomic_folder(out_dir) as partial:
        write_tables(store, partial)
    return sorted(Path(out_dir).iterdir())
