"""Lunar Lander with a tilt indicator (paper section 4.2.2, Q2: a perception bias ASE must learn).

Light on purpose: the CLI imports every DOMAIN for ``--help``, so Box2D, torch and PIL load
only inside the functions below.

For the study app (real-time play): ``controls`` holds the arrow keys (held = thruster on)
at 15 steps/s with ``idle_action`` when no key is held; ``extras["render_screen"](env,
shown, practice=...)`` draws the participant's frame (body dimmed, indicator at ``shown``;
practice: body in full colour); ``extras["make_assistant"](condition)`` builds a
condition's assistant (the shown observation is the indicator angle, a float);
``extras["step_measures"]`` / ``extras["episode_summary"]`` are the dependent measures;
``extras["protocol"]`` the original study's episode counts; practice episodes reset with
``options=extras["practice_options"]``. ``study`` holds the session hooks
(`domains.lander.study`); its screen must be bound to the episode's env.
"""

from __future__ import annotations

import argparse

from domains.base import Controls, Domain, LazyStudy
from domains.lander.actions import LEFT, NOOP, RIGHT

USERS = ("half", "offset", "unbiased")  # mirrors domains.lander.users.USERS (checked in tests)


def _make_env(**kwargs):
    from domains.lander.env import TiltLanderEnv

    return TiltLanderEnv(**kwargs)


def _render_screen(env, shown, *, practice: bool = False, **kwargs):
    from domains.lander.render import render_screen

    return render_screen(env, float(shown), practice=practice, **kwargs)


def _make_assistant(condition: str, **kwargs):
    from domains.lander.models import make_assistant

    return make_assistant(condition, **kwargs)


def _step_measures(info, next_info, participant):
    from domains.lander.experiment import step_measures

    return step_measures(info, next_info, participant)


def _episode_summary(episode):
    from domains.lander.experiment import episode_summary

    return episode_summary(episode)



def _add_simulate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=int, default=10, help="unassisted and ASE evaluation episodes each (default 10, as in the study)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--user", choices=USERS, default="half",
                   help="simulated user: perceives half the angle (the original's), a constant offset, or the truth (default half)")
    p.add_argument("--train-episodes", type=int, default=5, help="ASE training episodes, refit after each (default 5)")


def _simulate(args: argparse.Namespace) -> dict:
    from domains.lander.experiment import run_experiment

    if args.episodes < 1:
        raise ValueError("--episodes must be at least 1")
    if args.train_episodes < 0:
        raise ValueError("--train-episodes must be at least 0")
    return run_experiment(args.episodes, args.seed, args.user, train_episodes=args.train_episodes).to_json()


def _format(result: dict) -> str:
    from domains.lander.experiment import format_result

    return format_result(result)


DOMAIN = Domain(
    name="lander",
    env_id="ase/TiltLander-v0",
    description="Lunar Lander with a tilt indicator: keep the lander level as it descends",
    conditions=("unassisted", "ase"),
    controls=Controls(
        keys={"ArrowLeft": LEFT, "ArrowRight": RIGHT},
        legend={"← (hold)": "left thruster: turns the lander counter-clockwise",
                "→ (hold)": "right thruster: turns the lander clockwise"},
        realtime=True,
        rate_hz=15,
        idle_action=NOOP,
    ),
    make_env=_make_env,
    add_simulate_arguments=_add_simulate_arguments,
    simulate=_simulate,
    format_simulation=_format,
    extras={
        "render_screen": _render_screen,
        "make_assistant": _make_assistant,
        "step_measures": _step_measures,
        "episode_summary": _episode_summary,
        "practice_options": {"practice": True},
        "protocol": {"practice": 5, "unassisted": 10, "train": 5, "ase": 10, "max_steps": 150},
    },
    study=LazyStudy("domains.lander.study"),
)
