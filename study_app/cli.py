"""`ase-study`: the one command line of the platform.

Each subcommand is small and loads what it needs lazily, so ``ase-study simulate`` never
imports the web server and ``--help`` is instant.
"""

from __future__ import annotations

import argparse
import json
import sys

from domains.registry import DomainNotAvailable, KNOWN_DOMAINS, get_domain


def _cmd_simulate(args: argparse.Namespace) -> int:
    domain = get_domain(args.domain)
    result = domain.simulate(args)
    print(json.dumps(result) if args.json else domain.format_simulation(result))
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    result = get_domain(args.domain).train(args)
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ase-study", description="Assisted-perception user studies (ASE).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sim = sub.add_parser("simulate", help="run a domain's simulated-user experiment (Algorithm 1)")
    dom_sub = sim.add_subparsers(dest="domain", required=True, metavar="DOMAIN")
    for name, module in KNOWN_DOMAINS.items():
        if module is None:
            continue
        domain = get_domain(name)
        p = dom_sub.add_parser(name, help=domain.description)
        domain.add_simulate_arguments(p)
        p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
        p.set_defaults(func=_cmd_simulate)

    train = sub.add_parser("train", help="train a domain's networks and cache the weights")
    train_sub = train.add_subparsers(dest="domain", required=True, metavar="DOMAIN")
    for name in (n for n, module in KNOWN_DOMAINS.items() if module is not None):
        domain = get_domain(name)
        if domain.train is None:
            continue
        p = train_sub.add_parser(name, help=domain.description)
        if domain.add_train_arguments:
            domain.add_train_arguments(p)
        p.add_argument("--json", action="store_true", help="print one JSON object")
        p.set_defaults(func=_cmd_train)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (DomainNotAvailable, ValueError, FileNotFoundError) as exc:
        print(f"ase-study {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
