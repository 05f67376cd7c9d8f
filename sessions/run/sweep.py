"""``ase-study sweep <domain>``: a domain's simulation at every point of a grid.

The domain's `SweepCommand` says what the points are (each one ``ase-study simulate
<domain> ARGV``, through the same protocol, runner, store and analysis as any simulation)
and how their reports add up; the points run through `sessions.run.parallel.run_parallel`,
in this process or on Ray (``--workers K``, ``--ray-address ADDR``). A point depends only
on its own arguments, so the result is the same for any number of workers.
"""

from __future__ import annotations

import argparse

from domains.base import DomainPlugin, SweepCommand
from sessions.run.flags import add_model_flags, count, options_from
from sessions.run.parallel import run_parallel
from sessions.run.simulate import run_simulation


def sweep_command_of(plugin: DomainPlugin) -> SweepCommand:
    """The domain's `SweepCommand`; a one-line error for a domain that has none."""
    if plugin.sweep_command is None:
        raise ValueError(f"domain {plugin.name!r} has no sweep")
    return plugin.sweep_command


SWEEP = "sweep:"  # where the parsed flags of the domain's sweep are kept


def add_sweep_arguments(parser: argparse.ArgumentParser, plugin: DomainPlugin, workers_type=count) -> None:
    """The domain's sweep flags (from `SweepCommand.Options`), then where the points run."""
    add_model_flags(parser, sweep_command_of(plugin).Options, SWEEP)
    parser.add_argument("--workers", type=workers_type, default=1, help="run points on K local Ray workers (default 1: this process)")
    parser.add_argument("--ray-address", default=None, help="run points on an existing Ray cluster instead (its workers need this package)")


def run_point(task: tuple[str, list[str]]) -> dict:
    """One point: ``ase-study simulate DOMAIN ARGV`` as a function (a worker's task)."""
    domain, argv = task
    return run_simulation(domain, argv)


def run_sweep(plugin: DomainPlugin, args: argparse.Namespace) -> dict:
    command = sweep_command_of(plugin)
    options = options_from(command.Options, args, SWEEP)
    command.prepare(options)
    tasks = [(plugin.name, argv) for argv in command.points(options)]
    reports = run_parallel(run_point, tasks, workers=args.workers, ray_address=args.ray_address, desc=f"{plugin.name} sweep")
    return command.aggregate(options, reports)
