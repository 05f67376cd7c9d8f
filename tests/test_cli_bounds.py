"""Every number the command line takes has an upper bound: a huge count or duration is
refused at once in one line naming the flag and the bound (``protocol plan`` and ``links``
with ``--participants 10000000000`` once hung). The flags of ``simulate``, ``sweep`` and
``train`` come from models (`sessions.run.flags`) that check their bounds after parsing:
``simulate``'s own are checked here through the command line."""

from __future__ import annotations

import argparse

import pytest
from cli_help import walk

from study_app.cli import build_parser


def _numeric_actions():
    for path, parser in walk(build_parser(), ("ase-study",)):
        for action in parser._actions:
            if not action.option_strings or action.type is None or ":" in action.dest:
                continue
            if path[1] == "simulate" and action.dest in ("episodes", "seed"):  # `RunFlags`, below
                continue
            try:
                value = action.type("1")
            except (argparse.ArgumentTypeError, ValueError, TypeError):
                continue
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                yield " ".join(path), action


ACTIONS = list(_numeric_actions())


def test_the_walk_finds_the_counts():
    flags = {(cmd, a.option_strings[0]) for cmd, a in ACTIONS}
    assert {("ase-study protocol plan", "--participants"), ("ase-study links", "--participants"), ("ase-study serve", "--port")} <= flags


@pytest.mark.parametrize("cmd, action", ACTIONS, ids=[f"{c} {a.option_strings[0]}" for c, a in ACTIONS])
@pytest.mark.parametrize("huge", ["1" + "0" * 30, "1e308"])
def test_a_huge_number_is_refused_naming_the_bound(cmd, action, huge):
    with pytest.raises(argparse.ArgumentTypeError) as err:
        action.type(huge)
    assert " to " in str(err.value) or "-" in str(err.value), str(err.value)  # the bound is named ("1 to 10,000", "0-65535")


@pytest.mark.parametrize(
    "flag, huge, message",
    [("--episodes", "10000000000", "--episodes must be at most 10000"), ("--seed", "1" + "0" * 30, "--seed must be at most")],
)
def test_simulate_refuses_a_huge_run_naming_the_bound(flag, huge, message, capsys):
    from study_app.cli import main

    assert main(["simulate", "gridnav", flag, huge]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "lander", "--max-steps", "10000000000"], "--max-steps must be at most 100000"),
        (["simulate", "carracing", "--max-steps", "10000000000"], "--max-steps must be at most 100000"),
        (["simulate", "indoor", "--obs-every", "10000000000"], "--obs-every must be at most 1000"),
        (["simulate", "mnist", "--rounds", "10000000000"], "--rounds must be at most 1000"),
        (["simulate", "mnist", "--fit-iterations", "10000000000"], "--fit-iterations must be at most 1000000"),
        (["simulate", "gridnav", "--user", "temperature", "--user-temperature", "1e308"], "--user-temperature must be at most 1000"),
        (["simulate", "lander", "--user", "noisy", "--user-lapse-steps", "1e308"], "--user-lapse-steps must be at most 100000"),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_the_domains_counts_have_upper_bounds_too(argv, message, capsys):
    from study_app.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
