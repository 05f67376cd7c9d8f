"""Simulated-user experiments for MNIST under a bandwidth limit (paper Q1 and Q4).

Every episode runs through `assistant.loop.run_episode`. Evaluation digits come from the
test split, and digit i is the same in every condition, so conditions are compared on
paired episodes (paired t-tests in ``comparisons``).

- ``--user bandwidth`` (Q1): the user is the assistant's own encoder fed one row per step,
  labelling with the classifier on its latent. Conditions: unassisted, random, ase.
- ``--user q4``: the user is a separate LSTM classifier. Algorithm 1 starts D with
  ``initial`` random and ``initial`` naive-ASE episodes (training split), fits f_theta,
  then runs ``rounds`` rounds of ``round_episodes`` ASE episodes, each ending with
  ``end_episode`` (D grows; f_theta is refit at the end of each round). After every fit ASE
  is evaluated on the evaluation digits: the learning curve. Conditions: unassisted,
  random, naive_ase, and ase with the final f_theta.

Accuracy at a step is the score of the answer (1 right, 0.1 "not sure", 0 wrong);
``auc_1_10`` is the area under the accuracy curve over steps 1-10 (the sum of the ten
accuracies, so in [0, 10]; ``auc_all`` the same over all 28 steps); standard errors are
over episodes.

Q4 readouts (measured with the default schedule, 300 evaluation digits, seeds 0-2): with
``readout="policy"`` learned ASE's area over steps 1-10 beat naive ASE's on every seed
(+0.45 to +0.51, paired p < 0.006). Its gain is all in the first steps: it finds the one
row that already makes this user answer what it would answer with the whole digit (step-1
accuracy ~0.83 against ~0.48), then plateaus near 0.86 while naive ASE climbs past it
(~0.92 at step 10); over all 28 steps the two are level (areas within 0.12). With
``readout="hidden"`` (the paper's distance between hidden states) learned ASE did not
beat naive ASE (seed 0: -0.14 +- 0.18, p = 0.44).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats
from tqdm import tqdm

from assistant.loop import run_episode
from domains.mnist.assist import learned_ase, make_assistant
from domains.mnist.data import N_ROWS, decode_row
from domains.mnist.env import MNISTBandwidthEnv
from domains.mnist.users import bandwidth_user, q4_user

AUC_STEPS = 10


def summarize(acc: np.ndarray) -> dict:
    """Per-step accuracy and the area over steps 1-10, with standard errors over episodes."""
    acc = np.asarray(acc, dtype=float)
    auc = acc[:, :AUC_STEPS].sum(axis=1)
    n = len(acc)
    se = (lambda v: float(stats.sem(v)) if n > 1 else float("nan"))
    return {
        "n": n,
        "accuracy": [float(a) for a in acc.mean(axis=0)],
        "accuracy_se": [float(stats.sem(acc[:, t])) if n > 1 else float("nan") for t in range(acc.shape[1])],
        "auc_1_10": float(auc.mean()),
        "auc_1_10_se": se(auc),
        "auc_all": float(acc.sum(axis=1).mean()),  # over all 28 steps, for the whole picture
        "auc_all_se": se(acc.sum(axis=1)),
    }


def paired(a: np.ndarray, b: np.ndarray) -> dict:
    """Area of a minus area of b on the same digits: mean, SE, paired t-test (two-sided)."""
    da, db = np.asarray(a)[:, :AUC_STEPS].sum(1), np.asarray(b)[:, :AUC_STEPS].sum(1)
    d = da - db
    if len(d) < 2 or np.all(d == d[0]):
        return {"diff": float(d.mean()), "se": 0.0 if len(d) > 1 else float("nan"), "t": float("nan"), "p": float("nan")}
    t, p = stats.ttest_rel(da, db)
    return {"diff": float(d.mean()), "se": float(stats.sem(d)), "t": float(t), "p": float(p)}


@dataclass
class Runner:
    """Runs episodes of one condition on given digits and collects per-step scores."""

    env: MNISTBandwidthEnv
    bar: tqdm | None = None

    def run(self, assistant, user, indices, *, learn: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(scores [n, 28], rows shown [n, 28]); ``learn`` calls ``assistant.end_episode``."""
        scores = np.zeros((len(indices), N_ROWS))
        rows = np.zeros((len(indices), N_ROWS), dtype=int)
        for i, idx in enumerate(indices):
            ep = run_episode(self.env, assistant, user, options={"index": int(idx)})
            scores[i] = [s.reward for s in ep.steps]
            rows[i] = [decode_row(o)[0] for o in ep.shown]
            if learn:
                assistant.end_episode(ep, user.answer_task())
            if self.bar is not None:
                self.bar.update(1)
        return scores, rows


