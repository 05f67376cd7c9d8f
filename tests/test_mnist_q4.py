"""Paper Q4 on MNIST: ASE learns an RNN model f_theta of a user whose state is not the
assistant's (`domains.mnist.user_model`, ``user_model: rnn``), by Algorithm 1 run as a
protocol (`domains.mnist.plugin.q4_blocks`), and with enough episodes beats naive ASE.

Fast tests: the family's versions (artifact round trip, determinism), that a fit on the
user's answers does learn them (tiny networks, a small D), the schedule as blocks, and a
small simulation through the store. The claim itself (learned beats naive over three
seeds, and the initial f_theta in its place loses the gain) is the slow test, with the
full weights and the default schedule.
"""

import numpy as np
import pytest
import torch
from scipy import stats

from assistant.loop import run_episode
from domains.base import AssistantContext, Demo, ModelVersion
from domains.mnist.data import RowCodec
from domains.mnist.env import MNISTBandwidthEnv
from domains.mnist.plugin import q4_blocks
from domains.mnist.testing import tiny_models, tiny_weights
from domains.mnist.user_model import MNISTFamily
from domains.registry import get_plugin
from sessions.run.simulate import run_simulation

PLUGIN = get_plugin("mnist")


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights(tmp_path_factory.mktemp("mnist_weights"))


def _episodes(options, condition: str, n: int, seed: int, split: str = "train", user: str = "q4"):
    """``n`` episodes of a condition with a simulated user, on random digits of ``split``."""
    env = MNISTBandwidthEnv(split=split)
    sim = PLUGIN.simulated_users()[user]
    rng = np.random.default_rng(seed)
    cond = PLUGIN.conditions()[condition]
    out = []
    for _ in range(n):
        a = cond.make(AssistantContext(options, np.random.default_rng(rng.integers(2**32)), None))
        out.append(run_episode(env, a, sim.make(options, sim.Options(), None), seed=int(rng.integers(2**32))))
    return out


def _demos(episodes, stored: bool = False):
    codec = RowCodec()
    return [Demo([codec.encode(o) if stored else o for o in ep.shown], ep.actions, None) for ep in episodes]


def _rnn_options(weights, **kw):
    return PLUGIN.options({"weights": weights, "user_model": "rnn", **kw})


def test_initial_f_theta_is_a_deterministic_artifact(weights):
    options = _rnn_options(weights)
    a, b = MNISTFamily().initial(options), MNISTFamily().initial(options)  # separate families: no shared cache
    assert a.params == {"kind": "rnn", "hidden": 32, "readout": "policy", "init_seed": 0}
    assert a.artifact and a.sha256 == b.sha256 and a.artifact == b.artifact
    assert MNISTFamily().initial(_rnn_options(weights, rnn_seed=1)).sha256 != a.sha256
    x = np.stack(_episodes(options, "random", 1, 0)[0].shown).astype(np.float64)
    fam = MNISTFamily()
    m = fam.load(a, options)
    assert np.allclose(m.mean(m.run(x)).sum(), 1.0)  # the policy readout: a distribution over the 11 answers


def test_fit_gives_a_version_whose_artifact_loads_to_identical_predictions(weights):
    options = _rnn_options(weights, fit={"iterations": 40})
    family = PLUGIN.user_model
    eps = _episodes(options, "random", 30, 1)
    seen = []
    version = family.fit(_demos(eps), options, seed=7, progress=lambda f, stage: seen.append(f))
    assert version.params["kind"] == "rnn" and version.params["episodes"] == 30 and version.params["iterations"] == 40
    assert len(version.losses) == 40 and version.sha256 != family.initial(options).sha256
    assert seen and seen[-1] == 1.0 and seen == sorted(seen)
    # the same data and seed give the same version (replay rebuilds exactly the model an episode had);
    # the stored form of the observations (the codec's) trains the same model as the arrays
    assert family.fit(_demos(eps, stored=True), options, seed=7).sha256 == version.sha256
    assert family.fit(_demos(eps), options, seed=8).sha256 != version.sha256
    # through the store's representation (params, bytes) into a fresh family: identical predictions
    again = ModelVersion(dict(version.params), bytes(version.artifact), version.losses)
    a, b = family.load(version, options), MNISTFamily().load(again, options)
    held = _episodes(options, "random", 5, 2, split="test")
    net = MNISTFamily.load_network(again, expected_sha256=version.sha256)
    for ep in held:
        x = np.stack(ep.shown).astype(np.float64)
        pa, pb = a.mean(a.run(x)), b.mean(b.run(x))
        assert np.array_equal(pa, pb)
        with torch.no_grad():
            ref = torch.softmax(net(torch.as_tensor(x[None], dtype=torch.float32))[0, -1], -1).numpy()
        assert np.allclose(pa[0], ref, atol=1e-5)
    hidden = family.load(version, _rnn_options(weights, readout="hidden"))  # one fit, read out either way
    assert hidden.mean(hidden.run(x)).shape == (1, 32)
    with pytest.raises(ValueError, match="sha256"):
        MNISTFamily.load_network(again, expected_sha256="0" * 64)
    with pytest.raises(ValueError, match="artifact"):
        family.load(ModelVersion({"kind": "rnn"}), options)
    with pytest.raises(ValueError, match="kind"):
        family.load(ModelVersion({"kind": "gru"}), options)


