"""The tilt lander in a study session: assistants per condition, the fit, the simulated participant, the screen.

Differences from gridnav that the session runner needs to know:

- The frame depends on the world, not only on the shown observation (the indicator angle,
  a float): `LanderScreen` draws the env it is bound to, so the runner binds the episode's
  env (``screen.bind(env)``, or ``make_screen(options, practice, env=env)``) before the
  first frame. Drawn inside ``participant.act(shown)`` it shows the world the assistant
  just chose ``shown`` for.
- There is no end-of-episode task question: the task is always "keep the lander level",
  so ``task_question`` returns None.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from assistant.perception import PerceptionASE, fit_perception_model
from domains.base import Demo, Screen, StudySupport
from domains.lander.experiment import step_measures
from domains.lander.models import FIT_DEFAULTS, N_ACTIONS, ThrusterPolicy, make_assistant as _make_condition, true_angle, user_model
from domains.lander.render import render_screen
from domains.lander.users import OFFSET, simulated_user


def _policy(params: dict | None) -> ThrusterPolicy:
    p = (params or {}).get("policy") or {}
    return ThrusterPolicy(**{k: float(p[k]) for k in ("threshold", "temperature", "lapse") if k in p})


def make_assistant(condition: str, rng: np.random.Generator | None, user_model_params: dict | None, options: dict | None = None):
    """One episode's assistant; ASE uses the stored model version as it is (refits happen between episodes)."""
    if condition == "ase":
        theta = None if user_model_params is None else tuple(user_model_params["theta"])
        return PerceptionASE(user_model(theta), _policy(user_model_params), true_angle, N_ACTIONS, learn=False, name="ase")
    return _make_condition(condition)


def fit_user_model(demos: list[Demo], options: dict | None, seed: int) -> dict:
    """theta (and the policy's nuisance parameters) on all the demos' shown angles and thruster actions."""
    model, policy = user_model(), ThrusterPolicy()
    shown = np.concatenate([np.asarray(d.shown, dtype=np.float64) for d in demos]) if demos else np.zeros(0)
    actions = np.concatenate([np.asarray(d.actions, dtype=np.int64) for d in demos]) if demos else np.zeros(0, dtype=np.int64)
    fit = fit_perception_model(model, policy, shown, actions, n_actions=N_ACTIONS, seed=seed, **{**FIT_DEFAULTS, **((options or {}).get("fit") or {})})
    return {"params": {**fit.params, "policy": policy.parameters_dict()}, "losses": fit.losses}


def make_participant(rng: np.random.Generator, options: dict | None = None):
    """A simulated participant for dry runs: ``options["user"]`` in half / offset / unbiased (default half)."""
    options = options or {}
    return simulated_user(str(options.get("user", "half")), rng, offset=float(options.get("offset", OFFSET)))


def task_question(task: Any, rng: np.random.Generator, options: dict | None = None):
    return None


class LanderScreen(Screen):
    """The participant's frame: body dimmed (practice: in full colour), indicator at the shown angle."""

    def __init__(self, options: dict | None = None, practice: bool = False, env=None):
        options = options or {}
        self.practice = bool(practice)
        self.scale = float(options.get("scale", 1.0))
        self.dead_zone = float(options.get("dead_zone", 0.0))
        self.env = env

    def bind(self, env) -> "LanderScreen":
        self.env = env
        return self

    def frame(self, shown):
        if self.env is None:
            raise RuntimeError("LanderScreen draws the lander's world: bind(env) to the episode's env first")
        return render_screen(self.env, float(shown), practice=self.practice, scale=self.scale, dead_zone=self.dead_zone)


STUDY = StudySupport(
    make_assistant=make_assistant,
    fit_user_model=fit_user_model,
    make_participant=make_participant,
    task_question=task_question,
    make_screen=LanderScreen,
    measure=step_measures,
)
