"""Car Racing through the one pipeline with the tiny world model: the delay effect (paper Q5,
smaller), its ablation, exact replay of every shown frame, the commands' refusals.

The tiny world model is trained once per test process (`domains.carracing.testing`)."""

from __future__ import annotations

import argparse
import json
import sqlite3

import numpy as np
import pytest

from domains.carracing import conditions as cr_conditions
from domains.carracing.networks import load_weights
from domains.carracing.plugin import CarCodec, frame_digest
from domains.carracing.render import CarRacingScreen
from domains.carracing.testing import tiny_weights
from domains.registry import get_plugin
from sessions.run.replay import replay
from sessions.run.simulate import run_simulation
from sessions.run.sweep import add_sweep_arguments, run_sweep
from sessions.store import Reader

PLUGIN = get_plugin("carracing")


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights()


def _sweep(weights, argv: list[str]) -> dict:
    p = argparse.ArgumentParser()
    add_sweep_arguments(p, PLUGIN)
    return run_sweep(PLUGIN, p.parse_args(argv + ["--weights", weights]))


# one small Q5 point: delay 10, two seeds (tracks), 200 steps each
SMALL = ["--delays", "10", "--seeds", "2", "--episodes", "1", "--max-steps", "200"]


@pytest.fixture(scope="module")
def small_sweep(weights):
    return _sweep(weights, SMALL + ["--conditions", "unassisted,ase,oracle"])


def _ase_helps(result: dict, unassisted: float) -> bool:
    """The direction of the effect: ASE's state error clearly below the unassisted one."""
    return result["conditions"]["ase"]["state_error"][0] < 0.8 * unassisted


def test_ase_brings_the_drivers_state_closer_to_the_truth(small_sweep):
    c = small_sweep["conditions"]
    assert c["oracle"]["state_error"] == [0.0]  # no delay: the driver's RNN state is the true one
    assert c["unassisted"]["state_error"][0] > 0.1  # the stale frames mislead the driver
    assert _ase_helps(small_sweep, c["unassisted"]["state_error"][0]), c
    assert c["ase"]["return"][0] >= c["unassisted"]["return"][0] - 1.0, c


def test_ablation_showing_the_stale_frame_loses_the_effect(weights, small_sweep, monkeypatch):
    """ASE with its prediction replaced by the stale frame (the world model never asked)
    fails the test above: it is the unassisted condition again."""
    monkeypatch.setattr(cr_conditions.WorldModelASE, "step", lambda self, action, obs, info: obs)
    ablated = _sweep(weights, SMALL + ["--conditions", "ase"])
    unassisted = small_sweep["conditions"]["unassisted"]["state_error"][0]
    assert not _ase_helps(ablated, unassisted)
    assert ablated["conditions"]["ase"]["state_error"][0] == pytest.approx(unassisted)


def test_replay_reproduces_every_shown_frame(weights, tmp_path):
    db = tmp_path / "cr.sqlite"
    run_simulation(
        "carracing",
        [
            "--weights",
            weights,
            "--delay",
            "3",
            "--episodes",
            "1",
            "--max-steps",
            "30",
            "--conditions",
            "unassisted,ase,random",
            "--db",
            str(db),
        ],
    )
    store = Reader.open(db)
    results = replay(store)
    assert len(results) == 3 and all(r.ok for r in results), [(r.mismatches, r.error) for r in results]
    shown = [json.loads(s["shown"]) for ep in store.episodes() for s in store.steps(ep["id"])]
    assert all(set(v) in ({"z", "delayed"}, {"frame_t", "delayed", "sha"}) for v in shown)  # compact: never pixels
    assert sum("z" in v for v in shown) >= 2 * 14  # ASE and random synthesized every delayed step
    store.close()

    # the frames themselves: what the screen draws from the stored value equals what it drew live
    wm = load_weights(weights)
    options = PLUGIN.options({"weights": weights, "delay": 3, "max_steps": 30})
    screen = CarRacingScreen(options, practice=False)
    ase = cr_conditions.WorldModelASE(wm)
    env = PLUGIN.make_env(options)
    obs, info = env.reset(seed=4)
    out = ase.reset(obs, info)
    for t in range(12):
        live = screen.small_frame(out)
        stored = json.loads(json.dumps(PLUGIN.codec.encode(out)))
        if "z" in stored:
            assert np.array_equal(screen.small_frame(stored), live)
        else:
            assert stored["sha"] == frame_digest(live)
        obs, _, _, _, info = env.step(t % 3)
        out = ase.step(t % 3, obs, info)
    env.close()

    # a changed latent is caught
    con = sqlite3.connect(db)
    row = next(r for r in con.execute("SELECT episode_id, t, shown FROM steps") if "z" in json.loads(r[2]))
    value = json.loads(row[2])
    value["z"][0] += 1e-6
    con.execute("UPDATE steps SET shown = ? WHERE episode_id = ? AND t = ?", (json.dumps(value), row[0], row[1]))
    con.commit()
    con.close()
    store = Reader.open(db)
    assert sum(not r.ok for r in replay(store)) == 1
    store.close()


