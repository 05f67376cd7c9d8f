"""Protocol files: ``protocol check``, ``protocol plan``, ``protocols`` (the shipped ones) and
``init`` (a study folder to start from)."""

from __future__ import annotations

import argparse
import json
import sys

from sessions.protocol import protocol_argument
from study_app.cli.common import examples, participants


def _cmd_protocol_check(args: argparse.Namespace) -> int:
    from sessions.protocol import ProtocolError, load_protocol

    ok = True
    for path in args.files:
        try:
            p = load_protocol(path)
        except ProtocolError as exc:
            ok = False
            for line in exc.errors:
                print(line, file=sys.stderr)
            continue
        episodes = sum(b.episodes for b in p.blocks)
        print(f"{path}: ok ({p.domain}, {len(p.blocks)} blocks, {episodes} episodes per participant)")
    return 0 if ok else 1


def _cmd_protocol_plan(args: argparse.Namespace) -> int:
    from sessions.protocol import load_protocol
    from sessions.protocol.schedule import format_plan

    print(format_plan(load_protocol(args.file), args.participants))
    return 0


def _cmd_protocols(args: argparse.Namespace) -> int:
    from sessions.protocol.scaffold import format_protocols, list_protocols

    rows = list_protocols()
    print(json.dumps(rows) if args.json else format_protocols(rows))
    return 0


def _cmd_init(args: argparse.Namespace) -> int:
    from sessions.protocol.scaffold import init_study

    files = init_study(args.folder, args.source)
    print(f"{args.folder}: wrote {', '.join(f.name for f in files)}; next: cd {args.folder} && ase-study protocol check protocol.yaml")
    return 0


def add_protocols(sub) -> None:
    protos = sub.add_parser(
        "protocols",
        help="list the shipped protocols (any command takes one's name for a protocol file)",
        epilog=examples("ase-study protocols", "ase-study protocols --json"),
    )
    protos.add_argument("--json", action="store_true", help="print one JSON list")
    protos.set_defaults(func=_cmd_protocols)


def add_init(sub) -> None:
    init = sub.add_parser(
        "init",
        help="make a study folder: a shipped protocol to edit, a README of the next commands, a .gitignore",
        epilog=examples("ase-study init my-study", "ase-study init my-lander-study --from lander"),
    )
    init.add_argument("folder", metavar="DIR", help="a new (or empty) folder")
    init.add_argument(
        "--from",
        dest="source",
        default="gridnav",
        metavar="NAME",
        help="the shipped protocol to start from (default gridnav; see ase-study protocols)",
    )
    init.set_defaults(func=_cmd_init)


def add_protocol(sub) -> None:
    proto = sub.add_parser(
        "protocol",
        help="check a protocol file or print its schedules",
        epilog=examples("ase-study protocol check my-study/protocol.yaml", "ase-study protocol plan gridnav --participants 4"),
    )
    proto_sub = proto.add_subparsers(dest="protocol_command", required=True, metavar="ACTION", help="check or plan")
    check = proto_sub.add_parser(
        "check",
        help="validate protocol files (exit 0 only when all are valid)",
        epilog=examples("ase-study protocol check gridnav lander mnist"),
    )
    check.add_argument("files", nargs="+", type=protocol_argument, help="protocol files or shipped protocols' names")
    check.set_defaults(func=_cmd_protocol_check)
    plan = proto_sub.add_parser(
        "plan",
        help="print every participant's schedule",
        epilog=examples("ase-study protocol plan gridnav", "ase-study protocol plan lander --participants 4"),
    )
    plan.add_argument("file", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    plan.add_argument("--participants", type=participants, default=12, help="participants to plan for (default 12)")
    plan.set_defaults(func=_cmd_protocol_plan)


COMMANDS = {"protocols": add_protocols, "init": add_init, "protocol": add_protocol}
