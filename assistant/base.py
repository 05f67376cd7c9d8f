"""The one interface every condition's assistant shares, and the participant it talks to.

The loop (`assistant.loop.run_episode`) only knows these two protocols: it never asks
whether the participant is a person, a simulated user or a replay, nor which condition
the assistant implements.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Protocol


class Assistant(ABC):
    """Turns the ambient observation into the observation shown to the participant."""

    name: str = "assistant"

    @abstractmethod
    def reset(self, obs: Any, info: dict) -> Any:
        """Start an episode from the environment's first observation; return what to show."""

    @abstractmethod
    def step(self, action: Any, obs: Any, info: dict) -> Any:
        """The participant took ``action`` and the environment answered ``obs``; return what to show."""

    def beliefs(self) -> tuple[Any, Any] | None:
        """(its own belief, the belief it predicts the participant holds after what it
        showed), for the experimenter's live belief view; None for assistants that keep none.
        Tabular assistants give log-probabilities over states."""
        return None


class Unassisted(Assistant):
    """Passes the ambient observation through unchanged."""

    name = "unassisted"

    def reset(self, obs, info):
        return obs

    def step(self, action, obs, info):
        return obs


class Participant(Protocol):
    """Anything that turns a shown observation into an action."""

    def reset(self, task: Any) -> None:
        """A new episode starts; ``task`` is what the participant is told to do (e.g. a goal)."""

    def act(self, shown: Any) -> Any:
        """Return the action for the observation just shown."""

    def answer_task(self, question: Any) -> Any:
        """End-of-episode question (asked by the session runner, not the step loop): what task were you doing?"""
