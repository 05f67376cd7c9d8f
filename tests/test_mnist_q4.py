"""Paper Q4 on MNIST: ASE learns an RNN model f_theta of a user whose state is not the
assistant's, by Algorithm 1, and with enough episodes beats naive ASE.

Fast tests: the schedule's bookkeeping, and that fitting on the user's answers does learn
them (tiny models, a small D). The claim itself (learned beats naive, over three seeds) is
the slow test, with the full weights and the default schedule.
"""

import numpy as np
import pytest
import torch
from scipy import stats

from assistant.loop import run_episode
from domains.mnist.assist import learned_ase, make_assistant
from domains.mnist.env import MNISTBandwidthEnv
from domains.mnist.experiment import run_q4
from domains.mnist.testing import tiny_models
from domains.mnist.users import q4_user


@pytest.fixture(scope="module")
def models():
    return tiny_models()


def test_schedule_bookkeeping_and_result_shape(models):
    r = run_q4(models, 12, 0, initial=30, rounds=2, round_episodes=25, fit_iterations=20, progress=False)
    assert set(r["conditions"]) == {"unassisted", "random", "naive_ase", "ase"}
    # D: empty, then 30 random + 30 naive-ASE episodes, then +25 per round
    assert [n for n, _ in r["learning_curve"]] == [0, 60, 85, 110]
    assert len(r["learning_curve_se"]) == 4 and len(r["fit_losses"]) == 3
    for c in r["conditions"].values():
        assert len(c["accuracy"]) == 28 and c["n"] == 12
    # the final curve point is the ASE condition's own evaluation
    assert r["learning_curve"][-1][1] == pytest.approx(r["conditions"]["ase"]["auc_1_10"])
    assert {"ase_vs_naive_ase", "ase_vs_random"} <= set(r["comparisons"])


def test_q4_user_is_not_the_assistants_encoder(models):
    """The two users answer differently on the same partial images, so naive ASE's model is wrong."""
    env = MNISTBandwidthEnv()
    from domains.mnist.users import bandwidth_user

    disagree = 0
    for i in range(30):
        a = make_assistant("random", models, np.random.default_rng(i))
        ep = run_episode(env, a, q4_user(models), options={"index": i})
        bw = bandwidth_user(models)
        bw.reset(None)
        disagree += sum(bw.act(o) != act for o, act in zip(ep.shown, ep.actions))
    assert disagree > 0.05 * 30 * 28


def test_fitting_f_theta_on_the_users_answers_predicts_held_out_answers(models):
    """Algorithm 1's fit (Eq. 5) learns the Q4 user's answers: held-out answer accuracy of
    pi_theta rises far above chance (and above the untrained model) with a few hundred episodes."""
    train_env, test_env = MNISTBandwidthEnv(split="train"), MNISTBandwidthEnv(split="test")
    user = q4_user(models)
    ase = learned_ase(models, np.random.default_rng(0), fit_kwargs={"iterations": 300})
    rng = np.random.default_rng(1)
    for i in rng.choice(len(train_env.labels), 300, replace=False):
        ep = run_episode(train_env, make_assistant("random", models, rng), user, options={"index": int(i)})
        ase.record(ep.shown, ep.actions)
    held = [run_episode(test_env, make_assistant("random", models, rng), user, options={"index": i}) for i in range(100)]
    obs = torch.as_tensor(np.stack([np.asarray(e.shown) for e in held]), dtype=torch.float32)
    answers = np.asarray([e.actions for e in held])

    def agreement():
        with torch.no_grad():
            return float((ase.net(obs).argmax(-1).numpy() == answers).mean())

    before = agreement()
    ase.refit()
    after = agreement()
    assert after > 0.6 and after > before + 0.3, (before, after)


@pytest.mark.slow
def test_learned_user_model_beats_naive_ase_over_three_seeds():
    from domains.mnist.models import load_or_train

    full = load_or_train()
    results = [run_q4(full, 300, seed, progress=False) for seed in (0, 1, 2)]
    diffs = []
    for r in results:
        c = r["conditions"]
        assert c["ase"]["auc_1_10"] > c["naive_ase"]["auc_1_10"], (r["seed"], c["ase"]["auc_1_10"], c["naive_ase"]["auc_1_10"])
        curve = [auc for _, auc in r["learning_curve"]]
        assert curve[-1] > curve[0] + 1.0  # learning: untrained f_theta is far worse than the final one
        diffs.append(r["comparisons"]["ase_vs_naive_ase"]["diff"])
    assert stats.ttest_1samp(diffs, 0.0, alternative="greater").pvalue < 0.05
    assert stats.combine_pvalues([r["comparisons"]["ase_vs_naive_ase"]["p"] for r in results]).pvalue < 0.01
