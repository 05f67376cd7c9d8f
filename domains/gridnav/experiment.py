"""Algorithm 1 with simulated users, run the way the 2D-navigation study ran.

Unassisted and naive-ASE episodes come first (interleaved, same start/goal pairs), theta is
fitted on all of them, then the ASE episodes run with the fitted model. Episode i uses the
same start and goal in every condition, so conditions are compared on paired tasks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats
from tqdm import tqdm

from assistant.loop import Episode, run_episode
from domains.gridnav.env import GridNavEnv
from domains.gridnav.models import GridNavModels

REPORTED = ("unassisted", "naive_ase", "ase")
MEASURES = ("success", "time_to_goal", "distance", "belief_true")


def step_measures(info: dict, next_info: dict, participant) -> dict:
    """Per-step measures: distance after the action, goal reached, user's log-belief in the true state."""
    m = {"distance": float(next_info["distance"]), "at_goal": bool(next_info["at_goal"])}
    belief = getattr(participant, "log_belief", None)
    if belief is not None:
        m["belief_true"] = float(belief[info["state"]])
    return m


def episode_summary(ep: Episode) -> dict:
    """Success, time to goal (steps until first at the goal pose; the episode length when never),
    final normalised distance and mean log-belief in the true state."""
    hits = [s.t + 1 for s in ep.steps if s.measures["at_goal"]]
    beliefs = [s.measures["belief_true"] for s in ep.steps if "belief_true" in s.measures]
    return {
        "success": float(bool(hits)),
        "time_to_goal": float(hits[0] if hits else len(ep.steps)),
        "distance": ep.steps[-1].measures["distance"],
        "belief_true": float(np.mean(beliefs)) if beliefs else float("nan"),
    }


def mean_se(values) -> dict:
    v = np.asarray(values, dtype=float)
    return {"mean": float(v.mean()), "se": float(stats.sem(v)) if len(v) > 1 else float("nan")}


@dataclass
class ExperimentResult:
    episodes: dict[str, list[dict]]  # condition -> per-episode summaries
    shown_sets: dict[str, list[int]]  # condition -> object set (0/1/2) of every shown observation
    theta_hat: float
    losses: list[float]

    def to_json(self) -> dict:
        conds = {}
        for c, eps in self.episodes.items():
            conds[c] = {"n": len(eps)}
            for k in MEASURES:
                m = mean_se([e[k] for e in eps])
                conds[c][k], conds[c][f"{k}_se"] = m["mean"], m["se"]
            conds[c]["shown_set_fraction"] = np.bincount(self.shown_sets[c], minlength=3).astype(float).tolist()
            total = sum(conds[c]["shown_set_fraction"]) or 1.0
            conds[c]["shown_set_fraction"] = [x / total for x in conds[c]["shown_set_fraction"]]
        return {"conditions": conds, "theta_hat": self.theta_hat}


def run_experiment(
    episodes: int,
    seed: int,
    user_theta: float = 0.0,
    user_dyn_smoothing: float = 0.2,
    model_dyn_smoothing: float = 0.2,
    fit_kwargs: dict | None = None,
    progress: bool | None = None,
    models: GridNavModels | None = None,
) -> ExperimentResult:
    models = models or GridNavModels(dyn_smoothing=model_dyn_smoothing)
    env = GridNavEnv(world=models.world)
    root = np.random.SeedSequence(seed)
    task_seeds = root.spawn(1)[0].generate_state(episodes)
    rngs = {c: np.random.default_rng(root.spawn(1)[0]) for c in ("assistant", "user")}
    fit_kwargs = {"seed": seed, **(fit_kwargs or {})}
    assistants = {c: models.make_assistant(c, rngs["assistant"], fit_kwargs=fit_kwargs) for c in REPORTED}
    ase = assistants["ase"]
    user = models.simulated_user(user_theta, rngs["user"], dyn_smoothing=user_dyn_smoothing)

    results: dict[str, list[dict]] = {c: [] for c in REPORTED}
    shown_sets: dict[str, list[int]] = {c: [] for c in REPORTED}
    schedule = [(c, i) for i in range(episodes) for c in ("unassisted", "naive_ase")]
    schedule += [("ase", i) for i in range(episodes)]
    bar = tqdm(schedule, desc="gridnav episodes", disable=None if progress is None else not progress, leave=False)
    fitted = False
    for cond, i in bar:
        if cond == "ase" and not fitted:
            ase.refit()
            fitted = True
        ep = run_episode(env, assistants[cond], user, seed=int(task_seeds[i]), measure=step_measures)
        if cond != "ase":
            ase.record(ep.shown, ep.actions, user.answer_task())
        results[cond].append(episode_summary(ep))
        shown_sets[cond].extend(models.world.obs_set(o) for o in ep.shown)
    fit = ase.fits[-1] if ase.fits else None
    return ExperimentResult(results, shown_sets, float(ase.user_model_params()["theta"]), fit.losses if fit else [])


def format_result(result: dict) -> str:
    lines = [f"{'condition':<12} {'success':>14} {'time to goal':>16} {'final distance':>16} {'log b(true s)':>16}"]
    for cond, r in result["conditions"].items():
        cells = [f"{r[k]:.3f} ± {r[k + '_se']:.3f}" for k in MEASURES]
        lines.append(f"{cond:<12} {cells[0]:>14} {cells[1]:>16} {cells[2]:>16} {cells[3]:>16}")
    lines.append(f"theta_hat = {result['theta_hat']:.4f}")
    return "\n".join(lines)
