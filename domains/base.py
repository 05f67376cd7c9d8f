"""What every domain tells the rest of the platform about itself."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any, Callable


@dataclass(frozen=True)
class Controls:
    """How a participant drives the task: key -> action, turn-based or real-time at ``rate_hz``."""

    keys: dict[str, Any]
    legend: dict[str, str]
    realtime: bool = False
    rate_hz: float | None = None
    idle_action: Any = None  # real-time: the action when no key is held


@dataclass(frozen=True)
class Domain:
    """A domain's entry in the registry.

    ``add_simulate_arguments`` / ``simulate`` / ``format_simulation`` back
    ``ase-study simulate <name>``: the domain's simulated-user experiment.
    ``add_train_arguments`` / ``train`` (optional) back ``ase-study train <name>``, for
    domains with networks to train; ``train`` returns a JSON-friendly summary.
    """

    name: str
    env_id: str
    description: str
    conditions: tuple[str, ...]
    controls: Controls
    make_env: Callable[..., Any]
    add_simulate_arguments: Callable[[argparse.ArgumentParser], None]
    simulate: Callable[[argparse.Namespace], dict]
    format_simulation: Callable[[dict], str]
    extras: dict = field(default_factory=dict)
    add_train_arguments: Callable[[argparse.ArgumentParser], None] | None = None
    train: Callable[[argparse.Namespace], dict] | None = None
    study: "StudySupport | None" = None  # None: the domain cannot run in a study yet


@dataclass(frozen=True)
class Demo:
    """One finished episode as user-model training data: what was shown, what was done, the stated task."""

    shown: list
    actions: list
    task: Any


@dataclass(frozen=True)
class TaskQuestion:
    """The end-of-episode question: "what task were you doing?" as a multiple choice."""

    prompt: str
    options: tuple[str, ...]
    values: tuple  # the task each option stands for

    def task_for(self, answer: int) -> Any:
        if not 0 <= int(answer) < len(self.options):
            raise ValueError(f"answer {answer!r} is not one of the {len(self.options)} options")
        return self.values[int(answer)]

    def index_of(self, task: Any) -> int:
        return self.values.index(task)


class Screen:
    """Draws the participant's view of one episode; domains subclass it."""

    def bind(self, env: Any) -> None:
        """The episode's environment, for screens that draw the world itself (e.g. the lander)."""
        self.env = env

    def reset(self, task: Any) -> None:
        self.task = task

    def frame(self, shown: Any):
        """RGB uint8 array for the observation being shown."""
        raise NotImplementedError

    def observe_action(self, action: Any) -> None:
        """The participant acted (screens with history, e.g. practice shading, use this)."""


@dataclass(frozen=True)
class StudySupport:
    """What a study session (sessions/, study_app/) needs from a domain.

    - ``make_assistant(condition, rng, user_model_params, options)``: a fresh assistant for
      one episode; ``user_model_params`` is a stored model version (None: the initial model).
      It must be deterministic given ``rng``, so replay reproduces every shown observation.
    - ``fit_user_model(demos, options, seed)`` -> ``{"params": dict, "losses": [float]}``.
    - ``make_participant(rng, options)``: a simulated participant for dry runs.
    - ``task_question(task, rng, options)``: the end-of-episode question for a task, or
      None when the task is fixed (the stated task is then the episode's own).
    - ``make_screen(options, practice)``: a `Screen` for the browser, bound to the
      episode's environment before it starts.
    - ``measure(info_t, next_info, participant)``: per-step dependent measures.
    - ``prepare(options, progress)``: work needed before the first episode (e.g. training
      networks on first use), run once when a study server starts; ``progress(fraction,
      stage)`` reports how far it is.
    """

    make_assistant: Callable[..., Any]
    fit_user_model: Callable[..., dict]
    make_participant: Callable[..., Any]
    task_question: Callable[..., TaskQuestion]
    make_screen: Callable[..., Screen]
    measure: Callable[..., dict] | None = None
    learning_conditions: tuple[str, ...] = ("ase",)
    prepare: Callable[..., None] | None = None


class LazyStudy:
    """Stands in for a domain's `StudySupport` until first used, then imports
    ``module``'s ``STUDY``: keeps ``import domains.<name>`` free of torch and big tables."""

    def __init__(self, module: str):
        self._module = module

    def __getattr__(self, name: str):
        import importlib

        return getattr(importlib.import_module(self._module).STUDY, name)
