"""Simulated participants and the domains' own runs: ``simulate <domain>``, ``simulate-study``,
``sweep <domain>``, ``train <domain>`` and ``power``. The domain verbs get one subcommand per
domain that offers them, with the flags of its plugin."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Annotated

from pydantic import AfterValidator, Field

from domains.registry import get_plugin, loadable_domains
from sessions.protocol import MAX_SEED, protocol_argument
from sessions.run.flags import arg_type
from study_app.cli.common import DEFAULT_DB, MAX_PARTICIPANTS, between, check, examples, participants, runnable_protocol, workers

TRAIN = "train:"  # where the parsed flags of `train <domain>` are kept


def _valid_pid_prefix(text: str) -> bool:
    from sessions.protocol import valid_pid

    return valid_pid(f"{text}-000")


_pid_prefix = arg_type(Annotated[str, check(_valid_pid_prefix)], "letters, digits, - _ . (a participant id prefix)")
_study_name = arg_type(Annotated[str, check(str.strip)], "a study name")


def _png_path(path: Path) -> Path:
    if path.suffix.lower() != ".png":
        raise ValueError(f"expected a .png file name, got {str(path)!r}")
    if not path.parent.is_dir():
        raise ValueError(f"no folder {str(path.parent)!r} to write {path.name} into")
    if path.is_dir():
        raise ValueError(f"{str(path)!r} is a folder; expected a .png file name")
    return path


_sizes = arg_type(
    Annotated[
        list[int],
        check(
            lambda v: min(v) >= 2 and max(v) <= MAX_PARTICIPANTS and len(set(v)) == len(v) and len(v) <= 100,
            f"expected at most 100 different participant counts from 2 to {MAX_PARTICIPANTS:,} each, got {{value}}",
        ),
    ],
    "participant counts separated by commas (4,8,12,16)",
)
_names = arg_type(Annotated[list[str], check(all)], "names separated by commas")
_alpha = arg_type(Annotated[float, Field(gt=0, lt=1)], "a significance level between 0 and 1")
_seed = arg_type(Annotated[int, Field(ge=0, le=MAX_SEED)], f"a seed 0-{MAX_SEED}")
_png = arg_type(Annotated[Path, AfterValidator(_png_path)], "a .png file name")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from sessions.analysis.simulation_report import format_simulation
    from sessions.run.simulate import simulate

    plugin = get_plugin(args.domain)
    result = simulate(plugin, args)
    print(json.dumps(result) if args.json else format_simulation(plugin, result))
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from sessions.extras import require_ray
    from sessions.run.sweep import run_sweep

    require_ray(args.workers, args.ray_address)
    plugin = get_plugin(args.domain)
    result = run_sweep(plugin, args)
    print(json.dumps(result) if args.json else plugin.sweep_command.format(result))
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    from sessions.run.flags import options_from

    command = get_plugin(args.domain).train_command
    result = command.run(options_from(command.Options, args, TRAIN))
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))
    return 0


def _cmd_simulate_study(args: argparse.Namespace) -> int:
    from sessions.run.simulate import simulate_study

    runnable_protocol(args.protocol)
    summary = simulate_study(args.protocol, args.participants, args.db, pace=args.pace, pid_prefix=args.pid_prefix, study_name=args.study)
    eps = summary["episodes"]
    print(
        f"{args.db}: ran {summary['ran']} participants ({summary['resumed']} resumed, {summary['skipped']} already finished); "
        f"episodes finished {eps.get('finished', 0)}, aborted {eps.get('aborted', 0)}"
    )
    return 0


def _cmd_power(args: argparse.Namespace) -> int:
    from sessions.extras import require_ray
    from sessions.run.parallel import TaskFailed
    from sessions.run.power import format_power, plot_power, power_analysis

    require_ray(args.workers, args.ray_address)
    protocol = runnable_protocol(args.protocol)
    if args.pilot is not None and not Path(args.pilot).is_file():
        raise ValueError(f"--pilot: no database at {args.pilot}")
    try:
        result = power_analysis(
            protocol,
            args.participants,
            args.studies,
            args.seed,
            alpha=args.alpha,
            measures=args.measure,
            conditions=args.conditions,
            workers=args.workers,
            ray_address=args.ray_address,
            pilot=args.pilot,
        )
    except TaskFailed as exc:
        raise ValueError(str(exc)) from exc
    if args.plot:
        plot_power(result, args.plot)
    print(json.dumps(result) if args.json else format_power(result))
    return 0


def _per_domain(sub, verb: str, help_: str, declared, add_arguments, func, json_help: str, extra: str) -> None:
    """``ase-study VERB DOMAIN ...``: one subcommand per loadable domain whose plugin declares
    the verb (a broken domain is named by ``ase-study domains``, not here). Each gets the
    examples ``ase-study VERB DOMAIN`` and the same with ``extra`` (flags every domain's
    VERB has)."""
    offered = {name: plugin for name, plugin in loadable_domains().items() if declared(plugin)}
    parser = sub.add_parser(verb, help=help_)
    domains = parser.add_subparsers(dest="domain", required=True, metavar="DOMAIN", help="the domain (see ase-study domains)")
    firsts = []
    for name, plugin in offered.items():
        p = domains.add_parser(name, help=plugin.description)
        add_arguments(p, plugin)
        p.add_argument("--json", action="store_true", help=json_help)
        p.set_defaults(func=func)
        first = f"ase-study {verb} {name}{_quick(p)}"
        p.epilog = examples(first, f"{first} {extra}")
        firsts.append(first)
    parser.epilog = examples(*firsts[:3]) if firsts else None


def _quick(parser: argparse.ArgumentParser) -> str:
    """`` --preset tiny`` for a domain that has such a preset (carracing: minutes, not half an
    hour of training first), so that its examples are the ones to try first."""
    preset = parser._option_string_actions.get("--preset")
    return " --preset tiny" if preset is not None and "tiny" in (preset.choices or ()) else ""


def add_simulate(sub) -> None:
    from sessions.run.simulate import add_simulation_arguments

    _per_domain(
        sub,
        "simulate",
        "run a domain's simulation protocol with simulated participants (Algorithm 1)",
        lambda plugin: plugin.simulation is not None,
        add_simulation_arguments,
        _cmd_simulate,
        "print one JSON object instead of a table",
        "--episodes 2 --seed 1 --json",
    )


def add_train(sub) -> None:
    from sessions.run.flags import add_model_flags

    _per_domain(
        sub,
        "train",
        "train a domain's networks and cache the weights",
        lambda plugin: plugin.train_command is not None,
        lambda p, plugin: add_model_flags(p, plugin.train_command.Options, TRAIN),
        _cmd_train,
        "print one JSON object",
        "--json",
    )


def add_sweep(sub) -> None:
    from sessions.run.sweep import add_sweep_arguments

    _per_domain(
        sub,
        "sweep",
        "run a domain's simulation over a grid of settings and seeds (e.g. carracing's delays, Q5)",
        lambda plugin: plugin.sweep_command is not None,
        lambda p, plugin: add_sweep_arguments(p, plugin, workers),
        _cmd_sweep,
        "print one JSON object instead of a table",
        "--workers 2 --json",
    )


def add_simulate_study(sub) -> None:
    sim_study = sub.add_parser(
        "simulate-study",
        help="run a whole protocol with simulated participants (a dry run)",
        epilog=examples(
            "ase-study simulate-study gridnav --participants 4 --db dry-run.sqlite",
            "ase-study simulate-study lander_sim --participants 2 --pace 0.05 --pid-prefix watch",
        ),
    )
    sim_study.add_argument("protocol", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    sim_study.add_argument("--participants", type=participants, default=12, help="simulated participants to run (default 12)")
    sim_study.add_argument("--db", default=DEFAULT_DB, help=f"SQLite store (default {DEFAULT_DB})")
    sim_study.add_argument(
        "--pace", type=between(float, 0, 60, "seconds"), default=0.0, help="seconds per simulated step, to watch a dry run live"
    )
    sim_study.add_argument(
        "--pid-prefix",
        type=_pid_prefix,
        default="sim",
        help="simulated participants are PREFIX-000, PREFIX-001, ... (default sim); runs with different prefixes can share a database",
    )
    sim_study.add_argument(
        "--study",
        type=_study_name,
        default=None,
        help="run as a study of this name instead of the protocol's (a dry run beside a live study)",
    )
    sim_study.set_defaults(func=_cmd_simulate_study)


def add_power(sub) -> None:
    pw = sub.add_parser(
        "power",
        help="power of a protocol per sample size, from simulated studies or a pilot study",
        description="Simulate whole studies of PROTOCOL (a fresh seed per study) with its simulated participants, "
        "their options drawn per participant as simulated_user.vary says, analyse each as analyze does "
        "(repeated-measures ANOVA of the measure over the compared conditions) and report the fraction with "
        "p < alpha per sample size, with a 95% Wilson interval. Sample sizes must be whole counterbalancing "
        "cycles (a multiple of the protocol's number of orders, see protocol plan): an incomplete cycle is not "
        "the design a careful experimenter runs, so such counts are refused rather than warned about.",
        epilog=examples(
            "ase-study power gridnav_sim --participants 4,8,12 --studies 100",
            "ase-study power gridnav_sim --participants 8,16 --workers 4 --plot power.png",
            "ase-study power gridnav --participants 8,16 --pilot pilot.sqlite",
        ),
    )
    pw.add_argument("protocol", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    pw.add_argument(
        "--participants",
        type=_sizes,
        required=True,
        metavar="N,N,...",
        help="sample sizes, e.g. 4,8,12,16 (each a multiple of the counterbalancing cycle)",
    )
    pw.add_argument(
        "--studies", type=between(int, 1, 100_000, "a number of studies"), default=200, help="studies per sample size (default 200)"
    )
    pw.add_argument("--seed", type=_seed, default=0, help="seed of the whole analysis; study k of size n gets its own (default 0)")
    pw.add_argument(
        "--measure",
        type=_names,
        default=None,
        metavar="M[,M...]",
        help="measures to test (default: the domain's paper measure, e.g. gridnav time_to_goal)",
    )
    pw.add_argument(
        "--conditions",
        type=_names,
        default=None,
        metavar="A,B[,...]",
        help="conditions compared (default: the paper's for its measure, otherwise every condition run)",
    )
    pw.add_argument("--alpha", type=_alpha, default=0.05, help="significance level (default 0.05)")
    where = pw.add_mutually_exclusive_group()
    where.add_argument("--workers", type=workers, default=1, help="local Ray workers (default 1: no Ray, this process)")
    where.add_argument(
        "--ray-address", default=None, metavar="ADDR", help="run on an existing Ray cluster (ray://HOST:10001, HOST:6379 or auto)"
    )
    pw.add_argument(
        "--pilot",
        default=None,
        metavar="DB",
        help="instead of simulating, bootstrap from a pilot study's store (read-only): participants drawn "
        "from a normal with the pilot's per-condition means and covariance",
    )
    pw.add_argument("--json", action="store_true", help="print the result as one JSON object")
    pw.add_argument("--plot", type=_png, default=None, metavar="FILE.png", help="draw the power curve into this PNG")
    pw.set_defaults(func=_cmd_power)


COMMANDS = {
    "simulate": add_simulate,
    "train": add_train,
    "sweep": add_sweep,
    "simulate-study": add_simulate_study,
    "power": add_power,
}
