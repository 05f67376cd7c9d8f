"""Indoor navigation on a generated floor (paper appendix, Q3): the domain's plugin.

The paper's Q3 asks whether ASE makes a simulated user's internal belief more accurate.
A user who knows the floor plan (their mental map) walks to a goal pose, told about one
thing in view at a time; they are bandwidth-limited (an observation of more than one
object is ignored). Unassisted passes on the ambient report (one visible category, by
the share of the view it fills: mostly wall, floor and ceiling); random names any of the
34 categories; ASE names the one that brings the user's belief closest to its own
(Eq. 3), typically a landmark. In the browser the report is also spoken (``speak``).

Choices where the paper is silent or the notes differ (see the options' descriptions):

- ``obs_every`` (default 1, a report every step): the notes say the original gave one
  observation every 5 actions, but the paper's table cannot come from that here: with
  the user's dynamics smoothed by 0.2, a belief after any silent step is at least 0.2/|S|
  everywhere (log >= -9.0), so random's mean log-belief of -20.44 needs a report every
  step. Measured (100 episodes x seeds 0-2): every step gives random -20.36/-20.37/-20.37
  and ASE success 1.00/0.99/1.00 in 39-41 steps (the paper: -20.44; 1.00 in 38.55);
  ``obs_every: 5`` (the notes') gives random about -10.5 and ASE success 0.20-0.27.
- ``ambient`` (default ``share``, as the notes and the issue say: a visible category drawn
  by the share of the view it fills, so walls, floor and ceiling are ~92% of the reports):
  unassisted then reaches the goal in 0.24-0.30 of episodes (the paper: 0.73).
  ``ambient: uniform`` (uniform among the visible categories, as the paper's figure
  caption says) measured 0.75-0.79 and a log-belief of -1.53 to -1.62 (the paper: -1.70).
- ``step_cost`` (default 3): the paper's "constant negative penalty" per step has no size.
  With 4 actions the soft-Q entropy bonus is up to log 4 = 1.39 per step, so a cost of 1
  makes the soft-optimal user wander (an oracle who knows its pose: success 0.00 in 100
  episodes), 2 gives 0.80, 3 gives 1.00.
- the assistant's camera sees the whole visible set every step (its evidence).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field

from domains.base import AnalysisSpec, Controls, DomainOptions, Screen, SimulateValues, Simulation, TaskQuestion
from domains.kinds.sparse_tabular import SparseTabularDomain

# = domains.indoor.world's actions, repeated so that --help needs no numpy tables
TURN_LEFT, TURN_RIGHT, FORWARD, STAY = range(4)
HEADING_WORDS = ("north (up)", "east (right)", "south (down)", "west (left)")
SUMMARY = ("success", "distance", "time_to_goal", "belief_true")
# The paper's table (Habitat navigation, 100 episodes): mean, standard error
PAPER = {
    "unassisted": {"success": (0.73, 0.04), "distance": (0.10, 0.02), "time_to_goal": (70.87, 2.72), "belief_true": (-1.70, 0.02)},
    "random": {"success": (0.02, 0.01), "distance": (1.00, 0.04), "time_to_goal": (99.99, 0.71), "belief_true": (-20.44, 0.08)},
    "ase": {"success": (1.00, 0.00), "distance": (0.00, 0.00), "time_to_goal": (38.55, 1.60), "belief_true": (-0.72, 0.02)},
}


class IndoorOptions(DomainOptions):
    floor_seed: int = Field(0, ge=0, strict=True, description="the generated floor (0: 1,640 poses)")
    max_steps: int = Field(100, ge=1, le=1000, strict=True, description="steps per episode (the paper: 100)")
    obs_every: int = Field(
        1,
        ge=1,
        le=1000,
        strict=True,
        description="a report every this many steps, nothing said between (1: the paper's table; the notes: 5)",
    )
    dyn_smoothing: float = Field(0.2, ge=0.0, le=1.0, description="the user model's dynamics noise (the paper's simulations: 0.2)")
    step_cost: float = Field(3.0, gt=0.0, le=1000.0, description="the soft-optimal policy's cost per step (above log 4 for shortest paths)")
    ambient: Literal["share", "uniform"] = Field(
        "share", description="the ambient report: a visible category by its share of the view (the notes) or uniformly (the paper's figure)"
    )
    user_model: Literal["known", "fit"] = Field(
        "known", description="ASE's user model: b_H itself (the paper's Q3) or theta fitted from demonstrations"
    )
    speak: bool = Field(False, description="the browser says each report aloud (speech synthesis)")


class IndoorScreen(Screen):
    """The mental map with the goal and the current report (`domains.indoor.render`);
    ``speech`` is the report's words when the protocol asks for speech."""

    def __init__(self, options: IndoorOptions):
        from domains.indoor.user_model import models_of

        self.world = models_of(options).world
        self.speak = options.speak

    def reset(self, task) -> None:
        self.task = int(task)

    def frame(self, shown):
        from domains.indoor.render import render_screen

        return render_screen(self.world, self.task, int(shown))

    def speech(self, shown) -> str | None:
        from domains.indoor.render import speech_text

        return speech_text(int(shown)) if self.speak else None


