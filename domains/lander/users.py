"""Simulated participants for the tilt lander, each with a perception bias we set.

They see only the shown indicator angle, perceive it through their bias, add perception
noise, and act with the hard-coded policy; now and then they press a random key (a lapse).
The assistant is told none of this: ASE has to learn the bias from their actions.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from domains.lander.models import N_ACTIONS, POLICY_THRESHOLD, hard_policy

USERS = ("half", "offset", "unbiased")
OFFSET = 0.1  # rad: the offset user's constant error
NOISE_SD = 0.02  # rad: per-step perception noise
LAPSE = 0.02  # probability of a random action


def perception(name: str, offset: float = OFFSET) -> Callable[[float], float]:
    """How a simulated user distorts the shown angle: half of it (the original study's), shifted, or not at all."""
    if name == "half":
        return lambda shown: 0.5 * shown
    if name == "offset":
        return lambda shown: shown + offset
    if name == "unbiased":
        return lambda shown: shown
    raise ValueError(f"unknown simulated user {name!r}; expected one of {', '.join(USERS)}")


class TiltUser:
    """A participant who acts on their own perception of the indicator angle."""

    def __init__(
        self,
        perceive: Callable[[float], float],
        rng: np.random.Generator,
        *,
        threshold: float = POLICY_THRESHOLD,
        noise_sd: float = NOISE_SD,
        lapse: float = LAPSE,
        name: str = "user",
    ):
        self.perceive, self.rng = perceive, rng
        self.threshold, self.noise_sd, self.lapse = threshold, noise_sd, lapse
        self.name = name
        self.perceived: float | None = None

    def reset(self, task) -> None:
        self.perceived = None

    def act(self, shown) -> int:
        self.perceived = float(self.perceive(float(shown))) + float(self.rng.normal(0.0, self.noise_sd))
        if self.rng.random() < self.lapse:
            return int(self.rng.integers(N_ACTIONS))
        return hard_policy(self.perceived, self.threshold)

    def answer_task(self):
        return None


def simulated_user(name: str, rng: np.random.Generator, offset: float = OFFSET) -> TiltUser:
    return TiltUser(perception(name, offset), rng, name=name)
