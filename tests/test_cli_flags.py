"""The generic CLI: `simulate`, `sweep` and `train` flags come from typed declarations
(pydantic fields, their descriptions the help), bad values are one line naming the flag,
the report is built from the `Simulation` declaration, and no domain parses a command line."""

import argparse
import ast
import contextlib
import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path
from typing import Annotated

import pytest
from pydantic import Field

from domains.base import DomainOptions, SimulatedUser, Simulation
from domains.gridnav.plugin import GridNavOptions, GridNavPlugin
from domains.registry import ENTRY_POINT_GROUP
from sessions.analysis.simulation_report import format_simulation
from sessions.run.flags import add_model_flags, arg_type, options_from
from sessions.run.simulate import configure_simulation, simulation_parser, simulation_values

ROOT = Path(__file__).resolve().parents[1]


class ToyOptions(GridNavOptions):
    new_option: int = Field(3, ge=1, description="a toy option nobody wrote a flag for")


class ShyOptions(DomainOptions):
    shyness: float = Field(0.5, ge=0, le=1, description="how rarely the toy user looks up")


class Toy(GridNavPlugin):
    name = "toy"
    Options = ToyOptions

    def simulated_users(self):
        return {**super().simulated_users(), "shy": SimulatedUser(ShyOptions, lambda *a: None, "a shy toy user")}


def _help(plugin) -> str:
    return " ".join(simulation_parser(plugin).format_help().split())


def test_a_new_option_and_a_new_user_option_get_flags_with_their_descriptions():
    text = _help(Toy())
    assert "--new-option NEW_OPTION a toy option nobody wrote a flag for (default 3)" in text
    assert "--user-shyness SHYNESS --user shy: how rarely the toy user looks up (default 0.5)" in text
    assert "--user {bayes,dynamics,forgetful,temperature,shy}" in text
    assert "--new-option" not in _help(GridNavPlugin())  # it is the toy's option, not gridnav's


def _configured(plugin, argv: list[str]) -> dict:
    import yaml

    values = simulation_values(plugin, simulation_parser(plugin).parse_args(argv))
    data = yaml.safe_load((ROOT / "protocols" / f"{plugin.simulation.protocol}.yaml").read_text())
    return configure_simulation(plugin, data, values)


def test_flags_land_in_the_protocol_and_are_validated_by_the_models():
    toy = Toy()
    data = _configured(
        toy, ["--new-option", "7", "--episodes", "3", "--seed", "9", "--no-end-at-goal", "--user", "shy", "--user-shyness", "0.25"]
    )
    assert data["options"]["new_option"] == 7 and data["options"]["end_at_goal"] is False and data["seed"] == 9
    assert data["simulated_user"] == {"name": "shy", "options": {"shyness": 0.25}}  # another user: its own defaults
    assert [b["episodes"] for b in data["blocks"]] == [3 * len(b["conditions"]) for b in data["blocks"]]
    for argv, line in [
        (["--new-option", "0"], "--new-option must be at least 1"),
        (["--user-shyness", "2"], "--user-shyness is not an option of --user bayes"),
        (["--user", "shy", "--user-shyness", "2"], "--user-shyness must be at most 1"),
        (["--episodes", "0"], "--episodes must be at least 1"),
        (["--dyn-smoothing", "-0.5"], "--dyn-smoothing must not be negative"),
    ]:
        with pytest.raises(ValueError, match=line):
            _configured(toy, argv)


@pytest.mark.parametrize(
    "argv, line",
    [
        (["simulate", "gridnav", "--layout-seed", "-1"], "ase-study simulate: error: --layout-seed must not be negative"),
        (["simulate", "gridnav", "--user-lapse", "1.5"], "ase-study simulate: error: --user-lapse must be at most 1.0"),
        (["simulate", "gridnav", "--episodes", "x"], "argument --episodes: expected a whole number, got 'x'"),
        (["simulate", "gridnav", "--layout", "round"], "argument --layout: invalid choice: 'round'"),
    ],
)
def test_a_bad_flag_value_is_one_line_naming_the_flag(argv, line, capsys):
    from study_app.cli import main

    try:
        code = main(argv)
    except SystemExit as exc:  # refused by argparse while parsing
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and line in err and len(err.splitlines()) == 1, err


