"""`ase-study`: the one command line of the platform.

One module per verb group, each with a ``COMMANDS`` table (verb -> the function that adds its
subparser): `study_app.cli.simulate` (simulate, train, sweep, simulate-study, power),
`study_app.cli.domains` (domains, check-domain, new-domain), `study_app.cli.protocol`
(protocols, init, protocol), `study_app.cli.serve` (serve, links), `study_app.cli.bot` (bot) and `study_app.cli.analysis`
(replay, analyze, export); `study_app.cli.common` holds what they share and
`study_app.cli.errors` the one error path. A verb loads what it needs lazily, so
``ase-study simulate`` never imports the web server and ``--help`` is instant.
"""

from __future__ import annotations

import argparse
import sys

from study_app import __version__
from study_app.cli import analysis, bot, domains, protocol, serve, simulate
from study_app.cli.analysis import format_report
from study_app.cli.common import Parser, examples
from study_app.cli.errors import run_command

GROUPS = (simulate, domains, protocol, serve, analysis, bot)
# the order ``ase-study --help`` lists the verbs in
ORDER = (
    "simulate",
    "train",
    "sweep",
    "domains",
    "protocols",
    "init",
    "protocol",
    "serve",
    "links",
    "bot",
    "simulate-study",
    "replay",
    "analyze",
    "power",
    "export",
    "check-domain",
    "new-domain",
)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="ase-study",
        description="Assisted-perception user studies (ASE). Each command has its own --help.",
        epilog=examples(
            "ase-study protocols",
            "ase-study simulate gridnav --episodes 2",
            "ase-study serve gridnav --db study.sqlite",
        ),
    )
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    parser.add_argument("--version", action="version", version=f"ase-study {__version__}", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", help="what to do (the verbs below)")
    commands = {verb: add for group in GROUPS for verb, add in group.COMMANDS.items()}
    if sorted(commands) != sorted(ORDER):  # a verb added to a group but not to ORDER, or the reverse
        raise RuntimeError(f"study_app.cli.ORDER {sorted(ORDER)} does not match the groups' verbs {sorted(commands)}")
    for verb in ORDER:
        commands[verb](sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Every refusal is one line per problem, ``ase-study CMD: error: ...``, exit code 2
    (``--debug`` shows the traceback too; `study_app.cli.errors`). ``ase-study`` alone prints the help."""
    words = sys.argv[1:] if argv is None else argv
    if words == ["--version"]:  # without building the parser (it loads every domain)
        print(f"ase-study {__version__}")
        return 0
    if not words:
        build_parser().print_help()
        return 0
    return run_command(build_parser().parse_args(argv))


__all__ = ["build_parser", "format_report", "main"]
