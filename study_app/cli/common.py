"""What several verb groups share: the parser class, the flag validators, the default store,
opening a protocol that can run and a store to read."""

from __future__ import annotations

import argparse
import contextlib
from typing import Annotated

from pydantic import AfterValidator, Field

from domains.registry import get_plugin
from sessions.run.flags import arg_type, count

DEFAULT_DB = "ase-study.sqlite"


class Parser(argparse.ArgumentParser):
    """argparse, with every refusal on one line (usage stays in ``--help``)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def check(test, message: str = ""):
    """A validator for `arg_type`: refuses a value ``test`` finds wrong (``message``: the
    whole refusal; empty: "expected <words>, got <text>")."""

    def check(value):
        if not test(value):
            raise ValueError(message.format(value=value))
        return value

    return AfterValidator(check)


seconds = arg_type(Annotated[float, Field(ge=0, allow_inf_nan=False)], "seconds (a finite number >= 0)")
__all__ = ["DEFAULT_DB", "Parser", "check", "count", "existing_store", "runnable_protocol", "seconds"]


def runnable_protocol(path: str):
    """Load a protocol and refuse, clearly, one whose domain cannot run yet."""
    from sessions.protocol import load_protocol

    protocol = load_protocol(path)
    get_plugin(protocol.domain)  # raises DomainNotAvailable for a domain that does not load
    return protocol


@contextlib.contextmanager
def existing_store(path: str):
    """Open an ase-study database read-only (replay, export never create or change one)."""
    from sessions.store import Reader

    store = Reader.open(path)
    try:
        yield store
    finally:
        store.close()
