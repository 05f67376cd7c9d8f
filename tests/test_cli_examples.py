"""The command line helps: ``ase-study`` alone prints the help, ``--version`` the version,
every command's help ends in examples that the real parser accepts (so they cannot rot), and
every argument says what it does."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest
from cli_help import walk

from study_app import __version__
from study_app.cli import build_parser, main
from study_app.cli.common import EXAMPLES, example_lines

PARSERS = list(walk(build_parser(), ("ase-study",)))
IDS = [" ".join(path) for path, _ in PARSERS]


@pytest.mark.parametrize("path, parser", PARSERS, ids=IDS)
def test_every_command_has_examples_the_parser_accepts(path, parser):
    assert f"\n{EXAMPLES}\n  ase-study " in parser.format_help(), f"{' '.join(path)} --help has no examples"
    lines = example_lines(parser.epilog)
    assert 1 <= len(lines) <= 3
    for argv in lines:
        assert tuple(argv[: len(path) - 1]) == path[1:], f"{argv} is not an example of {' '.join(path)}"
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err):
                args = build_parser().parse_args(argv)
        except SystemExit:
            pytest.fail(f"the example 'ase-study {' '.join(argv)}' does not parse: {err.getvalue().strip()}")
        assert callable(args.func)


@pytest.mark.parametrize("path, parser", PARSERS, ids=IDS)
def test_every_argument_has_help(path, parser):
    missing = [
        "/".join(a.option_strings) or a.dest
        for a in parser._actions
        if not isinstance(a, argparse._HelpAction) and (not a.help or a.help == argparse.SUPPRESS or not a.help.strip())
    ]
    assert missing == [], f"{' '.join(path)}: no help for {missing}"


def test_an_examples_epilog_keeps_its_lines():
    """Examples stay one per line however wide the terminal; a description is still wrapped."""
    text = next(p for path, p in PARSERS if path == ("ase-study", "power")).format_help()
    assert "\n  ase-study power gridnav_sim --participants 4,8,12 --studies 100\n" in text
    first = next(line for line in text.splitlines() if line.startswith("Simulate whole studies of PROTOCOL"))
    assert "rather than warned about" not in first  # the one-paragraph description is wrapped


def test_no_arguments_prints_the_help(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: ase-study") and "simulate-study" in out and EXAMPLES in out


def test_version_prints_the_package_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"ase-study {__version__}"
    with pytest.raises(SystemExit) as exit_:
        main(["--debug", "--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out.strip() == f"ase-study {__version__}"
