"""ASE with simulated users whose perception bias we set, through the one pipeline
(`ase-study simulate lander`: protocols/lander_sim.yaml run by the session runner into a
store, analysed, reported by the plugin). Statistics over five seeds.

ASE is never told the bias: it starts from a model of a user who perceives what is shown
and learns theta from the unassisted and training episodes' thruster presses. The k-th
assisted episode starts like the k-th unassisted one (the blocks share their tasks), so
the conditions are compared on paired starts. The ablation replaces the fit with the
initial model: the gain must go with it.
"""

import json
import math

import numpy as np
import pytest
from scipy import stats

from domains.lander.user_model import LanderFamily, perceived_at
from domains.lander.users import OFFSET

SEEDS = range(5)
IDENTITY = [0.0, 2 / math.pi]


def simulate(seed, *extra):
    """The in-family set-up: no display dead zone unless ``extra`` names one (--dead-zone)."""
    from sessions.run.simulate import run_simulation

    zone = [] if "--dead-zone" in extra else ["--dead-zone", "0"]
    return run_simulation("lander", ["--episodes", "10", "--seed", str(seed), *zone, *extra])


@pytest.fixture(scope="module")
def runs():
    cache = {}

    def get(user):
        if user not in cache:
            cache[user] = [simulate(seed, "--user", user) for seed in SEEDS]
        return cache[user]

    return get


def seed_means(results, cond, measure="tilt_mean"):
    return np.array([r["conditions"][cond][measure] for r in results])


def test_report_has_the_keys_of_the_old_experiment(runs):
    r = runs("half")[0]
    assert r["user"] == "half"
    assert set(r) >= {"user", "conditions", "theta_hat", "exaggeration", "shown_at_level", "tilt_mean_paired_p", "theta_history"}
    assert set(r["conditions"]) == {"unassisted", "ase"}
    for cond in r["conditions"].values():
        assert cond["n"] == 10  # ASE's training episodes are not evaluation episodes
        assert {"tilt_mean", "tilt_at_80", "landed", "tilt_mean_se", "tilt_at_80_se", "landed_se"} <= set(cond)
    assert len(r["theta_hat"]) == 2 and isinstance(r["exaggeration"], float) and 0 <= r["tilt_mean_paired_p"] <= 1
    json.dumps(r, allow_nan=False)


def test_half_angle_user_ase_exaggerates_and_lowers_tilt(runs):
    res = runs("half")
    ratios = np.array([r["exaggeration"] for r in res])
    assert np.all(ratios > 1.2), ratios  # the user perceives half: ASE learns to show about double
    assert np.all(np.abs(ratios - 2.0) < 0.3), ratios
    una, ase = seed_means(res, "unassisted"), seed_means(res, "ase")
    test = stats.ttest_rel(ase, una, alternative="less")
    print(
        f"\nhalf user: mean tilt unassisted {una.mean():.4f} ± {stats.sem(una):.4f}, ASE {ase.mean():.4f} ± {stats.sem(ase):.4f}, "
        f"paired t over {len(res)} seeds p = {test.pvalue:.2g}; exaggeration {ratios.mean():.3f} ± {stats.sem(ratios):.3f}"
    )
    assert test.pvalue < 0.01
    assert ase.mean() < 0.85 * una.mean()
    at80_una, at80_ase = seed_means(res, "unassisted", "tilt_at_80"), seed_means(res, "ase", "tilt_at_80")
    at80 = stats.ttest_rel(at80_ase, at80_una, alternative="less")
    print(f"half user: tilt at step 80 unassisted {at80_una.mean():.4f}, ASE {at80_ase.mean():.4f}, p = {at80.pvalue:.2g}")
    assert at80.pvalue < 0.05
    assert all(r["theta_hat"][1] == pytest.approx(1 / math.pi, rel=0.15) for r in res)


def test_unbiased_user_ase_changes_nothing(runs):
    res = runs("unbiased")
    ratios = np.array([r["exaggeration"] for r in res])
    print(
        f"\nunbiased user: exaggeration {ratios.mean():.3f} ± {stats.sem(ratios):.3f}, theta1 "
        f"{np.mean([r['theta_hat'][1] for r in res]):.4f} (identity {2 / math.pi:.4f})"
    )
    assert np.all(np.abs(ratios - 1.0) < 0.1), ratios
    assert all(abs(r["shown_at_level"]) < 0.01 for r in res)
    una, ase = seed_means(res, "unassisted"), seed_means(res, "ase")
    print(
        f"unbiased user: mean tilt unassisted {una.mean():.4f}, ASE {ase.mean():.4f}, paired t p = {stats.ttest_rel(ase, una).pvalue:.2g}"
    )
    assert abs(ase.mean() - una.mean()) < 0.15 * una.mean()


def test_offset_user_ase_learns_the_offset_and_lowers_tilt(runs):
    res = runs("offset")
    level = np.array([r["shown_at_level"] for r in res])
    assert np.all(np.abs(level + OFFSET) < 0.03), level  # shows the angle the user perceives as level
    perceived_at_zero = np.array([perceived_at(r["theta_hat"], 0.0) for r in res])
    assert np.all(np.abs(perceived_at_zero - OFFSET) < 0.03), perceived_at_zero
    una, ase = seed_means(res, "unassisted"), seed_means(res, "ase")
    test = stats.ttest_rel(ase, una, alternative="less")
    print(
        f"\noffset user: shown when level {level.mean():+.4f}; mean tilt unassisted {una.mean():.4f}, "
        f"ASE {ase.mean():.4f}, p = {test.pvalue:.2g}"
    )
    assert test.pvalue < 0.01


