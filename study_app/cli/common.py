"""What several verb groups share: the parser class, the flag validators, the default store,
opening a protocol that can run and a store to read."""

from __future__ import annotations

import argparse
import contextlib
import shlex
from typing import Annotated

from pydantic import AfterValidator, Field

from domains.registry import get_plugin
from sessions.run.flags import arg_type

DEFAULT_DB = "ase-study.sqlite"


class Formatter(argparse.HelpFormatter):
    """argparse's help, but a text with line breaks (the examples) keeps its lines; a
    one-paragraph description is still wrapped to the terminal."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        if "\n" in text:
            return "\n".join(indent + line for line in text.splitlines())
        return super()._fill_text(text, width, indent)


class Parser(argparse.ArgumentParser):
    """argparse, with every refusal on one line (usage stays in ``--help``) and the
    examples' lines kept (`Formatter`)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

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


def between(kind: type[int] | type[float], low: float, high: float, words: str):
    """An argparse ``type=`` for a number the CLI takes: a whole number (``int``) or a finite
    number (``float``) from ``low`` to ``high``. Every count and duration has an upper bound,
    so that a typo such as ``--participants 10000000000`` is refused at once in one line
    ("argument --participants: expected <words> from 1 to 10,000, got 10000000000")
    instead of running for hours or hanging."""
    extra = {"allow_inf_nan": False} if kind is float else {}
    return arg_type(Annotated[kind, Field(ge=low, le=high, **extra)], f"{words} from {low:,g} to {high:,g}")


EXAMPLES = "examples:"
"""The heading of every verb's examples (its epilog); `tests/test_cli_examples.py` parses them."""


def examples(*commands: str) -> str:
    """A verb's epilog: ``commands`` (whole ``ase-study ...`` lines), one per line."""
    if not commands or not all(c.startswith("ase-study ") and shlex.split(c) for c in commands):
        raise ValueError(f"examples: expected ase-study command lines, got {commands!r}")
    return "\n".join([EXAMPLES, *(f"  {c}" for c in commands)])


def example_lines(epilog: str | None) -> list[list[str]]:
    """The arguments of each example in ``epilog`` (after ``ase-study``), as a shell splits them."""
    head, _, body = (epilog or "").partition("\n")
    if head != EXAMPLES:
        return []
    return [shlex.split(line)[1:] for line in body.splitlines() if line.strip()]


MAX_PARTICIPANTS = 10_000
"""The most participants a command plans, links, simulates or admits at once."""
MAX_WORKERS = 1024
"""The most local worker processes a command starts."""

participants = between(int, 1, MAX_PARTICIPANTS, "a number of participants")
workers = between(int, 1, MAX_WORKERS, "a number of workers")
__all__ = [
    "DEFAULT_DB",
    "EXAMPLES",
    "MAX_PARTICIPANTS",
    "MAX_WORKERS",
    "Parser",
    "between",
    "check",
    "example_lines",
    "examples",
    "existing_store",
    "participants",
    "runnable_protocol",
    "workers",
]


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
