"""2D navigation with an incomplete mental map (paper section 4.2.1): the domain's plugin.

The participant is told, each step, about one object in front of them and must reach a
goal pose; objects of set (a) are missing from their mental map. ASE learns theta, how
much of set (a) they know (`domains.gridnav.user_model`).
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from domains.base import (
    AnalysisSpec,
    Controls,
    DomainOptions,
    Paired,
    PaperResult,
    Screen,
    SimulateValues,
    Simulation,
    TaskQuestion,
)
from domains.gridnav.world import FORWARD, HEADINGS, STAY, TURN_LEFT, TURN_RIGHT
from domains.kinds.tabular import TabularDomain

HEADING_WORDS = dict(zip(HEADINGS, ("north (up)", "east (right)", "south (down)", "west (left)")))
SUMMARY = ("success", "time_to_goal", "distance", "belief_true")


class FitOptions(DomainOptions):
    """Eq. 5 (see `assistant.user_model.fit_user_model`): theta is one bounded scalar, so
    ``auto`` searches [0, 1] directly; ``adam`` (the earlier fit) steps through the
    unrolled filter with ``lr``, ``iterations`` and the two tolerances."""

    method: Literal["auto", "adam", "bounded"] = Field(
        "auto", description="auto: a bounded 1-D search for one scalar; adam: gradient steps"
    )
    lr: float = Field(5e-2, gt=0)
    iterations: int = Field(1000, ge=1, strict=True)
    rel_tol: float = Field(1e-6, ge=0)
    param_tol: float = Field(1e-4, ge=0)


class GridNavOptions(DomainOptions):
    dyn_smoothing: float = Field(0.1, ge=0.0, le=1.0, description="the user model's dynamics noise (0.1 in the study, 0.2 in simulation)")
    layout: Literal["paper", "sparse"] = Field(
        "paper", description="paper: every cell has a unique known landmark (set (c)); sparse: only some do, so learning theta matters"
    )
    layout_seed: int = Field(0, ge=0, strict=True, description="where set (b)'s extra copies (and, sparse, set (c)'s landmarks) stand")
    absent_means: ClassVar[dict] = {"end_at_goal": False}  # episodes stored before the option ran all 25 steps
    end_at_goal: bool = Field(True, description="the episode ends on reaching the goal pose (the original's); false: it runs all 25 steps")
    fixed_theta: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="theta of the ase_fixed condition (an ablation: ASE that never learns); "
        "given to simulate, it also runs ase_fixed on the same tasks",
    )
    fit: FitOptions = FitOptions()


class GridNavScreen(Screen):
    """The mental map with the goal and the current report; practice shades consistent poses."""

    def __init__(self, options: GridNavOptions, practice: bool):
        from domains.gridnav.user_model import models_of

        self.models = models_of(options)
        self.practice = practice

    def reset(self, task) -> None:
        self.task = int(task)
        self.shown: list[int] = []
        self.actions: list[int] = []

    def frame(self, shown):
        from domains.gridnav.render import render_screen

        self.shown.append(int(shown))
        consistent = self.models.consistent_states(self.shown, self.actions) if self.practice else None
        return render_screen(self.models.world, self.task, int(shown), consistent=consistent)

    def observe_action(self, action) -> None:
        self.actions.append(int(action))


class GridNavPlugin(TabularDomain):
    """On the tabular kind (`domains.kinds.tabular`): its tables, conditions (with
    ase_fixed), user-model family and belief map; the world, screen, task question,
    measures and simulated users' options are gridnav's own."""

    name = "gridnav"
    description = "2D navigation to a goal pose from reports of nearby objects"
    env_id = "ase/GridNav-v0"
    env_entry_point = "domains.gridnav.env:GridNavEnv"
    controls = Controls(
        keys={"a": TURN_LEFT, "d": TURN_RIGHT, "w": FORWARD, "s": STAY},
        legend={"W": "move forward", "A": "turn left", "D": "turn right", "S": "stay and look again"},
    )
    Options = GridNavOptions
    default_user = "bayes"
    analysis = AnalysisSpec(
        measures=("time_to_goal", "success", "distance", "belief_true"),
        labels={
            "time_to_goal": "time to goal (steps)",
            "distance": "final distance (normalised)",
            "belief_true": "log-belief in the true pose (simulated users)",
        },
        curves={"distance": "distance to the goal (normalised)"},
        paper=(PaperResult("time_to_goal", ("unassisted", "ase"), 18.02, (1, 11), "2D navigation, 12 people", participants=12),),
    )

    def models(self, options: GridNavOptions):
        from domains.gridnav.user_model import models_of

        return models_of(options)

    def spec(self, options: GridNavOptions):
        return self.models(options).spec

    def make_env(self, options: GridNavOptions):
        from domains.gridnav.env import GridNavEnv
        from domains.gridnav.user_model import models_of

        return GridNavEnv(world=models_of(options).world, end_at_goal=options.end_at_goal)

    def run_batch(self, jobs):
        from domains.gridnav import batch

        return batch.run_batch(jobs) if batch.supports(jobs) else None

    def conditions(self):
        from domains.gridnav.conditions import CONDITIONS

        return CONDITIONS

    @property
    def user_model(self):
        from domains.gridnav.user_model import GridNavFamily

        return GridNavFamily()

    def simulated_users(self):
        from domains.gridnav.users import SIMULATED_USERS

        return SIMULATED_USERS

    def make_screen(self, options: GridNavOptions, practice: bool) -> Screen:
        return GridNavScreen(options, practice)

    def task_question(self, task: Any, rng: np.random.Generator, options: GridNavOptions) -> TaskQuestion:
        from domains.gridnav.user_model import models_of

        world = models_of(options).world
        goal = int(task)
        others = [int(s) for s in rng.permutation(world.n_states) if int(s) != goal][:3]
        values = [goal, *others]
        values = tuple(values[i] for i in rng.permutation(len(values)))
        return TaskQuestion(
            prompt="Which pose was your goal (the green triangle)?",
            options=tuple(describe_pose(world, s) for s in values),
            values=values,
        )

    def measures(self, info: dict, action: Any, next_info: dict) -> dict:
        """Distance to the goal after the action (normalised), and whether it is the goal pose."""
        return {"distance": float(next_info["distance"]), "at_goal": bool(next_info["at_goal"])}

    def episode_measures(self, steps: list[dict]) -> dict[str, float]:
        """Success, time to goal (steps until first at the goal pose; the episode length when
        never), final normalised distance, and the mean log-belief in the true state (simulated users)."""
        hits = [t + 1 for t, m in enumerate(steps) if m["at_goal"]]
        beliefs = [m["belief_true"] for m in steps if "belief_true" in m]
        return {
            "success": float(bool(hits)),
            "time_to_goal": float(hits[0] if hits else len(steps)),
            "distance": float(steps[-1]["distance"]),
            "belief_true": float(np.mean(beliefs)) if beliefs else float("nan"),
        }


def describe_pose(world, s: int) -> str:
    x, y, h = world.pose(s)
    return f"row {y + 1}, column {x + 1}, facing {HEADING_WORDS[HEADINGS[h]]}"


# -- ase-study simulate gridnav ---------------------------------------------------------
def _configure(data: dict, values: SimulateValues) -> None:
    """--fixed-theta T also runs ASE with theta held at T: a block of ase_fixed on the same tasks."""
    if "fixed_theta" in values.options:
        data["blocks"] = [b for b in data["blocks"] if b["name"] != "fixed"] + [
            {"name": "fixed", "conditions": ["ase_fixed"], "tasks": "gridnav-tasks", "episodes": values.episodes}
        ]


def _shown_sets(analysis, report: dict) -> dict:
    """Per condition: the share of shown objects from sets (a), (b) and (c)."""
    from domains.gridnav.world import GridWorld

    rows = {}
    for c in report["conditions"]:
        sets = np.bincount([GridWorld.obs_set(int(o)) for ep in analysis.episodes(c) for o in ep.shown()], minlength=3)
        rows[c] = {"shown_set_fraction": (sets / max(1, sets.sum())).tolist()}
    return {"conditions": rows}


GridNavPlugin.simulation = Simulation(
    protocol="gridnav_sim",
    episodes=10,
    configure=_configure,
    summary=SUMMARY,
    fitted=("theta",),
    paired=(Paired("time_to_goal", "ase", "ase_fixed", key="ase_vs_fixed"),),
    extra_report=_shown_sets,
)
PLUGIN = GridNavPlugin()
