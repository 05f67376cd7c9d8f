"""Car Racing with observation delay (paper section 4.1.2 and Q5): the domain's plugin.

The participant steers a car along gym's CarRacing-v3 track (held arrow keys, real time at
20 steps/s, the gas pulsed for them) while the picture is delayed: ``delay`` live steps
alternate with ``delay`` steps that repeat the last live frame. ASE shows, during a delay,
the VAE decoding of the world model's prediction of the current frame (`conditions`). The
world model (VAE + MDN-RNN) and the simulated driver are trained here on the CPU
(``ase-study train carracing``; the study server trains on first use, with progress).

Options (`CarRacingOptions`): ``delay`` (0: none; 5 in the study), ``max_steps`` (1,000 for
people), ``preset`` (tiny | default world model; tiny for tests), ``cache_dir``,
``weights`` (a weights file instead of the cache), ``scale`` (the frame's enlargement).

``ase-study simulate carracing`` runs protocols/carracing_sim.yaml: unassisted, ASE,
random and oracle on the same tracks with the simulated driver; ``ase-study sweep
carracing`` runs it over delays and seeds (paper Q5, `domains.carracing.sweep`).

Light on purpose: Box2D and torch load only inside the methods.
"""

from __future__ import annotations

import argparse
import hashlib
import math
from typing import Any, Literal

import numpy as np
from pydantic import Field

from domains.base import AnalysisSpec, Controls, DomainOptions, ObservationCodec, Screen, Simulation, SweepCommand, TrainCommand
from domains.kinds.latent import LatentPlugin
from domains.carracing.actions import LEFT, NOOP, RIGHT

CONDITIONS = ("unassisted", "ase", "random", "oracle")
SUMMARY = ("return", "offroad", "state_error")


class CarRacingOptions(DomainOptions):
    delay: int = Field(5, ge=0, le=200, strict=True, description="steps per live and per delayed phase (0: no delay)")
    max_steps: int = Field(1000, ge=1, strict=True, description="steps before an episode is cut off (50 s at 20 steps/s)")
    preset: Literal["tiny", "default"] = Field("default", description="the world model's training preset (tiny: for tests)")
    cache_dir: str | None = Field(None, description="where the trained world model is cached (default: the user cache folder, or $ASE_STUDY_CACHE, /carracing)")
    weights: str | None = Field(None, description="a weights file (`ase-study train carracing` writes one) instead of the cache")
    scale: int = Field(6, ge=1, le=10, strict=True, description="the 96x96 frame enlarged this many times on screen")


def frame_digest(frame) -> str:
    return hashlib.sha256(np.ascontiguousarray(frame, dtype=np.uint8).tobytes()).hexdigest()[:16]


class CarCodec(ObservationCodec):
    """What is stored of a shown observation: never pixels.

    A frame of the env is stored as the step it was rendered at, its delay flag and a
    digest of its pixels (replay re-renders it and compares all three); a synthesized one
    as its latent (float32 values, exact through JSON) and flag: the screen decodes it
    again with the same world model.
    """

    def encode(self, obs: Any) -> Any:
        if isinstance(obs, (list, tuple)):  # an episode's observations
            return [self.encode(o) for o in obs]
        if "z" in obs:
            return {"z": [float(v) for v in np.asarray(obs["z"], dtype=np.float32)], "delayed": int(obs["delayed"])}
        if "frame" in obs:
            return {"frame_t": int(np.asarray(obs["frame_t"]).reshape(-1)[0]), "delayed": int(obs["delayed"]), "sha": frame_digest(obs["frame"])}
        return {k: obs[k] for k in sorted(obs)}  # already compact (decoded from the store)

    def describe(self, stored: Any) -> str | None:
        if "z" in stored:
            return "synthesized frame"
        return f"frame of step {stored['frame_t']}" + (" (delayed)" if stored["delayed"] else "")


