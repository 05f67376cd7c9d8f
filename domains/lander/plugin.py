"""Lunar Lander with a tilt indicator (paper section 4.2.2, Q2: a perception bias ASE must learn): the domain's plugin.

The participant keeps the lander level with the side thrusters (held arrow keys, real
time at 15 steps/s) reading its tilt off a red indicator; the body itself is drawn dimmed.
The shown observation is the indicator's angle (a float). ASE learns how the participant
perceives that angle (`domains.lander.user_model`) and shows the angle they perceive as the
true one. There is no end-of-episode task question: the task is always "keep it level".

Light on purpose: Box2D, torch and PIL load only inside the methods.
"""

from __future__ import annotations

import argparse
import math
from typing import Any, ClassVar

from pydantic import Field

from domains.base import AnalysisSpec, Controls, DomainOptions, PaperResult, Screen, Simulation
from domains.kinds.indicator import IndicatorPlugin, PerceptionFitOptions
from domains.lander.actions import LEFT, NOOP, RIGHT
from domains.lander.indicator import TILT

TILT_STEP = 80  # the paper plots tilt at step 80, where assistance shows
OUTCOMES = ("landed", "crashed", "touchdown", "out_of_bounds")
REPORTED = ("unassisted", "ase")
SUMMARY = ("tilt_mean", "tilt_at_80", "landed")
LEVEL_RANGE = 0.2  # rad: the exaggeration is the shown/true slope for |true| below this


class LanderOptions(DomainOptions):
    scale: float = Field(1.0, gt=0, le=4, description="the participant's frame size, relative to gym's 600x400 viewport (plus sky)")
    absent_means: ClassVar[dict] = {"dead_zone": 0.0}  # episodes stored before the option had none
    dead_zone: float = Field(0.1, ge=0, le=1, description="rad: the indicator drawn shrunk toward level by this much (0.1 as in the original study; simulated users see it too)")
    max_steps: int = Field(150, ge=1, strict=True, description="steps before an episode is cut off (10 s at 15 steps/s)")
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

        return render_screen(self.env, float(shown), practice=self.practice, scale=self.scale, dead_zone=self.dead_zone,
                             thrust=self.thrust)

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
        legend={"← (hold)": "left thruster: turns the lander counter-clockwise",
                "→ (hold)": "right thruster: turns the lander clockwise"},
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
        labels={"tilt_mean": "mean |tilt| while airborne (rad)", "tilt_at_80": "|tilt| at step 80 (rad)",
                "landed": "landed", "steps": "episode length (steps)"},
        curves={"tilt": "|tilt| (rad)"},
        last_block=True,  # ASE trains in one block and is evaluated in the next
        paper=(PaperResult("tilt_mean", ("unassisted", "ase"), 6.30, (1, 11), "Lunar Lander, 12 people", participants=12),),
    )

    def make_env(self, options: LanderOptions):
        from domains.lander.env import TiltLanderEnv

        return TiltLanderEnv(max_steps=options.max_steps)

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
def _add_arguments(p: argparse.ArgumentParser) -> None:
    from domains.lander.users import USERS  # light (numpy, pydantic)

    p.add_argument("--episodes", type=int, default=10, help="unassisted and ASE evaluation episodes each (default 10, as in the study)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--user", choices=USERS, default="half",
                   help="simulated user: inside ASE's family, half (the original's), offset or unbiased; outside it, late "
                        "(fires late), deadzone (a perceptual dead zone) or noisy (lapses that hold a key); default half")
    p.add_argument("--dead-zone", type=float, default=None,
                   help="rad: the display's indicator dead zone, which simulated users see too (default 0.1, the original's; "
                        "0 keeps half/offset/unbiased inside ASE's model family)")
    p.add_argument("--train-episodes", type=int, default=5, help="ASE training episodes, refit after each (default 5)")
    p.add_argument("--user-noise-sd", type=float, default=None, help="rad: the simulated user's perception noise per step (default 0.02)")
    p.add_argument("--user-lapse", type=float, default=None, help="probability of a random key press each step (default 0.02)")
    p.add_argument("--user-offset", type=float, default=None, help="rad: the offset user's constant error (default 0.1)")


