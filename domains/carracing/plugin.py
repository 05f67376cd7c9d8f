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

import hashlib
import math
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator

from domains.base import (
    AnalysisSpec,
    Controls,
    DomainOptions,
    ObservationCodec,
    Paired,
    Screen,
    SimulateValues,
    Simulation,
    SweepCommand,
    TrainCommand,
)
from domains.carracing import sweep
from domains.carracing.actions import LEFT, NOOP, RIGHT
from domains.kinds.latent import LatentPlugin

CONDITIONS = ("unassisted", "ase", "random", "oracle")
SUMMARY = ("return", "offroad", "state_error")


class CarRacingOptions(DomainOptions):
    delay: int = Field(5, ge=0, le=200, strict=True, description="steps per live and per delayed phase (0: no delay)")
    max_steps: int = Field(1000, ge=1, le=100_000, strict=True, description="steps before an episode is cut off (50 s at 20 steps/s)")
    preset: Literal["tiny", "default"] = Field("default", description="the world model's training preset (tiny: for tests)")
    cache_dir: str | None = Field(
        None, description="where the trained world model is cached (default: the user cache folder, or $ASE_STUDY_CACHE, /carracing)"
    )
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
            return {
                "frame_t": int(np.asarray(obs["frame_t"]).reshape(-1)[0]),
                "delayed": int(obs["delayed"]),
                "sha": frame_digest(obs["frame"]),
            }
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
        labels={
            "return": "return",
            "offroad": "fraction of steps off the road",
            "centre_distance": "mean distance to the track centre",
            "state_error": "driver's RNN state error (simulated)",
            "steps": "episode length (steps)",
        },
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
        return {
            "reward": float(next_info["reward"]),
            "offroad": bool(next_info["offroad"]),
            "centre_distance": float(next_info["centre_distance"]),
        }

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
class SimulationFlags(DomainOptions):
    conditions: list[str] | None = Field(None, description=f"comma-separated conditions to run (default all: {','.join(CONDITIONS)})")

    @field_validator("conditions")
    @classmethod
    def _known(cls, wanted: list[str] | None) -> list[str] | None:
        if wanted is not None and (not wanted or any(c not in CONDITIONS for c in wanted)):
            raise ValueError(f"expected names from {', '.join(CONDITIONS)}, got {','.join(wanted)!r}")
        return wanted


def _configure(data: dict, values: SimulateValues) -> None:
    """--conditions keeps their blocks (one condition each, on the same tracks)."""
    from pathlib import Path

    weights = data["options"].get("weights")
    if weights and not Path(weights).expanduser().is_file():
        raise ValueError(f"--weights: no weights file {weights}")
    wanted = values.flags.conditions or CONDITIONS
    data["blocks"] = [b for b in data["blocks"] if b["conditions"][0] in wanted]


def _extra_report(analysis, report: dict) -> dict:
    """The delay, and every episode's measures (a sweep pools them over seeds)."""
    return {
        "delay": int(analysis.protocol_options.get("delay", 0)),
        "per_episode": {c: {m: [float(e.measures[m]) for e in analysis.episodes(c)] for m in SUMMARY} for c in report["conditions"]},
    }


CarRacingPlugin.simulation = Simulation(
    protocol="carracing_sim",
    episodes=4,
    Flags=SimulationFlags,
    configure=_configure,
    summary=SUMMARY,
    paired=tuple(
        Paired(m, "ase", b, key=None if m == "return" else f"ase_vs_{b}_{m}")
        for m in ("return", "state_error")
        for b in ("unassisted", "random")
    ),
    extra_report=_extra_report,
)


# -- ase-study train carracing ----------------------------------------------------------------
class TrainOptions(DomainOptions):
    preset: Literal["tiny", "default"] = Field("default", description="default: the study's world model; tiny: a small one for tests")
    cache_dir: str | None = Field(
        None, description="where the world model is cached (default: the user cache folder, or $ASE_STUDY_CACHE, /carracing)"
    )
    force: bool = Field(False, description="train again even when a cached world model exists")


def _train(options: TrainOptions) -> dict:
    import time

    from domains.carracing.networks import TrainConfig, load_or_train

    t0 = time.perf_counter()
    model = load_or_train(TrainConfig.preset(options.preset), options.cache_dir, retrain=options.force)
    return {
        "weights": str(model.path),
        "preset": options.preset,
        "from_cache": model.from_cache,
        "seconds": round(time.perf_counter() - t0, 2),
        **model.metrics,
    }


CarRacingPlugin.train_command = TrainCommand(Options=TrainOptions, run=_train)
CarRacingPlugin.sweep_command = SweepCommand(
    Options=sweep.SweepOptions, points=sweep.points, aggregate=sweep.result_of, format=sweep.format_sweep, prepare=sweep.prepare
)  # paper Q5
PLUGIN = CarRacingPlugin()
