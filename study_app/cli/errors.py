"""The one error path of every verb: a refusal becomes one line per problem,
``ase-study CMD: error: ...``, and exit code 2 (``--debug`` shows the traceback too).

A verb raises; it never prints its own error. What counts as a refusal: bad input
(`ValueError`, which `ProtocolError`, `StoreError`, `MissingExtra` and `LeaseHeld` are), a
domain that does not load (`DomainNotAvailable`), the file system (`OSError`), the database
(`sqlite3.Error`), input nested too deeply or too big to hold. Anything else is a bug and
keeps its traceback.
"""

from __future__ import annotations

import argparse
import sqlite3
import sys
import traceback

from domains.registry import DomainNotAvailable

REFUSALS = (DomainNotAvailable, ValueError, OSError, sqlite3.Error, RecursionError, MemoryError)


def run_command(args: argparse.Namespace) -> int:
    """Run the parsed command; its exit code, or 2 for a refusal and 130 for Ctrl-C."""
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"ase-study {args.command}: interrupted", file=sys.stderr)
        return 130
    except REFUSALS as exc:
        if args.debug:
            traceback.print_exc()
        for line in problems(exc):
            print(f"ase-study {args.command}: error: {line}", file=sys.stderr)
        return 2


def problems(exc: BaseException) -> list[str]:
    """The lines a refusal prints: a protocol's every problem, anything else's one line."""
    from sessions.protocol import ProtocolError

    return exc.errors if isinstance(exc, ProtocolError) else [one_line(exc)]


def one_line(exc: BaseException) -> str:
    if isinstance(exc, sqlite3.Error):
        from sessions.store.connection import describe

        return f"database: {describe(exc)}"
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        return f"{exc.filename}: {exc.strerror}"
    if isinstance(exc, RecursionError):
        return "input nested too deeply"
    if isinstance(exc, MemoryError):
        return "out of memory"
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text
