"""Export every table of a store as CSV (and Parquet when pyarrow is installed)."""

from __future__ import annotations

import base64
import csv
import importlib.util
from pathlib import Path

from sessions.store import TABLES, Store


def export_store(store: Store, out_dir: str | Path) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    parquet = importlib.util.find_spec("pyarrow") is not None
    for table in TABLES:
        rows = [{k: (base64.b64encode(v).decode("ascii") if isinstance(v, bytes) else v) for k, v in r.items()}
                for r in store.query(f"SELECT * FROM {table}")]  # artifacts (state dicts) as base64 text
        columns = [r["name"] for r in store.query(f"PRAGMA table_info({table})")] if not rows else list(rows[0])
        path = out / f"{table}.csv"
        with path.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
        written.append(path)
        if parquet:
            import pyarrow as pa
            import pyarrow.parquet as pq

            pq.write_table(pa.Table.from_pylist(rows) if rows else pa.table({c: [] for c in columns}), out / f"{table}.parquet")
            written.append(out / f"{table}.parquet")
    return written
