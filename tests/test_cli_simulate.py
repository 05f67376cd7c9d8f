"""`ase-study simulate gridnav` as a user runs it."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from study_app.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_json_output_has_every_condition_and_measure(capsys):
    assert main(["simulate", "gridnav", "--episodes", "2", "--seed", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["conditions"]) == {"unassisted", "naive_ase", "ase"}
    for cond in out["conditions"].values():
        for key in ("success", "time_to_goal", "distance", "belief_true"):
            assert isinstance(cond[key], float) and f"{key}_se" in cond
    assert 0.0 <= out["theta_hat"] <= 1.0


def test_table_output(capsys):
    assert main(["simulate", "gridnav", "--episodes", "2", "--seed", "2"]) == 0
    text = capsys.readouterr().out
    assert "theta_hat" in text and "naive_ase" in text


@pytest.mark.parametrize("args", [["--user-theta", "1.5"], ["--episodes", "0"]])
def test_bad_arguments_give_a_clear_error(args, capsys):
    assert main(["simulate", "gridnav", *args]) == 2
    assert "error" in capsys.readouterr().err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "study_app.cli", "simulate", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "gridnav" in out.stdout


def test_a_kept_simulation_store_replays_exactly(tmp_path, capsys):
    """The issue's check: `simulate gridnav --episodes 5 --seed 3 --db X` then `replay --db X`."""
    db = tmp_path / "X.sqlite"
    assert main(["simulate", "gridnav", "--episodes", "5", "--seed", "3", "--db", str(db), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert sum(c["n"] for c in report["conditions"].values()) == 15
    assert main(["replay", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    # episodes end at the goal (gridnav's end_at_goal, on by default): at most 25 steps each
    steps = int(re.search(r"replayed 15 episodes, (\d+) steps: 15 reproduced exactly, 0 mismatched", out).group(1))
    assert 15 <= steps <= 375


def test_protocol_check_names_an_unknown_domain_option(tmp_path, capsys):
    bad = tmp_path / "warp.yaml"
    good = (ROOT / "tests/data/gridnav_small.yaml").read_text()
    bad.write_text(good.replace("options:\n", "options:\n  warp_speed: 9\n", 1))
    assert main(["protocol", "check", str(bad)]) != 0
    err = capsys.readouterr().err
    assert "options.warp_speed" in err and str(bad) in err
