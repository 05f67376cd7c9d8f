"""2D navigation with an incomplete mental map (paper section 4.2.1)."""

from __future__ import annotations

import argparse

from domains.base import Controls, Domain, LazyStudy
from domains.gridnav.world import FORWARD, STAY, TURN_LEFT, TURN_RIGHT


def _make_env(**kwargs):
    from domains.gridnav.env import GridNavEnv

    return GridNavEnv(**kwargs)


def _add_simulate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=int, default=10, help="episodes per condition (default 10)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--user-theta", type=float, default=0.0,
                   help="how much of set (a) the simulated user knows, in [0, 1] (default 0: none, as in the study)")
    p.add_argument("--user-dyn-smoothing", type=float, default=0.2, help="simulated user's dynamics noise (default 0.2)")


def _simulate(args: argparse.Namespace) -> dict:
    from domains.gridnav.experiment import run_experiment

    if args.episodes < 1:
        raise ValueError("--episodes must be at least 1")
    if not 0.0 <= args.user_theta <= 1.0:
        raise ValueError("--user-theta must be in [0, 1]")
    result = run_experiment(args.episodes, args.seed, user_theta=args.user_theta, user_dyn_smoothing=args.user_dyn_smoothing)
    return result.to_json()


def _format(result: dict) -> str:
    from domains.gridnav.experiment import format_result

    return format_result(result)



DOMAIN = Domain(
    name="gridnav",
    env_id="ase/GridNav-v0",
    description="2D navigation to a goal pose from reports of nearby objects",
    conditions=("unassisted", "random", "naive_ase", "ase"),
    controls=Controls(
        keys={"a": TURN_LEFT, "d": TURN_RIGHT, "w": FORWARD, "s": STAY},
        legend={"W": "move forward", "A": "turn left", "D": "turn right", "S": "stay and look again"},
    ),
    make_env=_make_env,
    add_simulate_arguments=_add_simulate_arguments,
    simulate=_simulate,
    format_simulation=_format,
    study=LazyStudy("domains.gridnav.study"),
)
