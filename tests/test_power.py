"""``simulated_user.vary`` and ``ase-study power``: per-participant draws reproducible alone
and refused in one line when wrong; the power curve the same with 1 and 2 Ray workers;
power high where ASE helps and near alpha where it cannot; the pilot bootstrap."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sessions.protocol import ProtocolError, load_protocol, protocol_data, read_protocol_text
from study_app.cli import main

ROOT = Path(__file__).resolve().parent.parent
SMALL = ROOT / "tests" / "data" / "gridnav_small.yaml"  # counterbalanced: sizes in cycles of 2
POWER = ROOT / "tests" / "data" / "gridnav_power.yaml"  # unassisted then ASE, 4 episodes each


def with_user(path: Path, tmp_path: Path, **user) -> Path:
    """A copy of the protocol at ``path`` whose simulated_user has ``user`` merged in."""
    data = protocol_data(read_protocol_text(path), path)
    data["simulated_user"] = {**data["simulated_user"], **user}
    out = tmp_path / f"{path.stem}-{abs(hash(json.dumps(user, sort_keys=True))) % 10**8}.yaml"
    import yaml

    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


# -- vary -------------------------------------------------------------------------------
def test_a_participants_draws_are_reproducible_alone_and_follow_the_distribution(tmp_path):
    from sessions.run.runner import Study
    from sessions.run.simulate import SimulatedParticipant
    from sessions.store import Store

    path = with_user(SMALL, tmp_path, vary={"theta": {"beta": [2, 5]}, "dyn_smoothing": {"choice": [0.1, 0.3]}})
    protocol = load_protocol(path)
    spec = protocol.simulated_user
    draws = [spec.draw(protocol.seed, i) for i in range(2000)]
    assert draws[:5] == [spec.draw(protocol.seed, i) for i in range(5)]  # the same alone, in any order
    assert spec.draw(protocol.seed, 3) != spec.draw(protocol.seed + 1, 3)
    theta = np.array([d["theta"] for d in draws])
    assert abs(theta.mean() - 2 / 7) < 0.02 and 0 < theta.min() and theta.max() < 1  # Beta(2, 5)
    assert {d["dyn_smoothing"] for d in draws} == {0.1, 0.3}
    # adding a varied option leaves the others' draws as they were
    alone = load_protocol(with_user(SMALL, tmp_path, vary={"theta": {"beta": [2, 5]}})).simulated_user
    assert [alone.draw(protocol.seed, i)["theta"] for i in range(5)] == list(theta[:5])
    store = Store(":memory:")
    try:
        study = Study(protocol, store)
        for i in (0, 7):
            user = SimulatedParticipant(study, i).user_options
            assert (user.theta, user.dyn_smoothing) == (draws[i]["theta"], draws[i]["dyn_smoothing"])
        study.retrainer.shutdown()
    finally:
        store.close()


def test_normal_is_clipped_and_uniform_stays_in_its_range(tmp_path):
    spec = load_protocol(
        with_user(SMALL, tmp_path, vary={"theta": {"normal": [0.9, 0.5], "clip": [0, 1]}, "dyn_smoothing": {"uniform": [0.1, 0.2]}})
    ).simulated_user
    draws = [spec.draw(0, i) for i in range(500)]
    theta = np.array([d["theta"] for d in draws])
    assert theta.max() == 1.0 and 0 <= theta.min() and (theta == 1.0).mean() > 0.2
    dyn = np.array([d["dyn_smoothing"] for d in draws])
    assert 0.1 <= dyn.min() and dyn.max() <= 0.2


BAD_VARY = [
    (
        {"theta": {"gamma": [2, 5]}},
        "simulated_user.vary.theta: unknown distribution 'gamma'; expected one of beta, uniform, normal, choice",
    ),
    ({"thta": {"beta": [2, 5]}}, "simulated_user.vary.thta: simulated user 'bayes' has no option 'thta' to vary; expected one of"),
    ({"theta": {"beta": [2, -1]}}, "simulated_user.vary.theta.beta[1]: Input should be greater than 0 (got -1)"),
    ({"theta": {"beta": [2]}}, "simulated_user.vary.theta.beta[1]: Field required"),
    ({"theta": {"beta": [2, "5"]}}, "simulated_user.vary.theta.beta[1]: Input should be a valid number (got '5')"),
    ({"theta": {"uniform": [0, True]}}, "simulated_user.vary.theta.uniform[1]: Input should be a valid number (got True)"),
    ({"theta": {"uniform": [0.8, 0.2]}}, "simulated_user.vary.theta: uniform: expected [lo, hi] with lo <= hi"),
    ({"theta": {"normal": [0.5, 0.2]}}, "simulated_user.vary.theta: normal [0.5, 0.2] is unbounded and the option is not"),
    ({"theta": {"normal": [0.5, 0.2], "clip": [0, 2]}}, "normal [0.5, 0.2] clipped to [0.0, 2.0] can draw 2.0, which the option refuses"),
    ({"theta": {"beta": [2, 5], "clip": [0, 1]}}, "simulated_user.vary.theta: clip goes with normal only, not beta"),
    (
        {"theta": {"beta": [2, 5], "uniform": [0, 1]}},
        "expected exactly one distribution (beta, uniform, normal, choice), got beta, uniform",
    ),
    ({"theta": {"choice": []}}, "simulated_user.vary.theta.choice: List should have at least 1 item"),
    ({"theta": {"choice": [0.2, 2]}}, "simulated_user.vary.theta: choice [0.2, 2] can draw 2, which the option refuses"),
    ({"theta": 0.5}, "simulated_user.vary.theta: expected a distribution such as {beta: [2, 5]}"),
]


@pytest.mark.parametrize("vary, wanted", BAD_VARY, ids=[str(i) for i in range(len(BAD_VARY))])
def test_a_bad_vary_is_refused_in_one_line(tmp_path, vary, wanted):
    path = with_user(SMALL, tmp_path, vary=vary)
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    assert len(info.value.errors) == 1, info.value.errors
    line = info.value.errors[0]
    assert line.startswith(f"{path}: ") and wanted in line and "\n" not in line


# -- the CLI's refusals -----------------------------------------------------------------
BAD_ARGS = [
    ([str(SMALL), "--participants", "4,6,7"], "--participants: 7 is not a multiple of 2, the participants per counterbalancing cycle"),
    ([str(SMALL), "--participants", "4,x"], "argument --participants: expected participant counts separated by commas"),
    (
        [str(SMALL), "--participants", "4,4"],
        "argument --participants: expected at most 100 different participant counts from 2 to 10,000 each, got [4, 4]",
    ),
    ([str(SMALL), "--participants", "4", "--measure", "speed"], "--measure: domain 'gridnav' has no measure 'speed'; expected one of"),
    ([str(SMALL), "--participants", "4", "--conditions", "ase,random"], "--conditions: 'gridnav-small' runs no 'random' outside practice"),
    ([str(SMALL), "--participants", "4", "--alpha", "1.5"], "argument --alpha: expected a significance level between 0 and 1"),
    ([str(SMALL), "--participants", "4", "--workers", "2", "--ray-address", "auto"], "not allowed with argument"),
    ([str(SMALL), "--participants", "4", "--plot", "/no/such/dir/curve.png"], "argument --plot: no folder '/no/such/dir'"),
    ([str(SMALL), "--participants", "4", "--pilot", "/no/such/pilot.sqlite"], "--pilot: no database at /no/such/pilot.sqlite"),
    (["/no/such/protocol.yaml", "--participants", "4"], "/no/such/protocol.yaml: no such protocol file"),
    ([str(POWER), "--participants", "2", "--ray-address", "127.0.0.1:1"], "ray address '127.0.0.1:1': nothing answers at 127.0.0.1:1"),
    ([str(POWER), "--participants", "2", "--ray-address", "cluster"], "ray address 'cluster': expected HOST:PORT, ray://HOST:PORT or auto"),
]


SUBPROCESS = {0, 1, 8}  # a few rows as a separate process (the installed command); the rest in this one


def refusal(argv: list[str], capsys, subprocess_: bool) -> tuple[int, str, str]:
    if subprocess_:
        proc = subprocess.run(
            [sys.executable, "-m", "study_app.cli", "power", *argv], capture_output=True, text=True, cwd=ROOT, timeout=120
        )
        return proc.returncode, proc.stdout, proc.stderr
    try:
        code = main(["power", *argv])
    except SystemExit as exc:  # argparse's refusals
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("row", range(len(BAD_ARGS)))
def test_bad_power_arguments_exit_2_with_one_line(row, capsys):
    argv, wanted = BAD_ARGS[row]
    code, out, err = refusal(argv, capsys, row in SUBPROCESS)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ase-study power: error: ") and wanted in lines[0], err
    assert "Traceback" not in err and out == ""


# -- power ------------------------------------------------------------------------------
def power_json(capsys, *argv) -> dict:
    assert main(["power", *map(str, argv), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.xdist_group("ray")  # one local Ray at a time on this machine (tests/test_parallel.py)
def test_the_power_curve_is_the_same_with_one_and_two_ray_workers(capsys, tmp_path):
    import ray  # a dependency: missing, the test fails (it must not skip in CI)

    argv = (SMALL, "--participants", "2,4", "--studies", "2", "--seed", "5")
    one = power_json(capsys, *argv)
    two = power_json(capsys, *argv, "--workers", "2", "--plot", tmp_path / "curve.png")
    assert not ray.is_initialized()
    assert one == two
    assert one["participants"] == [2, 4] and one["orders"] == 2 and one["studies"] == 2
    assert one["tests"] == {"time_to_goal": {"conditions": ["unassisted", "ase"], "test": "repeated-measures ANOVA"}}
    assert len(one["power"]["time_to_goal"]) == 2 and all(len(ci) == 2 for ci in one["ci"]["time_to_goal"])
    assert (tmp_path / "curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # a different seed gives different studies
    other = power_json(capsys, *argv[:-1], "6")
    assert other["mean_d_z"] != one["mean_d_z"]


def test_power_is_high_where_ase_helps_and_near_alpha_where_it_cannot(tmp_path):
    """A user blind to set (a) (theta 0, as in the study) gains much from ASE; one who knows
    all of it (theta 1, drawn through vary) gains little (ASE can only pick the more telling
    of the objects it knows), so at this size its power is compatible with alpha."""
    from scipy import stats

    from sessions.run.power import power_analysis

    studies, n = 16, 6
    effect = power_analysis(load_protocol(POWER), [n], studies, 1, progress=False)
    null = power_analysis(load_protocol(with_user(POWER, tmp_path, vary={"theta": {"choice": [1.0]}})), [n], studies, 1, progress=False)
    k_effect, k_null = effect["significant"]["time_to_goal"][0], null["significant"]["time_to_goal"][0]
    assert k_effect > k_null
    assert k_effect >= studies // 2
    # the null's rejections are what alpha = 0.05 allows (a one-sided binomial test at 1%)
    assert stats.binomtest(k_null, studies, 0.05, alternative="greater").pvalue > 0.01
    lo, hi = null["ci"]["time_to_goal"][0]
    assert lo <= 0.05 <= hi or k_null == 0


def test_pilot_bootstrap_from_a_stored_dry_run(capsys, tmp_path):
    db = tmp_path / "pilot.sqlite"
    assert main(["simulate-study", str(POWER), "--participants", "3", "--db", str(db)]) == 0
    capsys.readouterr()
    before = db.read_bytes()
    result = power_json(capsys, POWER, "--participants", "4,16", "--studies", "40", "--pilot", db)
    assert db.read_bytes() == before  # read-only
    assert result["source"]["kind"] == "pilot" and result["source"]["measures"]["time_to_goal"]["participants"] == 3
    power = result["power"]["time_to_goal"]
    assert power[0] <= power[1]  # more participants, more power (the same pilot effect)
    assert result == power_json(capsys, POWER, "--participants", "4,16", "--studies", "40", "--pilot", db)
    # a pilot of one participant cannot give a spread
    one = tmp_path / "one.sqlite"
    assert main(["simulate-study", str(POWER), "--participants", "1", "--db", str(one)]) == 0
    capsys.readouterr()
    assert main(["power", str(POWER), "--participants", "4", "--pilot", str(one)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "has 1 participant(s) with time_to_goal in every condition of unassisted, ase; expected at least 2" in err[0]
    # a store of other studies only: which one is the pilot?
    other = tmp_path / "other.sqlite"
    for name in ("pilot-a", "pilot-b"):
        assert main(["simulate-study", str(POWER), "--participants", "1", "--db", str(other), "--study", name]) == 0
    capsys.readouterr()
    assert main(["power", str(POWER), "--participants", "4", "--pilot", str(other)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no pilot study named 'gridnav-power' (the protocol's name)" in err[0] and "pilot-a, pilot-b" in err[0]
