"""The report's figures (matplotlib, PNG and SVG), drawn as the paper draws them: one bar per
condition with standard-error bars and each participant's means joined across conditions;
per-step curves with standard-error bands; Likert means per item. `sessions.run.power` draws
its power curve in the same style (`pyplot`).
"""

from __future__ import annotations

import base64
import io
import math
from pathlib import Path
from typing import Any

COLORS = {"unassisted": "#7f7f7f", "random": "#bcbd22", "naive_ase": "#ff7f0e", "ase": "#1f77b4", "oracle": "#2ca02c"}


def pyplot():
    """matplotlib's pyplot without a display (Agg), in the report's style."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.spines.top": False, "axes.spines.right": False, "svg.fonttype": "none"})
    return plt


def color(condition: str, k: int) -> str:
    return COLORS.get(condition, f"C{k % 10}")


def _save(fig, out: Path, name: str) -> dict[str, str]:
    """PNG and SVG files; returns their names and the PNG as base64 for the page."""
    png, svg = out / f"{name}.png", out / f"{name}.svg"
    fig.savefig(png, dpi=130, bbox_inches="tight")
    fig.savefig(svg, bbox_inches="tight")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    pyplot().close(fig)
    return {"png": png.name, "svg": svg.name, "b64": base64.b64encode(buf.getvalue()).decode("ascii")}


def measure_figure(name: str, m: dict, conditions: list[str], out: Path) -> dict[str, str]:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(conditions), 3.2))
    xs = range(len(conditions))
    means = [m["means"].get(c) for c in conditions]
    ses = [m["se"].get(c) or 0.0 for c in conditions]
    ax.bar(
        xs,
        [v if v is not None else 0.0 for v in means],
        yerr=ses,
        capsize=4,
        color=[color(c, k) for k, c in enumerate(conditions)],
        alpha=0.85,
    )
    for row in m["per_participant"].values():  # each participant's means, joined
        pts = [(k, row[c]) for k, c in enumerate(conditions) if row.get(c) is not None]
        if len(pts) > 1:
            ax.plot(*zip(*pts), color="black", alpha=0.25, lw=0.8, marker="o", ms=2.5)
    ax.set_xticks(list(xs), [c.replace("_", " ") for c in conditions])
    ax.set_ylabel(m["label"])
    a = m.get("anova")
    if a and a.get("F") is not None:
        ax.set_title(f"F({a['df'][0]}, {a['df'][1]}) = {a['F']:.2f}, p {p_text(a['p'])}", fontsize=9)
    return _save(fig, out, f"measure_{name}")


def curve_figure(name: str, label: str, curve: dict, out: Path) -> dict[str, str]:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 3.2))
    for k, (c, d) in enumerate(curve.items()):
        mean = [math.nan if v is None else v for v in d["mean"]]
        se = [0.0 if v is None else v for v in d["se"]]
        t = range(1, len(mean) + 1)
        ax.plot(t, mean, color=color(c, k), label=c.replace("_", " "))
        ax.fill_between(t, [a - b for a, b in zip(mean, se)], [a + b for a, b in zip(mean, se)], color=color(c, k), alpha=0.2)
    ax.set_xlabel("step")
    ax.set_ylabel(label)
    ax.legend(frameon=False)
    return _save(fig, out, f"curve_{name}")


def likert_figure(likert: dict, conditions: list[str], out: Path) -> dict[str, str]:
    plt = pyplot()
    items = list(likert)
    fig, ax = plt.subplots(figsize=(7.5, 0.5 + 0.55 * len(items) * max(1, len(conditions)) / 2))
    height = 0.8 / max(1, len(conditions))
    for k, c in enumerate(conditions):
        ys = [i + k * height for i in range(len(items))]
        ax.barh(
            ys,
            [likert[it]["means"].get(c) or 0 for it in items],
            height=height,
            xerr=[likert[it]["se"].get(c) or 0 for it in items],
            color=color(c, k),
            label=c.replace("_", " "),
            capsize=2,
        )
    ax.set_yticks([i + 0.4 - height / 2 for i in range(len(items))], [_short(it) for it in items])
    ax.invert_yaxis()
    ax.set_xlim(1, 7)
    ax.set_xlabel("mean answer (1 = strongly disagree, 7 = strongly agree)")
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    return _save(fig, out, "likert")


def _short(text: str, n: int = 48) -> str:
    return text if len(text) <= n else text[: n - 1] + "…"


def p_text(p: Any) -> str:
    """``= 0.012`` or ``< .001`` (written after "p")."""
    if p is None:
        return "= –"
    return "< .001" if p < 0.001 else f"= {p:.3f}"
