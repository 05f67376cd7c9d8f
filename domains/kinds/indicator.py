"""The indicator kind: a shown scalar that participants read through a perception bias ASE learns.

The paper's Lunar Lander (section 4.2.2): the screen shows one number (the tilt needle's
angle); the participant perceives ``b_theta(shown)`` (`assistant.perception.LogisticPerception`)
and acts on it with a known policy; ASE fits theta on their actions (Eq. 5) and shows the
inverse of the model at the true value (Eq. 3 with the perceived value as the belief).

A domain declares its `Indicator` (where the true value is in ``info``, its range, the
part of it the belief view draws, how the screen draws it) and derives its plugin from
`IndicatorPlugin`, writing only what is its own: the env, the screen, the measures, the
simulated users, and ``policy()``, the differentiable policy the participant acts with
(perceived value -> action log-probabilities, an ``nn.Module`` whose own parameters are
fitted alongside theta). It gets:

- ``conditions()``: ``unassisted`` (the true value), ``random`` (a uniform value over the
  view), ``naive_ase`` (the inverse of b_init throughout) and ``ase`` (the inverse of the
  newest fitted version); ``condition_set`` picks which the domain offers, in order;
- ``user_model``: `PerceptionFamily`, theta of the logistic perception and the policy's
  parameters, fitted from b_init on all demonstrations (``options.fit``: `PerceptionFitOptions`);
- ``draw_beliefs``: the experimenter's live view, the distribution over the indicator's
  value the assistant predicts the participant perceives, the true and shown values marked.

Light on purpose: torch loads only inside the methods, so a plugin may import this at
module level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, ClassVar

import numpy as np
from pydantic import Field

from domains.base import AssistantContext, Condition, Demo, DomainOptions, DomainPlugin, ModelVersion, Progress, UserModelFamily

CONDITIONS = ("unassisted", "random", "naive_ase", "ase")


@dataclass(frozen=True)
class Indicator:
    """The shown scalar. ``key``: its true value is ``info[key]``; ``low``/``high``: the range
    a value may be shown in (and the perception model's); ``view``: the part the belief view
    draws (None: the whole range); ``drawn(value, options)``: where the screen actually draws
    a shown value (e.g. a dead zone), marked in the view when it differs; ``noise``: the
    spread of perception in the view when the fitted policy has no ``temperature``."""

    key: str
    low: float
    high: float
    label: str = "value"
    unit: str = ""
    view: tuple[float, float] | None = None
    drawn: Callable[[float, Any], float] | None = None
    noise: float | None = None

    def value(self, obs, info: dict) -> float:
        """What the assistant sees: the true value."""
        return float(info[self.key])

    @property
    def shown_range(self) -> tuple[float, float]:
        return self.view or (self.low, self.high)


class PerceptionFitOptions(DomainOptions):
    """Full-batch Adam on Eq. 5 (`assistant.perception.fit_perception_model`). D holds at most
    a few thousand steps; the paper's original used lr 1e-3 with 5000 mini-batch iterations
    of 32, which reaches the same optimum far slower."""

    lr: float = Field(5e-2, gt=0)
    iterations: int = Field(2000, ge=1, strict=True)
    rel_tol: float = Field(1e-7, ge=0)


def perception_model(indicator: Indicator, theta=None, noise: float | None = None):
    """b_theta over the indicator's range (default theta: a user who perceives what is shown)."""
    from assistant.perception import LogisticPerception

    return LogisticPerception(indicator.low, indicator.high, theta=theta, noise=indicator.noise if noise is None else noise)


class PerceptionFamily(UserModelFamily):
    """theta = (theta0, theta1) of `LogisticPerception` plus the policy's nuisance parameters.

    Params (JSON): ``{"theta": [theta0, theta1], "policy": policy.parameters_dict()}``, no
    artifact. ``load`` gives the perception model b_theta (what ASE inverts), with the
    policy's ``temperature`` (if it has one) as the perception noise the belief view draws.
    Every fit starts from b_init and a fresh policy, so a version depends only on its
    demonstrations, options and seed. Subclasses set ``indicator``, ``n_actions`` and
    ``make_policy``.
    """

    indicator: ClassVar[Indicator]
    n_actions: ClassVar[int]

    def make_policy(self):
        """A fresh differentiable policy: perceived [N] -> log p(a) [N, n_actions]."""
        raise NotImplementedError

    def initial(self, options) -> ModelVersion:
        return ModelVersion({"theta": list(perception_model(self.indicator).identity_theta()),
                             "policy": self.make_policy().parameters_dict()})

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        """Eq. 5 on all the demos' shown values and actions, from b_init and a fresh policy."""
        from assistant.perception import fit_perception_model

        model, policy = perception_model(self.indicator), self.make_policy()
        shown = np.concatenate([np.asarray(d.shown, dtype=np.float64).reshape(-1) for d in demos]) if demos else np.zeros(0)
        actions = np.concatenate([np.asarray(d.actions, dtype=np.int64).reshape(-1) for d in demos]) if demos else np.zeros(0, dtype=np.int64)
        result = fit_perception_model(model, policy, shown, actions, n_actions=self.n_actions, seed=int(seed),
                                      progress=progress, **options.fit.model_dump())
        if progress is not None:
            progress(1.0, f"fitted on {len(demos)} episodes ({actions.size} steps)")
        return ModelVersion({"theta": [float(v) for v in result.params["theta"]], "policy": policy.parameters_dict()},
                            losses=tuple(result.losses))

    def load(self, version: ModelVersion, options):
        noise = (version.params.get("policy") or {}).get("temperature")
        return perception_model(self.indicator, tuple(float(v) for v in version.params["theta"]),
                                None if noise is None else float(noise))


def indicator_conditions(indicator: Indicator, family: Callable[[], PerceptionFamily],
                         names: tuple[str, ...] = CONDITIONS) -> dict[str, Condition]:
    """The kind's conditions, those in ``names`` in that order (see the module docstring)."""
    label = indicator.label

    def unassisted(ctx: AssistantContext):
        from assistant.perception import ShowFeature

        return ShowFeature(indicator.value)

    def random(ctx: AssistantContext):
        from assistant.perception import RandomFeature

        return RandomFeature(*indicator.shown_range, ctx.rng)

    def naive(ctx: AssistantContext):
        from assistant.perception import PerceptionASE

        f = family()
        model = f.load(f.initial(ctx.options), ctx.options)
        return PerceptionASE(model, indicator.value, name="naive_ase", view=indicator.view)

    def ase(ctx: AssistantContext):
        from assistant.perception import PerceptionASE

        if ctx.user_model is None:
            raise ValueError("the ase condition needs a user model (its family's load of a version)")
        return PerceptionASE(ctx.user_model, indicator.value, name="ase", view=indicator.view)

    every = {
        "unassisted": Condition(unassisted, description=f"the indicator at the true {label}"),
        "random": Condition(random, description=f"the indicator at a {label} drawn uniformly over {indicator.shown_range}"),
        "naive_ase": Condition(naive, description="the indicator at the inverse of the initial perception model (b_init) throughout"),
        "ase": Condition(ase, learns=True, description="the indicator at the inverse of the newest fitted perception model"),
    }
    unknown = [n for n in names if n not in every]
    if unknown:
        raise ValueError(f"unknown indicator condition(s) {', '.join(unknown)}; expected some of {', '.join(CONDITIONS)}")
    return {n: every[n] for n in names}


class IndicatorPlugin(DomainPlugin):
    """A domain of the indicator kind: set ``indicator``, ``family`` ("module:Class" of its
    `PerceptionFamily`, imported on first use) and optionally ``condition_set``."""

    indicator: ClassVar[Indicator]
    family: ClassVar[str]
    condition_set: ClassVar[tuple[str, ...]] = CONDITIONS

    def _family(self) -> PerceptionFamily:
        import importlib

        module, _, name = self.family.partition(":")
        return getattr(importlib.import_module(module), name)()

    def conditions(self) -> dict[str, Condition]:
        return indicator_conditions(self.indicator, self._family, self.condition_set)

    @property
    def user_model(self) -> PerceptionFamily:
        return self._family()

    def draw_beliefs(self, options: DomainOptions, assistant: Any, user: Any, info: dict):
        drawn = None
        if self.indicator.drawn is not None and "shown" in user.marks:
            drawn = self.indicator.drawn(user.marks["shown"], options)
        return draw_value_beliefs(self.indicator, assistant, user, drawn)


def draw_value_beliefs(indicator: Indicator, own, user, drawn: float | None = None, size=(560, 260)) -> np.ndarray:
    """The belief view as an RGB array: the predicted distribution of the perceived value
    (filled), the true value (green), the shown value (red) and where it is drawn (dashed),
    over the indicator's view range."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    p = np.exp(user.log_p)
    ax.fill_between(user.values, p, step="mid", color="#4c72b0", alpha=0.6, label="predicted perception")
    unit = f" ({indicator.unit})" if indicator.unit else ""
    lo, hi = indicator.shown_range
    marks = [("true", own.marks.get("true"), "#2a9d3f", "-"), ("shown", user.marks.get("shown"), "#d62728", "-")]
    if drawn is not None and not math.isclose(drawn, user.marks.get("shown", drawn)):
        marks.append(("drawn", drawn, "#d62728", "--"))
    for name, value, colour, style in marks:
        if value is not None:
            ax.axvline(min(max(value, lo), hi), color=colour, linestyle=style, linewidth=2, label=f"{name} {value:+.3f}")
    ax.set_xlim(lo, hi)
    ax.set_ylim(0, max(float(p.max()) * 1.15, 1e-3))
    ax.set_xlabel(f"{indicator.label}{unit}")
    ax.set_ylabel("probability")
    ax.set_title(f"perceived {indicator.label} the assistant predicts", fontsize=10)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
