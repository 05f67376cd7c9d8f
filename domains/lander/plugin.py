"""Lunar Lander with a tilt indicator (paper section 4.2.2, Q2: a perception bias ASE must learn): the domain's plugin.

The participant keeps the lander level with the side thrusters (held arrow keys, real
time at 15 steps/s) reading its tilt off a red indicator; the body itself is drawn dimmed.
The shown observation is the indicator's angle (a float). ASE learns how the participant
perceives that angle (`domains.lander.user_model`) and shows the angle they perceive as the
true one. There is no end-of-episode task question: the task is always "keep it level".

Light on purpose: Box2D, torch and PIL load only inside the methods.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from pydantic import Field

from domains.base import AnalysisSpec, Controls, DomainOptions, Paired, PaperResult, Screen, SimulateValues, Simulation
from domains.kinds.indicator import IndicatorPlugin, PerceptionFitOptions
from domains.lander.actions import LEFT, NOOP, RIGHT
from domains.lander.indicator import TILT

TILT_STEP = 80  # the paper plots tilt at step 80, where assistance shows
OUTCOMES = ("landed", "crashed", "touchdown", "out_of_bounds")
SUMMARY = ("tilt_mean", "tilt_at_80", "landed")
LEVEL_RANGE = 0.2  # rad: the exaggeration is the shown/true slope for |true| below this


class LanderOptions(DomainOptions):
    scale: float = Field(1.0, gt=0, le=4, description="the participant's frame size, relative to gym's 600x400 viewport (plus sky)")
    absent_means: ClassVar[dict] = {"dead_zone": 0.0}  # episodes stored before the option had none
    dead_zone: float = Field(
        0.1,
        ge=0,
        le=1,
        description="rad: the indicator drawn shrunk toward level by this much (0.1 as in the original study; simulated users see it too)",
    )
    max_steps: int = Field(150, ge=1, le=100_000, strict=True, description="steps before an episode is cut off (10 s at 15 steps/s)")
    fit: PerceptionFitOptions = PerceptionFitOptions()


class LanderScreen(Screen):
    """The participant's frame: body dimmed (practice: in full colour), indicator at the shown angle.

    It draws the world, not only the shown angle: the runner binds the episode's env
    (``screen.bind(env)``) before the first frame.
    """

    def __init__(self, options: LanderOptions, practice: bool):
        self.practice = bool(practice)
        self.scale = float(options.scale)
        self.dead_zone = float(options.dead_zone)

    def frame(self, shown):
        if self.env is None:
            raise RuntimeError("LanderScreen draws the lander's world: bind(env) to the episode's env first")
        from domains.lander.render import render_screen

        return render_screen(self.env, float(shown), practice=self.practice, scale=self.scale, dead_zone=self.dead_zone, thrust=self.thrust)

    thrust = NOOP  # the action being applied: its side thruster's flame is drawn

    def reset(self, task) -> None:
        super().reset(task)
        self.thrust = NOOP

    def observe_action(self, action) -> None:
        self.thrust = int(action)


class LanderPlugin(IndicatorPlugin):
    name = "lander"
    description = "Lunar Lander with a tilt indicator: keep the lander level as it descends"
    env_id = "ase/TiltLander-v0"
    env_entry_point = "domains.lander.env:TiltLanderEnv"
    controls = Controls(
        keys={"ArrowLeft": LEFT, "ArrowRight": RIGHT},
        legend={"← (hold)": "left thruster: turns the lander counter-clockwise", "→ (hold)": "right thruster: turns the lander clockwise"},
        realtime=True,
        rate_hz=15,
        idle_action=NOOP,
    )
    Options = LanderOptions
    indicator = TILT  # the kind gives the conditions, the user-model family's fit and the belief view
    family = "domains.lander.user_model:LanderFamily"
    condition_set = ("unassisted", "ase")
    default_user = "half"
    analysis = AnalysisSpec(
        measures=("tilt_mean", "tilt_at_80", "landed", "steps"),
        labels={
            "tilt_mean": "mean |tilt| while airborne (rad)",
            "tilt_at_80": "|tilt| at step 80 (rad)",
            "landed": "landed",
            "steps": "episode length (steps)",
        },
        curves={"tilt": "|tilt| (rad)"},
        last_block=True,  # ASE trains in one block and is evaluated in the next
        paper=(PaperResult("tilt_mean", ("unassisted", "ase"), 6.30, (1, 11), "Lunar Lander, 12 people", participants=12),),
    )

    def make_env(self, options: LanderOptions):
        from domains.lander.env import TiltLanderEnv

        return TiltLanderEnv(max_steps=options.max_steps)

    def run_batch(self, jobs):
        """The domain's own simulated users, stepped together (`domains.lander.batch`)."""
        from domains.lander import batch

        return batch.run_batch(jobs, self.make_env, self.measures) if batch.supports(jobs) else None

    def reset_options(self, options: LanderOptions, practice: bool) -> dict | None:
        """Practice episodes draw the body in full colour (the env renders it so too)."""
        return {"practice": True} if practice else None

    def simulated_users(self):
        from domains.lander.users import SIMULATED_USERS

        return SIMULATED_USERS

    def make_screen(self, options: LanderOptions, practice: bool) -> Screen:
        return LanderScreen(options, practice)

    def measures(self, info: dict, action: Any, next_info: dict) -> dict:
        """The true angle and tilt of the frame the action answered, airborne or not; how the episode ended."""
        angle = float(info["angle"])
        m = {"angle": angle, "tilt": abs(angle), "airborne": bool(info["airborne"])}
        for k in OUTCOMES:
            if k in next_info:
                m[k] = bool(next_info[k])
        return m

    def episode_measures(self, steps: list[dict]) -> dict[str, float]:
        """Mean |tilt| while airborne, |tilt| at step 80 (at touchdown if it came earlier), landed, length."""
        if not steps:
            return {"tilt_mean": math.nan, "tilt_at_80": math.nan, "landed": math.nan, "steps": 0.0}
        tilts = [m["tilt"] for m in steps if m["airborne"]]
        return {
            "tilt_mean": float(sum(tilts) / len(tilts)) if tilts else math.nan,
            "tilt_at_80": float(steps[min(TILT_STEP, len(steps) - 1)]["tilt"]),
            "landed": float(bool(steps[-1].get("landed", False))),
            "steps": float(len(steps)),
        }