def _configure(data: dict, args: argparse.Namespace) -> dict:
    """--episodes sets the unassisted and assisted blocks (paired starts), --train-episodes
    the training block (dropped at 0, and from the assisted block's data), --user and
    --user-* the simulated user and its options (validated with the protocol)."""
    if args.episodes < 1:
        raise ValueError("--episodes must be at least 1")
    if args.train_episodes < 0:
        raise ValueError("--train-episodes must be at least 0")
    data["seed"] = args.seed
    if args.user_offset is not None and args.user != "offset":
        raise ValueError("--user-offset is for --user offset")
    user_options = {k: v for k, v in (("noise_sd", args.user_noise_sd), ("lapse", args.user_lapse), ("offset", args.user_offset)) if v is not None}
    data["simulated_user"] = {"name": args.user, "options": user_options}
    if args.dead_zone is not None:
        data["options"] = {**dict(data.get("options") or {}), "dead_zone": args.dead_zone}
    blocks = []
    for block in data["blocks"]:
        name = block["name"]
        if name == "training":
            if args.train_episodes == 0:
                continue
            block["episodes"] = args.train_episodes
        elif name in ("unassisted", "assisted"):
            block["episodes"] = args.episodes
        blocks.append(block)
    kept = {b["name"] for b in blocks}
    for block in blocks:
        if "retrain" in block:
            block["retrain"]["data_blocks"] = [d for d in block["retrain"]["data_blocks"] if d in kept]
    data["blocks"] = blocks
    return data


def _report(analysis) -> dict:
    from domains.lander.user_model import exaggeration_ratio

    # each condition's evaluation is its last block (ASE also ran in the training block)
    blocks = {c: analysis.last_block(c) for c in REPORTED if analysis.episodes(c)}
    conds = analysis.condition_table(SUMMARY, list(blocks), blocks)
    p = math.nan
    if "unassisted" in blocks and "ase" in blocks:  # paired over episodes with the same starts
        p = analysis.paired("tilt_mean", "ase", "unassisted", blocks["ase"], blocks["unassisted"])["p"]
    evaluation = analysis.episodes("ase", blocks.get("ase")) if "ase" in blocks else []
    true, shown = [], []
    for ep in evaluation:
        true += [s["angle"] for s in ep.steps()]
        shown += [float(x) for x in ep.shown()]
    ratio = exaggeration_ratio(true, shown, LEVEL_RANGE) if true else math.nan
    # the model the assisted episodes were shown with (None: no fit came before, b_init)
    model = analysis.load_user_model(evaluation[-1].model_version_id if evaluation else None)
    fitted = [v for v in analysis.model_versions() if v.get("trained_on")]
    params = analysis.final_params()
    return {
        "user": analysis.simulated_user,
        "conditions": conds,
        "theta_hat": None if params is None else [float(t) for t in params["theta"]],
        "exaggeration": ratio,
        "shown_at_level": float(model.inverse(0.0)),
        "tilt_mean_paired_p": p,
        "theta_history": [[float(t) for t in v["params"]["theta"]] for v in fitted],
    }


def _format(result: dict) -> str:
    lines = [f"simulated user: {result['user']}",
             f"{'condition':<12} {'mean |tilt| airborne':>22} {'|tilt| at step 80':>20} {'landed':>14}"]

    def cell(r, k, digits):
        if r[k] is None:
            return "-"
        se = r[k + "_se"]
        return f"{r[k]:.{digits}f} ± {se:.{digits}f}" if se is not None else f"{r[k]:.{digits}f}"

    for cond, r in result["conditions"].items():
        cells = [cell(r, "tilt_mean", 4), cell(r, "tilt_at_80", 4), cell(r, "landed", 2)]
        lines.append(f"{cond:<12} {cells[0]:>22} {cells[1]:>20} {cells[2]:>14}")
    if result["theta_hat"] is not None:
        t0, t1 = result["theta_hat"]
        lines.append(f"theta_hat = [{t0:.4f}, {t1:.4f}]  (a user who perceives what is shown: [0, {2 / math.pi:.4f}])")
    else:
        lines.append("theta_hat: no fit (ASE kept b_init, a user who perceives what is shown)")
    ratio, p = result["exaggeration"], result["tilt_mean_paired_p"]
    lines.append(f"exaggeration (shown / true, |true| < {LEVEL_RANGE} rad) = {ratio:.3f}" if ratio is not None
                 else f"exaggeration: no true angle under {LEVEL_RANGE} rad")
    lines.append(f"ASE shows {result['shown_at_level']:+.4f} rad when the lander is level")
    if p is not None:
        lines.append(f"paired t-test on mean tilt over episodes, ASE vs unassisted: p = {p:.3g}")
    return "\n".join(lines)


LanderPlugin.simulation = Simulation(
    protocol="lander_sim", add_arguments=_add_arguments, configure=_configure, report=_report, format=_format
)
PLUGIN = LanderPlugin()
