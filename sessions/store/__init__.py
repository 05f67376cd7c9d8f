"""The durable store: every step of every participant, committed as it happens.

- `sessions.store.core`: SQLite in WAL mode (or PostgreSQL): schema, migrations, leases,
  writes and reads;
- `sessions.store.postgres`: the PostgreSQL connection behind the same interface;
- `sessions.store.export`: every table as CSV (and Parquet), with a codebook;
- `sessions.store.codebook`: what every exported column means;
- `sessions.store.provenance`: the versions of code, domain and libraries behind a study.

Imports `domains.base` and `sessions.extras`; nothing else of `sessions`.
"""

from sessions.store.core import (
    SCHEMA_VERSION,
    STEP_TIMING_FIELDS,
    TABLES,
    LeaseHeld,
    NotAStudyDatabase,
    ParticipantIdInUse,
    Store,
    StoreError,
    StoreVanished,
    dumps,
)

__all__ = [
    "SCHEMA_VERSION", "STEP_TIMING_FIELDS", "TABLES", "LeaseHeld", "NotAStudyDatabase", "ParticipantIdInUse", "Store",
    "StoreError", "StoreVanished", "dumps",
]  # fmt: skip