class CarRacingPlugin(LatentPlugin):
    name = "carracing"
    description = "Car Racing with observation delay: keep the car on the road"
    env_id = "ase/CarRacingDelay-v0"
    env_entry_point = "domains.carracing.env:make_delay_env"
    controls = Controls(
        keys={"ArrowLeft": LEFT, "ArrowRight": RIGHT},
        legend={"← (hold)": "steer left", "→ (hold)": "steer right"},
        realtime=True,
        rate_hz=20,
        idle_action=NOOP,
    )
    Options = CarRacingOptions
    default_user = "driver"
    codec = CarCodec()
    analysis = AnalysisSpec(
        measures=("return", "offroad", "centre_distance", "state_error", "steps"),
        labels={"return": "return", "offroad": "fraction of steps off the road",
                "centre_distance": "mean distance to the track centre", "state_error": "driver's RNN state error (simulated)",
                "steps": "episode length (steps)"},
        curves={"centre_distance": "distance to the track centre"},
    )

    def make_env(self, options: CarRacingOptions):
        from domains.carracing.env import make_delay_env

        return make_delay_env(options.delay, options.max_steps)

    def conditions(self):
        from domains.carracing.conditions import CONDITIONS as conditions

        return conditions

    @property
    def user_model(self):
        from domains.carracing.user_model import CarRacingFamily

        return CarRacingFamily()

    def decode_belief(self, options: CarRacingOptions, belief):
        """The VAE's decoding of a world-model latent (64x64)."""
        if belief.space != "world_model":
            return None
        from domains.carracing.networks import world_model_of

        return np.clip(world_model_of(options).decode(belief.mean), 0.0, 1.0).transpose(1, 2, 0)

    def shown_picture(self, options: CarRacingOptions, seen):
        from domains.carracing.render import CarRacingScreen

        return None if seen is None else CarRacingScreen(options, False).small_frame(seen)

    def simulated_users(self):
        from domains.carracing.users import SIMULATED_USERS

        return SIMULATED_USERS

    def make_screen(self, options: CarRacingOptions, practice: bool) -> Screen:
        from domains.carracing.render import CarRacingScreen

        return CarRacingScreen(options, practice)

    def measures(self, info: dict, action: Any, next_info: dict) -> dict:
        """The step's reward (gym's: +1000/N per new tile, -0.1 a step), whether the car is off
        the road and its distance to the track centre after the action."""
        return {"reward": float(next_info["reward"]), "offroad": bool(next_info["offroad"]),
                "centre_distance": float(next_info["centre_distance"])}

    def episode_measures(self, steps: list[dict]) -> dict[str, float]:
        """Return (summed reward), the fraction of steps off the road, the mean distance to the
        centre, a simulated driver's mean RNN state error (nan for a person), the length."""
        if not steps:
            return {k: math.nan for k in ("return", "offroad", "centre_distance", "state_error")} | {"steps": 0.0}
        errors = [float(m["state_error"]) for m in steps if "state_error" in m]
        return {
            "return": float(sum(float(m["reward"]) for m in steps)),
            "offroad": float(np.mean([bool(m["offroad"]) for m in steps])),
            "centre_distance": float(np.mean([float(m["centre_distance"]) for m in steps])),
            "state_error": float(np.mean(errors)) if errors else math.nan,
            "steps": float(len(steps)),
        }

    def prepare(self, options: CarRacingOptions, progress=None) -> None:
        """Load the world model (training and caching it on first use: minutes on a CPU)."""
        from domains.carracing.networks import world_model_for

        world_model_for(options.preset, options.cache_dir, options.weights, progress=progress)


# -- ase-study simulate carracing -----------------------------------------------------------
def add_model_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", choices=("tiny", "default"), default=None, help="the world model's preset (default: default)")
    p.add_argument("--cache-dir", default=None, help="where the world model is cached (default: the user cache folder, or $ASE_STUDY_CACHE, /carracing)")
    p.add_argument("--weights", default=None, help="a weights file instead of the cache (written by `train carracing`)")


def _add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=int, default=4, help="episodes per condition, on the same tracks (default 4)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--delay", type=int, default=5, help="steps per live and per delayed phase (default 5, as in the study)")
    p.add_argument("--max-steps", type=int, default=None, help="steps per episode (default 400, the protocol's)")
    p.add_argument("--conditions", default=None,
                   help=f"comma-separated conditions to run (default all: {','.join(CONDITIONS)})")
    add_model_arguments(p)


