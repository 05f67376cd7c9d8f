"""2D navigation in a study session: assistants per condition, the fit, the task question, the screen."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from assistant.tabular import TabularASE
from domains.base import Demo, Screen, StudySupport, TaskQuestion
from domains.gridnav.experiment import step_measures
from domains.gridnav.models import GridNavModels
from domains.gridnav.render import render_screen
from domains.gridnav.world import HEADINGS, GridWorld

HEADING_WORDS = dict(zip(HEADINGS, ("north (up)", "east (right)", "south (down)", "west (left)")))


@lru_cache(maxsize=8)
def models_for(dyn_smoothing: float = 0.1, layout_seed: int = 0) -> GridNavModels:
    """Tables are derived once per process and setting (soft-Q over 100 goals is the cost)."""
    return GridNavModels(GridWorld(layout_seed=layout_seed), dyn_smoothing=dyn_smoothing)


def _models(options: dict) -> GridNavModels:
    return models_for(float(options.get("dyn_smoothing", 0.1)), int(options.get("layout_seed", 0)))


def make_assistant(condition: str, rng: np.random.Generator, user_model_params: dict | None, options: dict):
    models = _models(options)
    if condition == "ase":
        theta = 0.5 if user_model_params is None else float(user_model_params["theta"])
        return TabularASE(models.problem, models.user_model(theta), rng, learn=False, name="ase")
    return models.make_assistant(condition, rng)


def fit_user_model(demos: list[Demo], options: dict, seed: int) -> dict:
    models = _models(options)
    ase = TabularASE(models.problem, models.user_model(0.5), np.random.default_rng(seed), fit_kwargs={"seed": seed})
    for d in demos:
        ase.record(d.shown, d.actions, d.task)
    fit = ase.refit()
    return {"params": fit.params, "losses": fit.losses}


def make_participant(rng: np.random.Generator, options: dict):
    return _models(options).simulated_user(
        float(options.get("user_theta", 0.0)), rng, dyn_smoothing=float(options.get("user_dyn_smoothing", 0.2))
    )


def describe_pose(world: GridWorld, s: int) -> str:
    x, y, h = world.pose(s)
    return f"row {y + 1}, column {x + 1}, facing {HEADING_WORDS[HEADINGS[h]]}"


def task_question(task, rng: np.random.Generator, options: dict | None = None) -> TaskQuestion:
    world = _models(options or {}).world
    goal = int(task)
    others = [int(s) for s in rng.permutation(world.n_states) if int(s) != goal][:3]
    values = [goal, *others]
    order = rng.permutation(len(values))
    values = tuple(values[i] for i in order)
    return TaskQuestion(
        prompt="Which pose was your goal (the green triangle)?",
        options=tuple(describe_pose(world, s) for s in values),
        values=values,
    )


class GridNavScreen(Screen):
    """The mental map with the goal and the current report; practice shades consistent poses."""

    def __init__(self, options: dict, practice: bool):
        self.models = _models(options)
        self.practice = practice

    def reset(self, task) -> None:
        self.task = int(task)
        self.shown: list[int] = []
        self.actions: list[int] = []

    def frame(self, shown):
        self.shown.append(int(shown))
        consistent = self.models.consistent_states(self.shown, self.actions) if self.practice else None
        return render_screen(self.models.world, self.task, int(shown), consistent=consistent)

    def observe_action(self, action) -> None:
        self.actions.append(int(action))


STUDY = StudySupport(
    make_assistant=make_assistant,
    fit_user_model=fit_user_model,
    make_participant=make_participant,
    task_question=task_question,
    make_screen=GridNavScreen,
    measure=step_measures,
)
