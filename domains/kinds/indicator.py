"""The indicator kind: a shown scalar that participants read through a perception bias ASE learns.

The paper's Lunar Lander (section 4.2.2): the screen shows one number (the tilt needle's
angle); the participant perceives ``b_theta(shown)`` (`assistant.perception.LogisticPerception`)
and acts on it with a known policy; ASE fits theta on their actions (Eq. 5) and shows the
inverse of the model at the true value (Eq. 3 with the perceived value as the belief).

A domain declares its `Indicator` (where the true value is in ``info``, its range, the
part of it the belief view draws, where the screen draws a shown value), a
`PerceptionFamily` subclass naming the indicator, the number of actions and
``make_policy()`` (the differentiable policy the participant acts with: perceived value ->
action log-probabilities, an ``nn.Module`` whose own parameters are fitted alongside
theta; its ``temperature``, if it has one, is the perception noise the view draws), and
derives its plugin from `IndicatorPlugin` (``indicator``, ``family = "module:Class"``),
writing only what is its own: the env, the measures, the simulated users and, if it has a
world to draw, the screen. It gets:

- ``conditions()``: ``unassisted`` (the true value), ``random`` (a uniform value over the
  view), ``naive_ase`` (the inverse of b_init throughout) and ``ase`` (the inverse of the
  newest fitted version); ``condition_set`` picks which the domain offers, in order;
- ``user_model``: `PerceptionFamily`, theta of the logistic perception and the policy's
  parameters, fitted from b_init on all demonstrations (``options.fit``: `PerceptionFitOptions`);
- ``draw_beliefs``: the experimenter's live view, the distribution over the indicator's
  value the assistant predicts the participant perceives, the true and shown values marked;
- ``make_screen``: a dial (`IndicatorScreen`), for domains with nothing else to draw.

Light on purpose: torch loads only inside the methods, so a plugin may import this at
module level.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from pydantic import Field

from domains.base import AssistantContext, Condition, Demo, DomainOptions, DomainPlugin, ModelVersion, Progress, Screen, UserModelFamily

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
        return ModelVersion(
            {"theta": list(perception_model(self.indicator).identity_theta()), "policy": self.make_policy().parameters_dict()}
        )

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        """Eq. 5 on all the demos' shown values and actions, from b_init and a fresh policy."""
        from assistant.perception import fit_perception_model

        model, policy = perception_model(self.indicator), self.make_policy()
        shown = np.concatenate([np.asarray(d.shown, dtype=np.float64).reshape(-1) for d in demos]) if demos else np.zeros(0)
        actions = (
            np.concatenate([np.asarray(d.actions, dtype=np.int64).reshape(-1) for d in demos]) if demos else np.zeros(0, dtype=np.int64)
        )
        result = fit_perception_model(
            model, policy, shown, actions, n_actions=self.n_actions, seed=int(seed), progress=progress, **options.fit.model_dump()
        )
        if progress is not None:
            progress(1.0, f"fitted on {len(demos)} episodes ({actions.size} steps)")
        return ModelVersion(
            {"theta": [float(v) for v in result.params["theta"]], "policy": policy.parameters_dict()}, losses=tuple(result.losses)
        )

    def load(self, version: ModelVersion, options):
        noise = (version.params.get("policy") or {}).get("temperature")
        return perception_model(self.indicator, tuple(float(v) for v in version.params["theta"]), None if noise is None else float(noise))


def indicator_conditions(
    indicator: Indicator, family: Callable[[], PerceptionFamily], names: tuple[str, ...] = CONDITIONS
) -> dict[str, Condition]:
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


class IndicatorScreen(Screen):
    """A default participant screen: a dial whose needle points at the shown value (where
    the indicator draws it), from the view's low end (left) to its high end (right).
    Domains with a world to draw (the lander) write their own."""

    def __init__(self, indicator: Indicator, options=None, size: tuple[int, int] = (360, 220)):
        self.indicator, self.options, self.size = indicator, options, size

    def frame(self, shown):
        from PIL import Image, ImageDraw, ImageFont

        value = float(shown)
        if self.indicator.drawn is not None:
            value = float(self.indicator.drawn(value, self.options))
        lo, hi = self.indicator.shown_range
        w, h = self.size
        cx, cy, r = w / 2, h - 30, min(w / 2, h) - 24
        img = Image.new("RGB", self.size, (250, 250, 247))
        draw = ImageDraw.Draw(img)
        draw.arc([cx - r, cy - r, cx + r, cy + r], 180, 360, fill=(60, 60, 60), width=3)
        a = math.pi * (min(max(value, lo), hi) - lo) / (hi - lo)  # 0 at the left end, pi at the right
        draw.line([(cx, cy), (cx - r * math.cos(a) * 0.92, cy - r * math.sin(a) * 0.92)], fill=(220, 40, 40), width=5)
        draw.ellipse([cx - 6, cy - 6, cx + 6, cy + 6], fill=(60, 60, 60))
        font = ImageFont.load_default()
        draw.text((cx - r - 10, cy + 8), f"{lo:g}", fill="black", font=font)
        draw.text((cx + r - 10, cy + 8), f"{hi:g}", fill="black", font=font)
        draw.text(
            (cx - 30, cy + 8), self.indicator.label + (f" ({self.indicator.unit})" if self.indicator.unit else ""), fill="black", font=font
        )
        return np.asarray(img, dtype=np.uint8)