def _configure(data: dict, args: argparse.Namespace) -> dict:
    from pathlib import Path

    if args.episodes < 1:
        raise ValueError("--episodes must be at least 1")
    if args.delay < 0:
        raise ValueError("--delay must not be negative")
    if args.max_steps is not None and args.max_steps < 1:
        raise ValueError("--max-steps must be at least 1")
    if args.weights and not Path(args.weights).expanduser().is_file():
        raise ValueError(f"--weights: no weights file {args.weights}")
    wanted = CONDITIONS if args.conditions is None else tuple(c.strip() for c in args.conditions.split(",") if c.strip())
    unknown = [c for c in wanted if c not in CONDITIONS]
    if unknown or not wanted:
        raise ValueError(f"--conditions: expected names from {', '.join(CONDITIONS)}, got {args.conditions!r}")
    data["seed"] = args.seed
    options = dict(data.get("options") or {})
    options["delay"] = args.delay
    for key in ("max_steps", "preset", "cache_dir", "weights"):
        if getattr(args, key) is not None:
            options[key] = getattr(args, key)
    data["options"] = options
    blocks = [b for b in data["blocks"] if b["conditions"][0] in wanted]
    for b in blocks:
        b["episodes"] = args.episodes
    data["blocks"] = blocks
    return data


def _report(analysis) -> dict:
    conds = [c for c in CONDITIONS if analysis.episodes(c)]
    table = analysis.condition_table(SUMMARY, conds)
    per_episode = {c: {m: [float(e.measures[m]) for e in analysis.episodes(c)] for m in SUMMARY} for c in conds}
    comparisons = {f"ase_vs_{b}": {m: analysis.paired(m, "ase", b) for m in ("return", "state_error")}
                   for b in ("unassisted", "random") if "ase" in conds and b in conds}
    return {"delay": int(analysis.protocol_options.get("delay", 0)), "seed": int(analysis.study["seed"]),
            "episodes": table[conds[0]]["n"] if conds else 0, "conditions": table, "comparisons": comparisons,
            "per_episode": per_episode}


def _format(result: dict) -> str:
    lines = [f"Car Racing, delay {result['delay']}, {result['episodes']} episodes per condition, seed {result['seed']}",
             f"{'condition':<11} {'return':>18} {'off road':>16} {'state error':>16}"]

    def cell(r, k, digits):
        if r.get(k) is None:
            return "-"
        se = r.get(k + "_se")
        return f"{r[k]:.{digits}f}" + (f" ± {se:.{digits}f}" if se is not None else "")

    for c, r in result["conditions"].items():
        lines.append(f"{c:<11} {cell(r, 'return', 1):>18} {cell(r, 'offroad', 3):>16} {cell(r, 'state_error', 3):>16}")
    for name, by in result["comparisons"].items():
        d = by["return"]
        if d.get("t") is not None:
            lines.append(f"{name}: return {d['diff']:+.1f} ± {d['se']:.1f} (paired t = {d['t']:.2f}, p = {d['p']:.2g})")
    return "\n".join(lines)


# -- ase-study train carracing ----------------------------------------------------------------
def _add_train_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", choices=("tiny", "default"), default="default",
                   help="default: the study's world model; tiny: a small one for tests (default: default)")
    p.add_argument("--cache-dir", default=None, help="where the world model is cached (default: the user cache folder, or $ASE_STUDY_CACHE, /carracing)")
    p.add_argument("--force", action="store_true", help="train again even when a cached world model exists")


def _train(args: argparse.Namespace) -> dict:
    import time

    from domains.carracing.networks import TrainConfig, load_or_train

    t0 = time.perf_counter()
    model = load_or_train(TrainConfig.preset(args.preset), args.cache_dir, retrain=args.force)
    return {"weights": str(model.path), "preset": args.preset, "from_cache": model.from_cache,
            "seconds": round(time.perf_counter() - t0, 2), **model.metrics}


CarRacingPlugin.simulation = Simulation(
    protocol="carracing_sim", add_arguments=_add_arguments, configure=_configure, report=_report, format=_format
)
CarRacingPlugin.train_command = TrainCommand(add_arguments=_add_train_arguments, run=_train)


# -- ase-study sweep carracing (paper Q5; `domains.carracing.sweep`) -------------------------
def _sweep_part(name: str):
    """A function of `domains.carracing.sweep`, imported when called (the module is light,
    but the plugin stays lighter)."""

    def call(*args):
        from domains.carracing import sweep

        return getattr(sweep, name)(*args)

    return call


CarRacingPlugin.sweep_command = SweepCommand(add_arguments=_sweep_part("add_sweep_arguments"), points=_sweep_part("points"),
                                             aggregate=_sweep_part("result_of"), format=_sweep_part("format_sweep"),
                                             prepare=_sweep_part("prepare"))
PLUGIN = CarRacingPlugin()