def test_an_installed_domain_gets_its_options_as_flags_without_cli_code(tmp_path):
    """A third-party package (found through its entry point) adds an option: the flag,
    its help and its bounds come with it."""
    site = tmp_path / "site"
    info = site / "toy_domain-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-domain\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\ntoy = toy_domain:PLUGIN\n")
    (site / "toy_sim.yaml").write_text((ROOT / "protocols" / "gridnav_sim.yaml").read_text().replace("domain: gridnav", "domain: toy"))
    (site / "toy_domain.py").write_text(
        "from dataclasses import replace\n"
        "from pathlib import Path\n"
        "from pydantic import Field\n"
        "from domains.gridnav.plugin import GridNavOptions, GridNavPlugin\n"
        "class ToyOptions(GridNavOptions):\n"
        "    new_option: int = Field(3, ge=1, description='a toy option nobody wrote a flag for')\n"
        "class Toy(GridNavPlugin):\n"
        "    name = 'toy'\n"
        "    Options = ToyOptions\n"
        "    simulation = replace(GridNavPlugin.simulation, protocol=str(Path(__file__).with_name('toy_sim.yaml')))\n"
        "PLUGIN = Toy()\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    ase = [sys.executable, "-m", "study_app.cli", "simulate", "toy"]
    out = subprocess.run([*ase, "--help"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0 and "a toy option nobody wrote a flag for" in " ".join(out.stdout.split()), out.stderr
    bad = subprocess.run([*ase, "--new-option", "0"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert bad.returncode == 2 and bad.stderr.strip() == "ase-study simulate: error: --new-option must be at least 1"
    db = tmp_path / "toy.sqlite"  # its own protocol file, the flag applied to it
    run = subprocess.run(
        [*ase, "--episodes", "1", "--new-option", "5", "--db", str(db), "--json"], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert run.returncode == 0 and set(json.loads(run.stdout)["conditions"]) == {"unassisted", "naive_ase", "ase"}, run.stderr
    with contextlib.closing(sqlite3.connect(db)) as con:
        assert "new_option: 5" in con.execute("SELECT protocol_yaml FROM studies").fetchone()[0]


def test_no_domain_imports_argparse():
    """Domains declare their flags as typed fields; only sessions/ and study_app/ parse."""
    offenders = []
    for path in sorted((ROOT / "domains").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else []
            )
            offenders += [f"{path.relative_to(ROOT)}:{node.lineno}" for n in names if n.split(".")[0] == "argparse"]
    assert offenders == []


def test_the_report_table_comes_from_the_declaration():
    sim = Simulation(protocol="gridnav_sim", summary=("success", "time_to_goal"), fitted=("theta",))

    class Declared(GridNavPlugin):
        simulation = sim

    report = {
        "user": "bayes",
        "seed": 3,
        "episodes": 2,
        "theta_hat": 0.25,
        "note": "kept",
        "long": list(range(50)),
        "conditions": {
            "unassisted": {
                "n": 2,
                "success": 0.5,
                "success_se": 0.5,
                "time_to_goal": 12.0,
                "time_to_goal_se": None,
                "shown": {"a": 0.1, "b": 0.9},
            },
            "ase": {"n": 2, "success": 1.0, "success_se": 0.0, "time_to_goal": 7.5, "time_to_goal_se": 1.5},
        },
    }
    lines = format_simulation(Declared(), report).splitlines()
    assert lines[0] == "gridnav: bayes user, 2 episodes per condition, seed 3"
    assert lines[1].split() == ["condition", "success", "time_to_goal"]
    assert lines[2].split() == ["unassisted", "0.5", "±", "0.5", "12"] and lines[3].split() == ["ase", "1", "±", "0", "7.5", "±", "1.5"]
    assert "shown: unassisted a 0.1, b 0.9" in lines and "theta_hat = 0.25" in lines and "note = kept" in lines
    assert lines[-1] == "the full report: --json"  # the long list is left to --json


def test_train_and_sweep_flags_come_from_their_options_model():
    class TrainOptions(DomainOptions):
        steps: int = Field(10, ge=1, description="optimiser steps")
        force: bool = Field(False, description="train again")
        sizes: list[int] = Field([1, 2], description="layer sizes")

    parser = argparse.ArgumentParser()
    add_model_flags(parser, TrainOptions, "t:")
    assert "optimiser steps (default 10)" in " ".join(parser.format_help().split())
    got = options_from(TrainOptions, parser.parse_args(["--force", "--sizes", "4,8"]), "t:")
    assert got == TrainOptions(steps=10, force=True, sizes=[4, 8])
    with pytest.raises(ValueError, match="^--steps must be at least 1$"):
        options_from(TrainOptions, parser.parse_args(["--steps", "0"]), "t:")


def test_arg_type_is_the_one_validator_factory():
    port = arg_type(Annotated[int, Field(ge=0, le=65535)], "a port number 0-65535")
    assert port("8080") == 8080
    for text, message in [("99999", "expected a port number 0-65535, got 99999"), ("x", "expected a port number 0-65535, got 'x'")]:
        with pytest.raises(argparse.ArgumentTypeError, match=message):
            port(text)
    with pytest.raises(argparse.ArgumentTypeError, match="expected comma-separated whole numbers, got '1,x'"):
        arg_type(list[int])("1,x")


def test_building_every_domains_flags_stays_light():
    """The flags come from the users' and domains' option models, read without torch or Box2D."""
    code = (
        "import sys; from study_app.cli import build_parser; build_parser(); "
        "print(sorted(m for m in ('Box2D', 'torch', 'PIL', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert out.strip() == "[]"
