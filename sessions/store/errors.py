"""What the store refuses or cannot do, each one line naming the database."""

from __future__ import annotations


class StoreError(ValueError):
    """A database that cannot be used as asked (one line, naming the file)."""


class NotAStudyDatabase(StoreError):
    pass


class StoreVanished(StoreError):
    """The database file was removed or replaced while it was open."""


class StoreUnavailable(StoreError):
    """The database is away: unreachable (a PostgreSQL server restarting) or its disk full
    (`sessions.store.outage`)."""
