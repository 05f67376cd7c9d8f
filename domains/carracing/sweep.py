"""``ase-study sweep carracing``: paper Q5, the simulation over observation delays.

Each point (delay, seed) is one independent, seeded ``simulate carracing`` run through the
same pipeline (protocol, runner, store, analysis), run by `sessions.sweep` (in parallel
with ``--workers``); since each depends only on its own arguments the results are the
same for any worker count. Per delay and condition the figures pool every episode of
every seed: the mean and its standard error. ``--plot`` draws return and state error
against the delay.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from domains.carracing.plugin import CONDITIONS, add_model_arguments

MEASURES = ("return", "state_error", "offroad")


def _delays(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated whole numbers, got {text!r}") from None
    if not values or any(v < 0 for v in values) or len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"expected distinct delays >= 0, got {text!r}")
    return values


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {value}")
    return value


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--delays", type=_delays, default=[0, 2, 5, 10, 15, 20], help="delays to run (default 0,2,5,10,15,20)")
    p.add_argument("--episodes", type=_positive, default=4, help="episodes per condition, seed and delay (default 4)")
    p.add_argument("--seed", type=int, default=0, help="the first seed (default 0)")
    p.add_argument("--seeds", type=_positive, default=5, help="seeds SEED, SEED+1, ... (default 5)")
    p.add_argument("--max-steps", type=_positive, default=None, help="steps per episode (default: the simulation protocol's)")
    p.add_argument("--conditions", default=None, help=f"comma-separated conditions (default all: {','.join(CONDITIONS)})")
    p.add_argument("--plot", default=None, help="write a PNG of return and state error against the delay here")
    add_model_arguments(p)


def point_argv(delay: int, seed: int, args: argparse.Namespace) -> list[str]:
    argv = ["--delay", str(delay), "--seed", str(seed), "--episodes", str(args.episodes)]
    for flag, value in (("--max-steps", args.max_steps), ("--conditions", args.conditions), ("--preset", args.preset),
                        ("--cache-dir", args.cache_dir), ("--weights", args.weights)):
        if value is not None:
            argv += [flag, str(value)]
    return argv


def aggregate(delays: list[int], seeds: list[int], points: list[dict]) -> dict:
    """Per condition and delay: the mean and standard error over all episodes of all seeds."""
    by_delay = {d: [p for p in points if p["delay"] == d] for d in delays}
    conditions = [c for c in CONDITIONS if any(c in p["per_episode"] for p in points)]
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


def points(args: argparse.Namespace) -> list[list[str]]:
    """Every (delay, seed) point's ``simulate carracing`` arguments, delays outermost."""
    return [point_argv(d, s, args) for d in args.delays for s in _seeds(args)]


def _seeds(args: argparse.Namespace) -> list[int]:
    return [args.seed + k for k in range(args.seeds)]


def prepare(args: argparse.Namespace) -> None:
    """Check the flags, and train (or load) the world model once, before any point needs it."""
    if args.plot and not str(args.plot).lower().endswith(".png"):
        raise ValueError(f"--plot: expected a .png file name, got {args.plot!r}")
    if args.weights and not Path(args.weights).expanduser().is_file():
        raise ValueError(f"--weights: no weights file {args.weights}")
    if args.weights is None:
        from domains.carracing.networks import world_model_for

        world_model_for(args.preset or "default", args.cache_dir)


def result_of(args: argparse.Namespace, reports: list[dict]) -> dict:
    """The points' reports (in `points` order) as the sweep's result, and ``--plot``."""
    result = aggregate(args.delays, _seeds(args), reports)
    result["episodes_per_seed"] = args.episodes
    if args.plot:
        plot(result, args.plot)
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
            cells = [("-" if v is None else f"{v:.{digits}f}" + ("" if s is None else f" ± {s:.{digits}f}"))
                     for v, s in zip(row[m], row[f"{m}_se"])]
            lines.append(f"{c:<11} " + " ".join(f"{x:>16}" for x in cells))
    return "\n".join(lines)