# -- ase-study simulate lander -----------------------------------------------------------
class SimulationFlags(DomainOptions):
    train_episodes: int = Field(5, ge=0, description="ASE training episodes between the two evaluations, refit after each (0: none)")


def _configure(data: dict, values: SimulateValues) -> None:
    """--episodes sets the unassisted and assisted blocks (paired starts), --train-episodes
    the training block (dropped at 0, and from the assisted block's data)."""
    train = values.flags.train_episodes
    for block in data["blocks"]:
        if block["name"] == "training":
            block["episodes"] = train
    data["blocks"] = [b for b in data["blocks"] if b["name"] != "training" or train]
    kept = {b["name"] for b in data["blocks"]}
    for block in data["blocks"]:
        if "retrain" in block:
            block["retrain"]["data_blocks"] = [d for d in block["retrain"]["data_blocks"] if d in kept]


def _extra_report(analysis, report: dict) -> dict:
    """How ASE exaggerates the shown tilt near level, the angle it shows when level, every fit."""
    from domains.lander.user_model import exaggeration_ratio

    evaluation = analysis.episodes("ase", analysis.last_block("ase")) if "ase" in report["conditions"] else []
    true, shown = [], []
    for ep in evaluation:
        true += [s["angle"] for s in ep.steps()]
        shown += [float(x) for x in ep.shown()]
    # the model the assisted episodes were shown with (None: no fit came before, b_init)
    model = analysis.load_user_model(evaluation[-1].model_version_id if evaluation else None)
    return {
        "exaggeration": exaggeration_ratio(true, shown, LEVEL_RANGE) if true else math.nan,
        "shown_at_level": float(model.inverse(0.0)),
        "tilt_mean_paired_p": (report["comparisons"].get("ase_vs_unassisted") or {}).get("p"),
        "theta_history": [[float(t) for t in v["params"]["theta"]] for v in analysis.model_versions() if v.get("trained_on")],
    }


LanderPlugin.simulation = Simulation(
    protocol="lander_sim",
    episodes=10,
    Flags=SimulationFlags,
    configure=_configure,
    summary=SUMMARY,
    fitted=("theta",),
    paired=(Paired("tilt_mean", "ase", "unassisted"),),
    extra_report=_extra_report,
)
PLUGIN = LanderPlugin()