class IndoorPlugin(SparseTabularDomain):
    """On the sparse tabular kind (`domains.kinds.sparse_tabular`): its filter, Eq. 3 search,
    theta family, ASE conditions, Bayes-filter user and belief map; indoor's own are the
    floor, the ray cast, the screen, random (any category), b_H as a known model, the measures."""

    name = "indoor"
    description = "walk to a goal pose on a floor plan from reports of one thing in view (Q3)"
    env_id = "ase/IndoorNav-v0"
    env_entry_point = "domains.indoor.env:IndoorNavEnv"
    controls = Controls(
        keys={"a": TURN_LEFT, "d": TURN_RIGHT, "w": FORWARD, "s": STAY},
        legend={"W": "move forward", "A": "turn left", "D": "turn right", "S": "stay"},
    )
    Options = IndoorOptions
    default_user = "bandwidth"
    analysis = AnalysisSpec(
        measures=("success", "time_to_goal", "distance", "belief_true"),
        labels={
            "time_to_goal": "time to goal (steps)",
            "distance": "final distance (normalised)",
            "belief_true": "log-belief in the true pose",
        },
        curves={"distance": "distance to the goal (normalised)"},
    )

    def models(self, options: IndoorOptions):
        from domains.indoor.user_model import models_of

        return models_of(options)

    def make_env(self, options: IndoorOptions):
        from domains.indoor.env import IndoorNavEnv

        return IndoorNavEnv(world=self.models(options).world, max_steps=options.max_steps, obs_every=options.obs_every)

    def conditions(self):
        from domains.indoor.conditions import CONDITIONS

        return CONDITIONS

    @property
    def user_model(self):
        from domains.indoor.user_model import IndoorFamily

        return IndoorFamily()

    def simulated_users(self):
        from domains.indoor.users import SIMULATED_USERS

        return SIMULATED_USERS

    def make_screen(self, options: IndoorOptions, practice: bool) -> Screen:
        return IndoorScreen(options)

    def task_question(self, task: Any, rng: np.random.Generator, options: IndoorOptions) -> TaskQuestion:
        world = self.models(options).world
        goal = int(task)
        others = [int(s) for s in rng.choice(world.n_states, size=8, replace=False) if int(s) != goal][:3]
        values = [goal, *others]
        values = tuple(values[i] for i in rng.permutation(len(values)))
        return TaskQuestion(
            prompt="Which pose was your goal (the green arrow)?", options=tuple(describe_pose(world, s) for s in values), values=values
        )

    def measures(self, info: dict, action: Any, next_info: dict) -> dict:
        """Floor distance to the goal after the action (over the start's), and whether it is the goal pose."""
        return {"distance": float(next_info["distance"]), "at_goal": bool(next_info["at_goal"])}

    def episode_measures(self, steps: list[dict]) -> dict[str, float]:
        """Success, time to goal (steps until at the goal pose; the episode's length when
        never, i.e. max_steps), final distance, and the mean log-belief in the true pose."""
        hits = [t + 1 for t, m in enumerate(steps) if m["at_goal"]]
        beliefs = [m["belief_true"] for m in steps if "belief_true" in m]
        return {
            "success": float(bool(hits)),
            "distance": float(steps[-1]["distance"]) if steps else float("nan"),
            "time_to_goal": float(hits[0] if hits else len(steps)),
            "belief_true": float(np.mean(beliefs)) if beliefs else float("nan"),
        }


def describe_pose(world, s: int) -> str:
    x, y, h = world.pose(s)
    return f"{world.plan.room_name(x, y)}, row {y + 1}, column {x + 1}, facing {HEADING_WORDS[h]}"


# -- ase-study simulate indoor --------------------------------------------------------------
def _configure(data: dict, values: SimulateValues) -> None:
    """--user-model fit refits the ASE block's theta on the naive-ASE block before it starts."""
    if data["options"].get("user_model") == "fit":
        for block in data["blocks"]:
            if block["conditions"] == ["ase"]:
                block["retrain"] = {"data_blocks": ["naive_ase"], "before_block": True}


def _shown_kinds(episodes) -> dict[str, float]:
    """Of the report steps: the share naming structure (wall, floor, ceiling), one object, or several."""
    from domains.indoor.env import categories_of
    from domains.indoor.render import EVERYWHERE

    counts = {"structure": 0, "object": 0, "several": 0}
    for ep in episodes:
        for o in ep.shown():
            cats = categories_of(int(o))
            if len(cats) > 1:
                counts["several"] += 1
            elif cats:
                counts["structure" if cats[0] in EVERYWHERE else "object"] += 1
    total = max(1, sum(counts.values()))
    return {k: v / total for k, v in counts.items()}


def _extra_report(analysis, report: dict) -> dict:
    """The floor, what each condition showed, and the paper's figures (mean, SE) beside ours."""
    from domains.indoor.floorplan import N_CATEGORIES
    from domains.indoor.user_model import models_of

    options = analysis.plugin.options(analysis.protocol_options)
    rows = {c: {"shown": _shown_kinds(analysis.episodes(c))} for c in report["conditions"]}
    for c in rows.keys() & PAPER.keys():
        rows[c]["paper"] = {k: list(v) for k, v in PAPER[c].items()}
    return {
        "states": models_of(options).world.n_states,
        "objects": N_CATEGORIES,
        "obs_every": options.obs_every,
        "user_model": options.user_model,
        "conditions": rows,
    }


IndoorPlugin.simulation = Simulation(
    protocol="indoor_sim", episodes=20, configure=_configure, summary=SUMMARY, fitted=("theta",), extra_report=_extra_report
)
PLUGIN = IndoorPlugin()
