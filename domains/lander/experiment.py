"""Algorithm 1 with simulated users, run the way the lander study ran (paper section 4.2.2).

``episodes`` unassisted episodes (indicator at the true angle) come first; ASE is fitted on
them, then plays ``train_episodes`` training episodes, refitting after each, and finally
``episodes`` evaluation episodes with the last model. Evaluation episode i starts from the
same seed (same random force and push) as unassisted episode i, so the two conditions are
compared on paired starts. Tilt is |true angle| of the frame each action answered.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats
from tqdm import tqdm

from assistant.loop import Episode, run_episode
from domains.lander.env import TiltLanderEnv
from domains.lander.models import exaggeration_ratio, make_assistant
from domains.lander.users import OFFSET, simulated_user

REPORTED = ("unassisted", "ase")
MEASURES = ("tilt_mean", "tilt_at_80", "landed")
TRAIN_EPISODES = 5
TILT_STEP = 80  # the paper plots tilt at step 80, where assistance shows


def step_measures(info: dict, next_info: dict, participant) -> dict:
    """Per step: the true angle and tilt of the frame shown, airborne or not; how the episode ended."""
    m = {"angle": float(info["angle"]), "tilt": abs(float(info["angle"])), "airborne": bool(info["airborne"])}
    for k in ("landed", "crashed", "touchdown", "out_of_bounds"):
        if k in next_info:
            m[k] = bool(next_info[k])
    perceived = getattr(participant, "perceived", None)
    if perceived is not None:
        m["perceived"] = float(perceived)
    return m


def episode_summary(ep: Episode) -> dict:
    """Mean |tilt| while airborne, |tilt| at step 80 (at touchdown if it came earlier), landed."""
    tilts = np.array([s.measures["tilt"] for s in ep.steps if s.measures["airborne"]])
    at = min(TILT_STEP, len(ep.steps) - 1)
    return {
        "tilt_mean": float(tilts.mean()) if tilts.size else float("nan"),
        "tilt_at_80": float(ep.steps[at].measures["tilt"]),
        "landed": float(bool(ep.steps[-1].measures.get("landed", False))),
        "steps": len(ep.steps),
    }


def _finite_or_none(x):
    """JSON has no NaN: undefined figures (an SE from one episode) become null."""
    if isinstance(x, float):
        return x if np.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _finite_or_none(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_finite_or_none(v) for v in x]
    return x


def mean_se(values) -> tuple[float, float]:
    v = np.asarray(values, dtype=float)
    return float(v.mean()), (float(stats.sem(v)) if len(v) > 1 else float("nan"))


@dataclass
class ExperimentResult:
    user: str
    episodes: dict[str, list[dict]]  # condition -> per-episode summaries
    angle_pairs: dict[str, tuple[np.ndarray, np.ndarray]]  # condition -> (true angles, shown angles)
    theta_hat: list[float]
    theta_history: list[list[float]] = field(default_factory=list)  # after each fit
    shown_at_level: float = 0.0  # the angle ASE shows when the lander is level

    @property
    def exaggeration(self) -> float:
        return exaggeration_ratio(*self.angle_pairs["ase"])

    def to_json(self) -> dict:
        conds = {}
        for c, eps in self.episodes.items():
            conds[c] = {"n": len(eps)}
            for k in MEASURES:
                conds[c][k], conds[c][f"{k}_se"] = mean_se([e[k] for e in eps])
        ase, una = ([e["tilt_mean"] for e in self.episodes[c]] for c in ("ase", "unassisted"))
        p = float(stats.ttest_rel(ase, una).pvalue) if len(ase) > 1 and len(ase) == len(una) else float("nan")
        return _finite_or_none({
            "user": self.user,
            "conditions": conds,
            "theta_hat": self.theta_hat,
            "exaggeration": self.exaggeration,
            "shown_at_level": self.shown_at_level,
            "tilt_mean_paired_p": p,  # paired t-test over episodes (same starts), two-sided
            "theta_history": self.theta_history,
        })


def run_experiment(
    episodes: int,
    seed: int,
    user: str = "half",
    *,
    train_episodes: int = TRAIN_EPISODES,
    offset: float = OFFSET,
    fit_kwargs: dict | None = None,
    progress: bool | None = None,
) -> ExperimentResult:
    if episodes < 1:
        raise ValueError("episodes must be at least 1")
    env = TiltLanderEnv()
    root = np.random.SeedSequence(seed)
    eval_seeds, train_seeds = (s.generate_state(n) for s, n in zip(root.spawn(2), (episodes, max(train_episodes, 1))))
    participant = simulated_user(user, np.random.default_rng(root.spawn(1)[0]), offset=offset)
    unassisted = make_assistant("unassisted")
    ase = make_assistant("ase", fit_kwargs={"seed": seed, **(fit_kwargs or {})})

    schedule = [("unassisted", int(s)) for s in eval_seeds]
    schedule += [("train", int(s)) for s in train_seeds[:train_episodes]]
    schedule += [("ase", int(s)) for s in eval_seeds]
    results: dict[str, list[dict]] = {c: [] for c in REPORTED}
    pairs: dict[str, tuple[list, list]] = {c: ([], []) for c in REPORTED}
    history: list[list[float]] = []
    fitted = False
    bar = tqdm(schedule, desc=f"lander episodes ({user} user)", disable=None if progress is None else not progress, leave=False)
    for cond, ep_seed in bar:
        if cond != "unassisted" and not fitted:
            ase.refit()
            history.append(ase.user_model_params()["theta"])
            fitted = True
        assistant = unassisted if cond == "unassisted" else ase
        ep = run_episode(env, assistant, participant, seed=ep_seed, measure=step_measures)
        if cond == "unassisted":
            ase.record(ep.shown, ep.actions)
        elif cond == "train":
            ase.end_episode(ep, None)
            history.append(ase.user_model_params()["theta"])
        if cond in results:
            results[cond].append(episode_summary(ep))
            pairs[cond][0].extend(s.measures["angle"] for s in ep.steps)
            pairs[cond][1].extend(ep.shown)
    env.close()
    return ExperimentResult(
        user=user,
        episodes=results,
        angle_pairs={c: (np.asarray(t), np.asarray(s)) for c, (t, s) in pairs.items()},
        theta_hat=ase.user_model_params()["theta"],
        theta_history=history,
        shown_at_level=ase.show(0.0),
    )


def format_result(result: dict) -> str:
    lines = [f"simulated user: {result['user']}",
             f"{'condition':<12} {'mean |tilt| airborne':>22} {'|tilt| at step 80':>20} {'landed':>14}"]
    def cell(r, k, digits):
        se = r[k + "_se"]
        return f"{r[k]:.{digits}f} ± {se:.{digits}f}" if se is not None else f"{r[k]:.{digits}f}"

    for cond, r in result["conditions"].items():
        cells = [cell(r, "tilt_mean", 4), cell(r, "tilt_at_80", 4), cell(r, "landed", 2)]
        lines.append(f"{cond:<12} {cells[0]:>22} {cells[1]:>20} {cells[2]:>14}")
    t0, t1 = result["theta_hat"]
    lines.append(f"theta_hat = [{t0:.4f}, {t1:.4f}]  (a user who perceives what is shown: [0, {2 / np.pi:.4f}])")
    ratio, p = result["exaggeration"], result["tilt_mean_paired_p"]
    lines.append(f"exaggeration (shown / true, |true| < 0.2 rad) = {ratio:.3f}" if ratio is not None else "exaggeration: no true angle under 0.2 rad")
    lines.append(f"ASE shows {result['shown_at_level']:+.4f} rad when the lander is level")
    if p is not None:
        lines.append(f"paired t-test on mean tilt over episodes, ASE vs unassisted: p = {p:.3g}")
    return "\n".join(lines)
