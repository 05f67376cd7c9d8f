"""The durable store: every step of every participant, committed as it happens.

- `sessions.store.schema`: the tables, their versions, the migrations of older files;
- `sessions.store.connection`: opening a database (SQLite in WAL mode, read-only for
  readers, or PostgreSQL) and refusing what is not one, in one place;
- `sessions.store.writer`: `Store`, the writer a running study holds;
- `sessions.store.readers`: `Reader`, every query; read-only when opened on its own;
- `sessions.store.leases`: one runner per participant;
- `sessions.store.postgres`: the PostgreSQL connection behind the same interface;
- `sessions.store.outage`: a database away (a server restarting, a full disk), waited out;
- `sessions.store.errors`: what the store refuses, one line each;
- `sessions.store.export`: every table as CSV (and Parquet), with a codebook;
- `sessions.store.codebook`: what every exported column means;
- `sessions.store.provenance`: the versions of code, domain and libraries behind a study.

Imports `domains.base` and `sessions.extras`; nothing else of `sessions`.
"""

from sessions.store.connection import Connection
from sessions.store.errors import NotAStudyDatabase, StoreError, StoreUnavailable, StoreVanished
from sessions.store.leases import LEASE_TTL_S, LeaseHeld, Leases
from sessions.store.readers import Reader
from sessions.store.schema import SCHEMA_VERSION, STEP_TIMING_FIELDS, TABLES, dumps
from sessions.store.writer import ParticipantIdInUse, Store

__all__ = [
    "LEASE_TTL_S", "SCHEMA_VERSION", "STEP_TIMING_FIELDS", "TABLES", "Connection", "LeaseHeld", "Leases",
    "NotAStudyDatabase", "ParticipantIdInUse", "Reader", "Store", "StoreError", "StoreUnavailable", "StoreVanished",
    "dumps",
]  # fmt: skip