def _indices(rng: np.random.Generator, n_total: int, n: int) -> np.ndarray:
    return rng.choice(n_total, size=n, replace=n > n_total)


def _bar(total: int, desc: str, progress: bool | None) -> tqdm:
    return tqdm(total=total, desc=desc, disable=None if progress is None else not progress, leave=False)


def _condition(scores: np.ndarray, rows: np.ndarray) -> dict:
    out = summarize(scores)
    out["mean_row_first_5"] = float(rows[:, :5].mean())  # where a condition looks first (13.5 = centre)
    return out


def run_bandwidth(models, episodes: int, seed: int, *, data_dir: str | None = None, progress: bool | None = None) -> dict:
    """Q1: unassisted, random and ASE with the bandwidth-limited user, on the same digits."""
    env = MNISTBandwidthEnv(split="test", data_dir=data_dir)
    root = np.random.SeedSequence(seed)
    idx_rng, rand_rng, ase_rng = (np.random.default_rng(s) for s in root.spawn(3))
    indices = _indices(idx_rng, len(env.labels), episodes)
    conds = ("unassisted", "random", "ase")
    runner = Runner(env, _bar(episodes * len(conds), "mnist episodes", progress))
    rngs = {"unassisted": rand_rng, "random": rand_rng, "ase": ase_rng}
    scores, rows = {}, {}
    for c in conds:
        scores[c], rows[c] = runner.run(make_assistant(c, models, rngs[c]), bandwidth_user(models), indices)
    runner.bar.close()
    return {
        "user": "bandwidth",
        "seed": seed,
        "episodes": episodes,
        "conditions": {c: _condition(scores[c], rows[c]) for c in conds},
        "comparisons": {
            "ase_vs_random": paired(scores["ase"], scores["random"]),
            "ase_vs_unassisted": paired(scores["ase"], scores["unassisted"]),
        },
        "models": _model_info(models),
    }


