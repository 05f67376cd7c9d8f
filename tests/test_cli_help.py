"""The command line as a user sees it stays put: every ``ase-study ... --help`` text is the one
recorded in ``tests/data/cli_help.json`` (written by ``python tests/cli_help.py`` from the
single-module ``study_app/cli.py`` before it became a package; regenerate it only for a change
of the CLI made on purpose)."""

from __future__ import annotations

import json

from cli_help import SNAPSHOT, help_texts


def test_every_commands_help_is_the_recorded_one():
    recorded = json.loads(SNAPSHOT.read_text(encoding="utf-8"))
    now = help_texts()
    assert list(now) == list(recorded), "the commands (or their order) changed"
    for command, text in recorded.items():
        assert now[command] == text, f"{command} --help changed"


def test_the_entry_points_of_the_cli_are_where_they_were():
    """``study_app.cli:main`` is the console script; these three names are imported by scripts and docs."""
    import tomllib
    from pathlib import Path

    from study_app.cli import build_parser, format_report, main

    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    assert pyproject["project"]["scripts"]["ase-study"] == "study_app.cli:main"
    assert callable(main) and callable(format_report) and build_parser().prog == "ase-study"