def test_codec_keeps_latents_exactly_and_frames_by_reference():
    codec = CarCodec()
    z = np.random.default_rng(0).standard_normal(32).astype(np.float32)
    stored = json.loads(json.dumps(codec.encode({"z": z, "delayed": 0})))
    assert np.array_equal(np.asarray(stored["z"], dtype=np.float32), z)
    frame = np.zeros((96, 96, 3), dtype=np.uint8)
    ref = codec.encode({"frame": frame, "frame_t": np.int64(7), "delayed": 1})
    assert ref == {"frame_t": 7, "delayed": 1, "sha": frame_digest(frame)}
    assert codec.same(ref, {"frame": frame, "frame_t": 7, "delayed": 1})
    frame[0, 0, 0] = 1
    assert not codec.same(ref, {"frame": frame, "frame_t": 7, "delayed": 1})
    assert codec.describe(ref) == "frame of step 7 (delayed)"


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "carracing", "--episodes", "0"], "--episodes must be at least 1"),
        (["simulate", "carracing", "--delay", "-1"], "--delay must not be negative"),
        (["simulate", "carracing", "--conditions", "ase,bogus"], "--conditions: expected names from"),
        (["simulate", "carracing", "--weights", "/nonexistent.pt"], "--weights: no weights file"),
        (["sweep", "carracing", "--delays", "2,x"], "expected comma-separated whole numbers"),
        (["sweep", "carracing", "--delays", "2,2"], "expected distinct delays"),
        (["sweep", "carracing", "--workers", "0"], "--workers: expected a number of workers from 1 to 1,024, got 0"),
        (["sweep", "carracing", "--workers", "10000000000"], "--workers: expected a number of workers from 1 to 1,024"),
        (["sweep", "carracing", "--plot", "out.pdf"], "--plot: expected a .png file name"),
        (["train", "carracing", "--preset", "huge"], "invalid choice"),
    ],
)
def test_bad_flags_are_one_line_errors(argv, message, capsys):
    from study_app.cli import main

    with pytest.raises(SystemExit) if argv[0] == "train" or "2,x" in argv or "--workers" in argv else _nothing():
        code = main(argv)
        assert code == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and err.startswith("ase-study"), err


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.slow
def test_q5_sweep_with_the_default_world_model(tmp_path):
    """Paper Q5 with the default world model (trained on first use, then a sweep of about
    10 minutes on two cores): over 5 seeds, ASE's return above unassisted at d = 5 and 10,
    its state error below unassisted for every d >= 2; oracle and random as bounds."""
    p = argparse.ArgumentParser()
    add_sweep_arguments(p, PLUGIN)
    args = p.parse_args(
        [
            "--delays",
            "0,2,5,10,15,20",
            "--seeds",
            "5",
            "--episodes",
            "1",
            "--max-steps",
            "400",
            "--preset",
            "default",
            "--workers",
            "2",
            "--plot",
            str(tmp_path / "q5.png"),
        ]
    )
    r = run_sweep(PLUGIN, args)
    c, delays = r["conditions"], r["delays"]
    for k, d in enumerate(delays):
        if d >= 2:
            assert c["ase"]["state_error"][k] < c["unassisted"]["state_error"][k], d
            assert c["oracle"]["state_error"][k] == 0.0 and c["random"]["state_error"][k] > c["ase"]["state_error"][k], d
        if d in (5, 10):
            assert c["ase"]["return"][k] > c["unassisted"]["return"][k], d
    assert (tmp_path / "q5.png").stat().st_size > 10_000
