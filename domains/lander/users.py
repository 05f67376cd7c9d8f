"""Simulated participants for the tilt lander, each with a perception bias we set.

They see only the shown indicator angle, perceive it through their bias, add perception
noise, and act with the hard-coded policy; now and then they press a random key (a lapse).
The assistant is told none of this: ASE has to learn the bias from their actions.

Light on purpose (numpy and pydantic only): protocol checks list the simulated users.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from pydantic import Field

from domains.base import DomainOptions, SimulatedUser
from domains.lander.actions import N_ACTIONS, POLICY_THRESHOLD, hard_policy

OFFSET = 0.1  # rad: the offset user's constant error
NOISE_SD = 0.02  # rad: per-step perception noise
LAPSE = 0.02  # probability of a random action


class TiltUser:
    """A participant who acts on their own perception of the indicator angle.

    ``perceived`` (their last perceived angle) is internal: it reaches the store only
    through `internal_measures`, never an assistant.
    """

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

    def internal_measures(self, info: dict) -> dict:
        """The angle the user perceived for the frame they just answered (the true one is ``info["angle"]``)."""
        return {} if self.perceived is None else {"perceived": self.perceived}

    def answer_task(self, question=None):
        return None  # the task is always "keep the lander level": nothing to ask


class UserOptions(DomainOptions):
    noise_sd: float = Field(NOISE_SD, ge=0.0, description="rad: per-step perception noise")
    lapse: float = Field(LAPSE, ge=0.0, le=1.0, description="probability of a random key press each step")


class OffsetUserOptions(UserOptions):
    offset: float = Field(OFFSET, ge=-1.0, le=1.0, description="rad: the constant error added to the shown angle")


def _maker(name: str, perceive: Callable[[DomainOptions], Callable[[float], float]]):
    def make(options, user: UserOptions, rng: np.random.Generator) -> TiltUser:
        return TiltUser(perceive(user), rng, noise_sd=user.noise_sd, lapse=user.lapse, name=name)

    return make


SIMULATED_USERS = {
    "half": SimulatedUser(UserOptions, _maker("half", lambda u: lambda shown: 0.5 * shown),
                          "perceives half the shown angle (the original study's simulated user)"),
    "offset": SimulatedUser(OffsetUserOptions, _maker("offset", lambda u: lambda shown: shown + u.offset),
                            "perceives the shown angle plus a constant offset"),
    "unbiased": SimulatedUser(UserOptions, _maker("unbiased", lambda u: lambda shown: shown),
                              "perceives the shown angle as it is"),
}
USERS = tuple(SIMULATED_USERS)


def simulated_user(name: str, rng: np.random.Generator, **options) -> TiltUser:
    """One of `SIMULATED_USERS` by name with its options (for tests and benchmarks)."""
    if name not in SIMULATED_USERS:
        raise ValueError(f"unknown simulated user {name!r}; expected one of {', '.join(USERS)}")
    spec = SIMULATED_USERS[name]
    return spec.make(None, spec.Options(**options), rng)
