"""Every ``ase-study ... --help`` text, for `tests/test_cli_help.py`'s before/after comparison.

``python tests/cli_help.py`` writes ``tests/data/cli_help.json`` (command -> its help text) from
the parser as it is now: run it when a verb, flag or help text changes on purpose, and commit
the file with the change. The texts are made with the shipped domains only (another installed
domain would add its own commands) and 100 columns, so they do not depend on the terminal or
on what else is installed.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SNAPSHOT = ROOT / "tests" / "data" / "cli_help.json"
COLUMNS = "100"


def walk(parser: argparse.ArgumentParser, path: tuple[str, ...]):
    """Every (command path, parser) of ``parser`` and its subcommands, depth first."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from walk(sub, (*path, name))


def help_texts() -> dict[str, str]:
    """``"ase-study simulate gridnav"`` -> what ``ase-study simulate gridnav --help`` prints."""
    from domains import registry
    from study_app.cli import build_parser

    declared = registry._declared
    shipped = {name: entry for name, entry in declared().items() if entry[0].distribution == "ase-study"}
    old_columns = os.environ.get("COLUMNS")
    registry._declared = lambda: shipped  # type: ignore[assignment]
    os.environ["COLUMNS"] = COLUMNS
    try:
        return {" ".join(path): parser.format_help() for path, parser in walk(build_parser(), ("ase-study",))}
    finally:
        registry._declared = declared  # type: ignore[assignment]
        if old_columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old_columns


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    texts = help_texts()
    SNAPSHOT.write_text(json.dumps(texts, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"wrote {len(texts)} help texts to {SNAPSHOT.relative_to(ROOT)}")
