"""Export every table of a store as CSV (and Parquet when pyarrow is installed).

The export is atomic: all tables are read in one read transaction (one consistent
snapshot, even while a study is writing), written into a hidden temporary folder beside
the target, and a ``manifest.json`` with every table's row count is written last; only
then is the folder renamed into place. A killed export leaves no folder that looks
complete: the target does not exist, and the partial one has no manifest.
"""

from __future__ import annotations

import base64
import csv
import importlib.util
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

from sessions.store import TABLES, Store, StoreError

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


def write_tables(store: Store, folder: Path) -> dict[str, int]:
    """Every table of ``store`` as CSV (+ Parquet) in ``folder``, from one snapshot; the
    manifest last. Returns the row counts."""
    parquet = importlib.util.find_spec("pyarrow") is not None
    counts: dict[str, int] = {}
    with store.snapshot():
        for table in TABLES:
            columns = [r["name"] for r in store.query(f"PRAGMA table_info({table})")]
            rows = [{k: (base64.b64encode(v).decode("ascii") if isinstance(v, bytes) else v) for k, v in r.items()}
                    for r in store.query(f"SELECT * FROM {table}")]  # artifacts (state dicts) as base64 text
            with (folder / f"{table}.csv").open("w", newline="", encoding="utf-8") as fh:
                writer = csv.DictWriter(fh, fieldnames=columns)
                writer.writeheader()
                writer.writerows(rows)
            if parquet:
                import pyarrow as pa
                import pyarrow.parquet as pq

                pq.write_table(pa.Table.from_pylist(rows) if rows else pa.table({c: [] for c in columns}),
                               folder / f"{table}.parquet")
            counts[table] = len(rows)
    manifest = {"source": str(store.path), "schema_version": store.schema_version, "exported": time.time(),
                "rows": counts, "files": sorted(p.name for p in folder.iterdir())}
    tmp = folder / f".{MANIFEST}.tmp"
    tmp.write_text(json.dumps(manifest, indent=2), encoding="utf-8")
    os.replace(tmp, folder / MANIFEST)
    return counts


def export_store(store: Store, out_dir: str | Path) -> list[Path]:
    """Write the store's tables into the new folder ``out_dir``, atomically; the files written."""
    out = check_export_target(out_dir)
    partial = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        write_tables(store, partial)
        if out.is_dir():
            out.rmdir()  # empty (checked above)
        os.rename(partial, out)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return sorted(out.iterdir())