def test_the_encoder_family_is_the_singleton_f(weights):
    options = PLUGIN.options({"weights": weights})
    family = PLUGIN.user_model
    v = family.fit(_demos(_episodes(options, "random", 2, 0)), options, seed=0)
    assert v == family.initial(options) == ModelVersion({"kind": "encoder"})
    assert family.load(v, options) is tiny_models().np_encoder or np.array_equal(
        family.load(v, options).w_ih, tiny_models().np_encoder.w_ih
    )


def test_q4_user_is_not_the_assistants_encoder(weights):
    """The two users answer differently on the same partial images, so naive ASE's model is wrong."""
    options = PLUGIN.options({"weights": weights})
    bw = PLUGIN.simulated_users()["bandwidth"].make(options, PLUGIN.simulated_users()["bandwidth"].Options(), None)
    disagree = 0
    for ep in _episodes(options, "random", 30, 3, split="test"):
        bw.reset(None)
        disagree += sum(bw.act(o) != a for o, a in zip(ep.shown, ep.actions))
    assert disagree > 0.05 * 30 * 28


def test_fitting_f_theta_on_the_users_answers_predicts_held_out_answers(weights):
    """Algorithm 1's fit (Eq. 5) learns the Q4 user's answers: held-out answer accuracy of
    pi_theta rises far above chance (and above the untrained model) with a few hundred episodes."""
    options = _rnn_options(weights, fit={"iterations": 300, "lr_schedule": "constant"})  # a live study's short fit
    family = PLUGIN.user_model
    version = family.fit(_demos(_episodes(options, "random", 300, 1)), options, seed=0)
    held = _episodes(options, "random", 100, 2, split="test")
    obs = torch.as_tensor(np.stack([np.stack(e.shown) for e in held]), dtype=torch.float32)
    answers = np.asarray([e.actions for e in held])

    def agreement(v):
        with torch.no_grad():
            return float((MNISTFamily.load_network(v)(obs).argmax(-1).numpy() == answers).mean())

    before, after = agreement(family.initial(options)), agreement(version)
    assert after > 0.6 and after > before + 0.3, (before, after)


def test_q4_schedule_as_blocks_fits_once_per_round_on_everything_so_far():
    blocks = q4_blocks(episodes=7, initial=10, rounds=2, round_episodes=5)
    assert [b["name"] for b in blocks] == ["eval_0", "initial", "eval_1", "round_1", "eval_2", "round_2", "eval_3", "final"]
    by = {b["name"]: b for b in blocks}
    assert "retrain" not in by["eval_0"] and by["initial"]["episodes"] == 20
    assert [by[f"eval_{k}"]["retrain"]["data_blocks"] for k in (1, 2, 3)] == [
        ["initial"],
        ["initial", "round_1"],
        ["initial", "round_1", "round_2"],
    ]
    for k in range(4):
        b = by[f"eval_{k}"]
        assert (
            b["conditions"] == ["ase"] and b["episodes"] == 7 and b["tasks"] == by["final"]["tasks"] and b["options"] == {"split": "test"}
        )
    assert all("retrain" not in by[f"round_{r}"] and by[f"round_{r}"]["options"] == {"split": "train"} for r in (1, 2))
    assert by["final"]["conditions"] == ["unassisted", "random", "naive_ase"] and by["final"]["episodes"] == 21
    # no initial episodes: round 1 plays the initial f_theta; no rounds: one fit on the initial episodes
    assert [b["name"] for b in q4_blocks(3, 0, 1, 4)] == ["eval_0", "round_1", "eval_1", "final"]
    assert [b["name"] for b in q4_blocks(3, 4, 0, 0)] == ["eval_0", "initial", "eval_1", "final"]