def run_q4(
    models,
    episodes: int,
    seed: int,
    *,
    initial: int = 500,
    rounds: int = 5,
    round_episodes: int = 1000,
    fit_iterations: int = 1000,
    readout: str = "policy",
    init: str = "random",
    data_dir: str | None = None,
    progress: bool | None = None,
) -> dict:
    """Q4: Algorithm 1 with the learned f_theta against naive ASE, with a learning curve."""
    test_env = MNISTBandwidthEnv(split="test", data_dir=data_dir)
    train_env = MNISTBandwidthEnv(split="train", data_dir=data_dir)
    root = np.random.SeedSequence(seed)
    idx_rng, train_rng, rand_rng, naive_rng, ase_rng = (np.random.default_rng(s) for s in root.spawn(5))
    indices = _indices(idx_rng, len(test_env.labels), episodes)
    user = q4_user(models)
    total = 2 * initial + rounds * round_episodes + (rounds + 2) * episodes + 3 * episodes
    bar = _bar(total, "mnist q4 episodes", progress)
    test, train = Runner(test_env, bar), Runner(train_env, bar)
    ase = learned_ase(
        models, ase_rng, seed=seed, refit_every=max(1, round_episodes), fit_kwargs={"iterations": fit_iterations},
        init=init, readout=readout,
    )

    curve, curve_se, losses = [], [], []
    last: dict = {}

    def evaluate() -> None:
        """ASE with the current f_theta on the evaluation digits: one learning-curve point."""
        last["scores"], last["rows"] = test.run(ase, user, indices)
        s = summarize(last["scores"])
        curve.append([len(ase.dataset), s["auc_1_10"]])
        curve_se.append(s["auc_1_10_se"])

    evaluate()  # D empty: f_theta untrained
    for c, rng in (("random", rand_rng), ("naive_ase", naive_rng)):
        a = make_assistant(c, models, rng)
        for idx in _indices(train_rng, len(train_env.labels), initial):
            ep = run_episode(train_env, a, user, options={"index": int(idx)})
            ase.record(ep.shown, ep.actions)
            bar.update(1)
    if ase.dataset:
        losses.append(float(np.mean(ase.refit().losses[-50:])))
        evaluate()
    for _ in range(rounds):
        n_fits = len(ase.fits)
        train.run(ase, user, _indices(train_rng, len(train_env.labels), round_episodes), learn=True)
        if len(ase.fits) == n_fits:  # a partial round: refit on what was added
            ase.refit()
        losses.append(float(np.mean(ase.fits[-1].losses[-50:])))
        evaluate()

    results, rows = {"ase": last["scores"]}, {"ase": last["rows"]}  # the final f_theta's evaluation
    for c, rng in (("unassisted", rand_rng), ("random", rand_rng), ("naive_ase", naive_rng)):
        results[c], rows[c] = test.run(make_assistant(c, models, rng), user, indices)
    bar.close()
    order = ("unassisted", "random", "naive_ase", "ase")
    return {
        "user": "q4",
        "seed": seed,
        "episodes": episodes,
        "readout": readout,
        "conditions": {c: _condition(results[c], rows[c]) for c in order},
        "comparisons": {
            "ase_vs_naive_ase": paired(results["ase"], results["naive_ase"]),
            "ase_vs_random": paired(results["ase"], results["random"]),
            "naive_ase_vs_random": paired(results["naive_ase"], results["random"]),
        },
        "learning_curve": curve,
        "learning_curve_se": curve_se,
        "fit_losses": losses,
        "schedule": {"initial": initial, "rounds": rounds, "round_episodes": round_episodes, "fit_iterations": fit_iterations},
        "models": _model_info(models),
    }


def _model_info(models) -> dict:
    m = models.metrics
    return {
        "weights": str(models.path) if models.path else None,
        "bandwidth_user_accuracy_full": m.get("bandwidth_user_accuracy_full"),
        "q4_user_accuracy_full": m.get("q4_user_accuracy_full"),
    }


def format_result(result: dict) -> str:
    """A table: per condition the area over steps 1-10 and the accuracy at a few steps, with SEs."""
    show = (1, 2, 3, 5, 10, 15, 20, 28)
    head = f"{'condition':<11} {'area 1-10':>14} {'area 1-28':>15} " + " ".join(f"{'step ' + str(s):>13}" for s in show)
    lines = [f"MNIST, {result['user']} user, {result['episodes']} episodes per condition, seed {result['seed']}", head]
    for c, r in result["conditions"].items():
        cells = " ".join(f"{r['accuracy'][s - 1]:.3f}±{r['accuracy_se'][s - 1]:.3f}".rjust(13) for s in show)
        lines.append(f"{c:<11} {r['auc_1_10']:>7.3f} ± {r['auc_1_10_se']:.3f} {r['auc_all']:>8.3f} ± {r['auc_all_se']:.3f} {cells}")
    for name, d in result.get("comparisons", {}).items():
        lines.append(f"{name}: area difference {d['diff']:+.3f} ± {d['se']:.3f} (paired t = {d['t']:.2f}, p = {d['p']:.2g})")
    if "learning_curve" in result:
        lines.append("learning curve (episodes in D -> ASE area 1-10):")
        for (n, auc), se in zip(result["learning_curve"], result["learning_curve_se"]):
            lines.append(f"  {n:>6} -> {auc:.3f} ± {se:.3f}")
    lines.append("full accuracy table: --json")
    return "\n".join(lines)
