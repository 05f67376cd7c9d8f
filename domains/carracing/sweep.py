"""``ase-study sweep carracing``: paper Q5, the simulation over observation delays.

Each point (delay, seed) is one independent, seeded ``simulate carracing`` run through the
same pipeline (protocol, runner, store, analysis), run by `sessions.run.sweep` (in parallel
with ``--workers``); since each depends only on its own arguments the results are the
same for any worker count. Per delay and condition the figures pool every episode of
every seed: the mean and its standard error. ``--plot`` draws return and state error
against the delay.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, field_validator

from domains.base import DomainOptions

MEASURES = ("return", "state_error", "offroad")


class SweepOptions(DomainOptions):
    """The flags of ``ase-study sweep carracing`` (the grid, and what each point passes on)."""

    delays: list[int] = Field([0, 2, 5, 10, 15, 20], description="delays to run")
    episodes: int = Field(4, ge=1, description="episodes per condition, seed and delay")
    seed: int = Field(0, ge=0, description="the first seed")
    seeds: int = Field(5, ge=1, description="seeds SEED, SEED+1, ...")
    max_steps: int | None = Field(None, ge=1, le=100_000, description="steps per episode (default: the simulation protocol's)")
    conditions: list[str] | None = Field(None, description="comma-separated conditions (default all)")
    plot: str | None = Field(None, description="write a PNG of return and state error against the delay here")
    preset: Literal["tiny", "default"] | None = Field(None, description="the world model's preset (default: default)")
    cache_dir: str | None = Field(None, description="where the world model is cached (default .cache/carracing)")
    weights: str | None = Field(None, description="a weights file instead of the cache (written by `train carracing`)")

    @field_validator("delays")
    @classmethod
    def _distinct(cls, delays: list[int]) -> list[int]:
        if not delays or min(delays) < 0 or len(set(delays)) != len(delays):
            raise ValueError(f"expected distinct delays >= 0, got {','.join(map(str, delays))!r}")
        return delays

    @field_validator("plot")
    @classmethod
    def _png(cls, plot: str | None) -> str | None:
        if plot is not None and not plot.lower().endswith(".png"):
            raise ValueError(f"expected a .png file name, got {plot!r}")
        return plot


def point_argv(delay: int, seed: int, options: SweepOptions) -> list[str]:
    argv = ["--delay", str(delay), "--seed", str(seed), "--episodes", str(options.episodes)]
    for flag, value in (
        ("--max-steps", options.max_steps),
        ("--preset", options.preset),
        ("--cache-dir", options.cache_dir),
        ("--weights", options.weights),
    ):
        if value is not None:
            argv += [flag, str(value)]
    if options.conditions is not None:
        argv += ["--conditions", ",".join(options.conditions)]
    return argv


def aggregate(delays: list[int], seeds: list[int], points: list[dict]) -> dict:
    """Per condition and delay: the mean and standard error over all episodes of all seeds."""
    by_delay = {d: [p for p in points if p["delay"] == d] for d in delays}
    conditions = list(dict.fromkeys(c for p in points for c in p["per_episode"]))  # the domain's order
    out: dict = {"delays": delays, "seeds": seeds, "conditions": {}}
    for c in conditions:
        row: dict = {}
        for m in MEASURES:
            means, ses = [], []
            for d in delays:
                v = np.asarray([x for p in by_delay[d] for x in p["per_episode"].get(c, {}).get(m, []) if x is not None], float)
                means.append(float(v.mean()) if v.size else None)
                ses.append(float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else None)
            row[m], row[f"{m}_se"] = means, ses
        row["episodes"] = [sum(len(p["per_episode"].get(c, {}).get("return", [])) for p in by_delay[d]) for d in delays]
        out["conditions"][c] = row
    return out


def points(options: SweepOptions) -> list[list[str]]:
    """Every (delay, seed) point's ``simulate carracing`` arguments, delays outermost."""
    return [point_argv(d, s, options) for d in options.delays for s in _seeds(options)]


def _seeds(options: SweepOptions) -> list[int]:
    return [options.seed + k for k in range(options.seeds)]


def prepare(options: SweepOptions) -> None:
    """Check the weights, and train (or load) the world model once, before any point needs it."""
    if options.weights and not Path(options.weights).expanduser().is_file():
        raise ValueError(f"--weights: no weights file {options.weights}")
    if options.weights is None:
        from domains.carracing.networks import world_model_for

        world_model_for(options.preset or "default", options.cache_dir)


def result_of(options: SweepOptions, reports: list[dict]) -> dict:
    """The points' reports (in `points` order) as the sweep's result, and ``--plot``."""
    result = aggregate(options.delays, _seeds(options), reports)
    result["episodes_per_seed"] = options.episodes
    if options.plot:
        plot(result, options.plot)
    return result


COLOURS = {"unassisted": "#7f7f7f", "ase": "#ff7f0e", "random": "#d62728", "oracle": "#2ca02c"}
LABELS = {"unassisted": "Unassisted", "ase": "ASE", "random": "Random", "oracle": "Oracle (no delay)"}


def plot(result: dict, path: str | Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, m, label in zip(axes, ("return", "state_error"), ("return", "driver's RNN state error")):
        for c, row in result["conditions"].items():
            x = [d for d, v in zip(result["delays"], row[m]) if v is not None]
            y = np.asarray([v for v in row[m] if v is not None], float)
            se = np.asarray([s or 0.0 for v, s in zip(row[m], row[f"{m}_se"]) if v is not None], float)
            ax.plot(x, y, marker="o", color=COLOURS.get(c), label=LABELS.get(c, c))
            ax.fill_between(x, y - se, y + se, color=COLOURS.get(c), alpha=0.2)
        ax.set_xlabel("observation delay d (steps)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    n = sum(result["conditions"][next(iter(result["conditions"]))]["episodes"]) // max(1, len(result["delays"]))
    fig.suptitle(f"Car Racing, Q5: {n} episodes per condition and delay, mean ± standard error")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def format_sweep(result: dict) -> str:
    lines = []
    for m, digits in (("return", 1), ("state_error", 3)):
        lines.append(f"{m} (mean ± SE) by delay:")
        lines.append(f"{'condition':<11} " + " ".join(f"{'d=' + str(d):>16}" for d in result["delays"]))
        for c, row in result["conditions"].items():
            cells = [
                ("-" if v is None else f"{v:.{digits}f}" + ("" if s is None else f" ± {s:.{digits}f}"))
                for v, s in zip(row[m], row[f"{m}_se"])
            ]
            lines.append(f"{c:<11} " + " ".join(f"{x:>16}" for x in cells))
    return "\n".join(lines)