class IndicatorPlugin(DomainPlugin):
    """A domain of the indicator kind: set ``indicator``, ``family`` ("module:Class" of its
    `PerceptionFamily`, imported on first use) and optionally ``condition_set``; the screen
    is `IndicatorScreen` unless the domain draws its own (``make_screen``)."""

    def make_screen(self, options: DomainOptions, practice: bool) -> Screen:
        return IndicatorScreen(self.indicator, options)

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


def draw_value_beliefs(indicator: Indicator, own, user, drawn: float | None = None, size=(560, 240)) -> np.ndarray:
    """The belief view as an RGB array: the predicted distribution of the perceived value
    (filled), the true value (green), the shown value (red) and where the screen draws it
    (dashed red, when that differs), over the indicator's view range. Drawn with PIL: a few
    milliseconds, so a real-time step (the lander's 15 per second) does not wait on it."""
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default()
    w, h = size
    left, right, top, bottom = 44, 12, 22, 34
    img = Image.new("RGB", size, "white")
    draw = ImageDraw.Draw(img)
    lo, hi = indicator.shown_range
    p = np.exp(np.asarray(user.log_p, dtype=float))
    top_p = max(float(p.max()), 1e-12) * 1.1

    def x_of(v: float) -> float:
        return left + (min(max(float(v), lo), hi) - lo) / (hi - lo) * (w - left - right)

    def y_of(q: float) -> float:
        return h - bottom - q / top_p * (h - top - bottom)

    xs = [x_of(v) for v in user.values]
    outline = [(xs[0], y_of(0.0))] + [(x, y_of(q)) for x, q in zip(xs, p)] + [(xs[-1], y_of(0.0))]
    draw.polygon(outline, fill=(160, 180, 215), outline=(76, 114, 176))
    draw.rectangle([left, top, w - right, h - bottom], outline=(60, 60, 60))
    for k in range(5):  # ticks
        v = lo + k * (hi - lo) / 4
        draw.line([(x_of(v), h - bottom), (x_of(v), h - bottom + 4)], fill=(60, 60, 60))
        draw.text((min(x_of(v) - 14, w - 34), h - bottom + 6), f"{v:+.2f}", fill="black", font=font)
    unit = f" ({indicator.unit})" if indicator.unit else ""
    draw.text((left, h - 14), f"{indicator.label}{unit}", fill="black", font=font)
    draw.text((4, top), f"{top_p / 1.1:.2f}", fill="black", font=font)
    draw.text((4, h - bottom - 10), "0", fill="black", font=font)
    # shown (wide) under true (narrow): both stay visible where ASE shows the truth
    marks = [("shown", user.marks.get("shown"), (214, 39, 40), False, 5), ("true", own.marks.get("true"), (42, 157, 63), False, 2)]
    if drawn is not None and not math.isclose(drawn, user.marks.get("shown", drawn)):
        marks.append(("drawn", drawn, (214, 39, 40), True, 2))
    legend = []
    for name, value, colour, dashed, width in marks:
        if value is None:
            continue
        x = x_of(value)
        for y in range(top, h - bottom, 8 if dashed else h):
            draw.line([(x, y), (x, min(y + (4 if dashed else h), h - bottom))], fill=colour, width=width)
        legend.append((f"{name} {value:+.3f}", colour))
    draw.text((left, 4), f"perceived {indicator.label} the assistant predicts (filled)", fill="black", font=font)
    y = top + 4
    for text, colour in legend:
        draw.rectangle([w - right - 110, y + 3, w - right - 100, y + 9], fill=colour)
        draw.text((w - right - 96, y), text, fill="black", font=font)
        y += 13
    return np.asarray(img)