def test_ase_is_fitted_before_training_and_after_each_training_episode(runs):
    for r in runs("half"):
        # once on the unassisted episodes, after each of the 5 training episodes, and (the
        # same data again) before the assisted block, unless the runner reuses that version
        assert 6 <= len(r["theta_history"]) <= 7, r["theta_history"]
        assert r["theta_history"][-1] == r["theta_hat"]
    first = runs("half")[0]["theta_history"][0]
    assert first[1] < 0.45  # already learned from the unassisted episodes alone (identity: 0.64)


def test_ablation_ase_with_the_initial_model_shows_no_gain(monkeypatch):
    """Replace the learned part (the fit) with the initial model: ASE then shows the true
    angle (up to the logistic's saturation) and the half-angle user's tilt does not go down."""
    monkeypatch.setattr(LanderFamily, "fit", lambda self, demos, options, seed, progress=None: self.initial(options))
    res = [simulate(seed, "--user", "half") for seed in SEEDS]
    assert all(r["theta_hat"] == pytest.approx(IDENTITY) for r in res)
    ratios = np.array([r["exaggeration"] for r in res])
    assert np.all(np.abs(ratios - 1.0) < 0.02), ratios
    una, ase = seed_means(res, "unassisted"), seed_means(res, "ase")
    p = stats.ttest_rel(ase, una, alternative="less").pvalue
    print(f"\nablation, half user: mean tilt unassisted {una.mean():.4f}, ASE with b_init {ase.mean():.4f}, p = {p:.2g}")
    assert not p < 0.05, (una, ase, p)
    assert ase.mean() > 0.9 * una.mean()


@pytest.mark.slow
def test_a_noisy_user_who_slips_is_still_helped():
    """Twice the perception noise and random keys 10% of the time (the model's lapse floor
    starts at 5%), over ten seeds: theta is still found and the tilt still goes down."""
    res = [simulate(seed, "--user-noise-sd", "0.04", "--user-lapse", "0.1") for seed in range(10)]
    ratios = np.array([r["exaggeration"] for r in res])
    una, ase = seed_means(res, "unassisted"), seed_means(res, "ase")
    p = stats.ttest_rel(ase, una, alternative="less").pvalue
    print(
        f"\nnoisy half user, 10 seeds: exaggeration {ratios.mean():.3f} ± {stats.sem(ratios):.3f}; "
        f"mean tilt unassisted {una.mean():.4f}, ASE {ase.mean():.4f}, p = {p:.2g}"
    )
    assert np.all(np.abs(ratios - 2.0) < 0.3), ratios
    assert p < 0.01 and ase.mean() < 0.9 * una.mean()


def test_short_runs_and_one_episode_has_no_standard_error():
    one = simulate(0, "--episodes", "1", "--train-episodes", "0")
    assert one["conditions"]["ase"]["n"] == one["conditions"]["unassisted"]["n"] == 1
    assert one["conditions"]["ase"]["tilt_mean_se"] is None and one["tilt_mean_paired_p"] is None
    assert len(one["theta_history"]) == 1  # fitted once, before the assisted block
    json.dumps(one, allow_nan=False)


def test_cli_json_and_table(capsys):
    from study_app.cli import main

    assert main(["simulate", "lander", "--episodes", "2", "--seed", "3", "--user", "unbiased", "--train-episodes", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"{c} is not JSON"))
    assert out["user"] == "unbiased" and set(out["conditions"]) == {"unassisted", "ase"}
    assert out["conditions"]["ase"]["n"] == 2 and len(out["theta_hat"]) == 2
    assert main(["simulate", "lander", "--episodes", "1", "--seed", "0", "--train-episodes", "0"]) == 0
    text = capsys.readouterr().out
    assert "theta_hat" in text and "exaggeration" in text and "unassisted" in text
    assert main(["simulate", "lander", "--episodes", "0"]) == 2
    assert main(["simulate", "lander", "--episodes", "1", "--user-lapse", "1.5"]) == 2  # the user's options are validated
    assert "error: --user-lapse must be at most 1.0" in capsys.readouterr().err  # named by its flag


def test_stored_simulation_pairs_starts_and_replays_exactly(tmp_path):
    """The store holds what the report claims: assisted episode k has unassisted episode k's
    start, the fits train on what the protocol says, and every episode replays exactly
    (ASE's shown angles follow from the stored model version alone)."""
    from sessions.run.replay import replay
    from sessions.store import Store

    db = tmp_path / "lander.sqlite"
    simulate(4, "--episodes", "3", "--train-episodes", "2", "--db", str(db))
    store = Store(db)
    try:
        eps = store.read.query(
            "SELECT id, block, condition, env_seed, model_version_id FROM episodes WHERE status = 'finished' ORDER BY id"
        )
        by_block = {b: [e for e in eps if e["block"] == b] for b in ("unassisted", "training", "assisted")}
        assert [len(v) for v in by_block.values()] == [3, 2, 3]
        assert [e["env_seed"] for e in by_block["assisted"]] == [e["env_seed"] for e in by_block["unassisted"]]
        assert not {e["env_seed"] for e in by_block["training"]} & {e["env_seed"] for e in by_block["unassisted"]}
        assert all(e["model_version_id"] is None for e in by_block["unassisted"])
        versions = {v["id"]: json.loads(v["trained_on"]) for v in store.read.query("SELECT id, trained_on FROM model_versions")}
        una_ids = [e["id"] for e in by_block["unassisted"]]
        assert versions[by_block["training"][0]["model_version_id"]] == una_ids  # fitted before training, on unassisted only
        assert sorted(versions[by_block["assisted"][0]["model_version_id"]]) == una_ids + [e["id"] for e in by_block["training"]]
        results = replay(store.read)
        assert len(results) == 8 and all(r.ok for r in results), [(r.episode_id, r.error, r.mismatches[:3]) for r in results if not r.ok]
    finally:
        store.close()