def test_small_q4_simulation_through_the_store(weights, tmp_path):
    from sessions.analysis.study import StudyAnalysis
    from sessions.run.replay import replay
    from sessions.store import Store

    db = tmp_path / "q4.sqlite"
    args = [
        "--user",
        "q4",
        "--episodes",
        "4",
        "--seed",
        "1",
        "--weights",
        weights,
        "--initial-episodes",
        "10",
        "--rounds",
        "1",
        "--round-episodes",
        "10",
        "--fit-iterations",
        "5",
        "--db",
        str(db),
    ]
    out = run_simulation("mnist", args)
    assert out["user"] == "q4" and set(out["conditions"]) == {"unassisted", "random", "naive_ase", "ase"}
    assert [n for n, _ in out["learning_curve"]] == [0, 20, 30]
    assert all(isinstance(auc, float) for _, auc in out["learning_curve"]) and len(out["fit_losses"]) == 2
    assert out["learning_curve"][-1][1] == pytest.approx(out["conditions"]["ase"]["auc_1_10"])
    assert set(out["comparisons"]) == {"ase_vs_naive_ase", "ase_vs_random", "naive_ase_vs_random"}
    assert set(out["readouts"]) == {"policy", "hidden"} and out["readouts"]["hidden"]["block"] == "readout_hidden"
    assert out["readouts"]["policy"]["auc_1_10"] == pytest.approx(out["conditions"]["ase"]["auc_1_10"])
    for c in out["conditions"].values():
        assert c["n"] == 4 and len(c["accuracy"]) == 28
    store = Store(db)
    try:
        analysis = StudyAnalysis(store.read)
        versions = {v["id"]: v for v in analysis.model_versions()}
        ids = lambda block: sorted(e.id for e in analysis.episodes(block=block))  # noqa: E731
        assert len(versions) == 2 and all(v["artifact_sha256"] for v in versions.values())
        assert {e.model_version_id for e in analysis.episodes(block="eval_0")} == {None}
        (v1,) = {e.model_version_id for e in analysis.episodes(block="eval_1")}
        assert sorted(versions[v1]["trained_on"]) == ids("initial")
        assert {e.model_version_id for e in analysis.episodes(block="round_1")} == {v1}
        (v2,) = {e.model_version_id for e in analysis.episodes(block="eval_2")}
        assert sorted(versions[v2]["trained_on"]) == sorted(ids("initial") + ids("round_1"))
        # every evaluation block and the final baselines play the same test digits
        digits = lambda block, cond=None: [e.steps()[0]["digit"] for e in analysis.episodes(cond, block)]  # noqa: E731
        assert digits("eval_0") == digits("eval_2") == digits("final", "naive_ase") == digits("final", "unassisted")
        assert {e.steps()[0]["digit"] for e in analysis.episodes(block="initial")} != set(digits("eval_0"))
        results = replay(store.read)
        assert len(results) == 3 * 4 + 20 + 4 * 3 + 4 + 10 and all(r.ok for r in results), [r for r in results if not r.ok][:3]
        # the last fit read out the other way: the same version, its own block, its own choices
        hidden = analysis.episodes(block="readout_hidden")
        assert {e.model_version_id for e in hidden} == {v2}
        from domains.mnist.plugin import _rows_shown

        assert [_rows_shown(e) for e in hidden] != [_rows_shown(e) for e in analysis.episodes(block="eval_2")]
        # and an episode of that block replays alone (the version loads with the block's readout)
        alone = replay(store.read, schedule_index=hidden[0].row["schedule_index"])
        assert len(alone) == 1 and alone[0].ok
    finally:
        store.close()


@pytest.mark.slow
def test_learned_user_model_beats_naive_ase_and_the_initial_one_loses_the_gain_over_three_seeds():
    """The default schedule (500 + 500 initial episodes, 5 rounds of 1000, each fit 6000
    cosine-annealed Adam iterations from b_init) with the full weights, 300 evaluation
    digits, seeds 0-2. Ablation: ASE with the
    initial f_theta in place of the learned one (the curve's first point, the same digits)
    is far worse than naive ASE, let alone the learned model."""
    results = [run_simulation("mnist", ["--user", "q4", "--episodes", "300", "--seed", str(s)]) for s in (0, 1, 2)]
    diffs = []
    for r in results:
        c = r["conditions"]
        assert c["ase"]["auc_1_10"] > c["naive_ase"]["auc_1_10"], (c["ase"]["auc_1_10"], c["naive_ase"]["auc_1_10"])
        curve = [auc for _, auc in r["learning_curve"]]
        assert curve[-1] > curve[0] + 1.0  # the untrained f_theta is far worse than the final one
        assert curve[0] < c["naive_ase"]["auc_1_10"]
        diffs.append(r["comparisons"]["ase_vs_naive_ase"]["diff"])
    assert stats.ttest_1samp(diffs, 0.0, alternative="greater").pvalue < 0.05
    assert stats.combine_pvalues([r["comparisons"]["ase_vs_naive_ase"]["p"] for r in results]).pvalue < 0.01
