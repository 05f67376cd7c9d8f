"""Simulated participants for the tilt lander, each with a perception bias we set.

They see the indicator as the screen draws it (the shown angle shrunk toward level by the
domain's ``dead_zone``, 0.1 rad by default as in the original study), perceive it through
their bias, add perception noise, and act with the hard-coded policy; now and then they
press a random key (a lapse). The assistant is told none of this: ASE has to learn the
bias from their actions.

Inside ASE's model family (a logistic perception of the shown angle, the policy's fixed
threshold, independent lapses) are ``half``, ``offset`` and ``unbiased``, and only where the
display has no dead zone (``dead_zone: 0``). Outside it, by construction:

- ``late``: perceives the truth but fires only past ``threshold`` (0.12 rad, the policy's
  0.05); ASE's model can only read this as a perception scale.
- ``deadzone``: a perceptual dead zone: tilts shrink toward level by ``zone`` (0.1 rad)
  before the user acts, a kink no logistic perception has.
- ``noisy``: perceives half the angle with more noise (0.06 rad) and lapses (0.1) that hold
  a random key for several steps (mean ``lapse_steps``, 5), where the model's lapses are
  one step each.

Light on purpose (numpy and pydantic only): protocol checks list the simulated users.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydantic import Field

from domains.base import DomainOptions, SimulatedUser
from domains.lander.actions import N_ACTIONS, POLICY_THRESHOLD, hard_policy
from domains.lander.indicator import displayed

OFFSET = 0.1  # rad: the offset user's constant error
LATE_THRESHOLD = 0.12  # rad: the late user fires past this (the policy's threshold is 0.05)
PERCEPTUAL_ZONE = 0.1  # rad: the dead-zone user's perceptual dead zone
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
        lapse_steps: float = 1.0,
        dead_zone: float = 0.0,
        name: str = "user",
    ):
        self.perceive, self.rng = perceive, rng
        self.threshold, self.noise_sd, self.lapse = threshold, noise_sd, lapse
        self.lapse_steps, self.dead_zone = float(lapse_steps), float(dead_zone)
        self.name = name
        self.perceived: float | None = None
        self._held: tuple[int, int] | None = None  # (key, steps left) of a lapse that holds a key

    def reset(self, task) -> None:
        self.perceived = None
        self._held = None

    def act(self, shown) -> int:
        drawn = displayed(float(shown), self.dead_zone)  # what the screen's needle shows
        self.perceived = float(self.perceive(drawn)) + float(self.rng.normal(0.0, self.noise_sd))
        if self._held is not None:
            key, left = self._held
            self._held = (key, left - 1) if left > 1 else None
            return key
        if self.rng.random() < self.lapse:
            key = int(self.rng.integers(N_ACTIONS))
            if self.lapse_steps > 1:  # held for a geometric number of steps with this mean
                steps = int(self.rng.geometric(1.0 / self.lapse_steps))
                self._held = (key, steps - 1) if steps > 1 else None
            return key
        return hard_policy(self.perceived, self.threshold)

    def internal_measures(self, info: dict) -> dict:
        """The angle the user perceived for the frame they just answered (the true one is ``info["angle"]``)."""
        return {} if self.perceived is None else {"perceived": self.perceived}

    def answer_task(self, question=None):
        return None  # the task is always "keep the lander level": nothing to ask


class UserOptions(DomainOptions):
    noise_sd: float = Field(NOISE_SD, ge=0.0, le=10.0, description="rad: per-step perception noise")
    lapse: float = Field(LAPSE, ge=0.0, le=1.0, description="probability of a random key press each step")


class OffsetUserOptions(UserOptions):
    offset: float = Field(OFFSET, ge=-1.0, le=1.0, description="rad: the constant error added to the shown angle")


class LateUserOptions(UserOptions):
    threshold: float = Field(LATE_THRESHOLD, gt=0.0, le=1.0, description="rad: the perceived tilt at which this user fires")


class DeadZoneUserOptions(UserOptions):
    zone: float = Field(PERCEPTUAL_ZONE, ge=0.0, le=1.0, description="rad: tilts perceived shrunk toward level by this much")


class NoisyUserOptions(UserOptions):
    noise_sd: float = Field(0.06, ge=0.0, le=10.0, description="rad: per-step perception noise")
    lapse: float = Field(0.1, ge=0.0, le=1.0, description="probability of a lapse each step")
    lapse_steps: float = Field(5.0, ge=1.0, le=100_000.0, description="mean number of steps a lapse holds its random key")


def _maker(name: str, perceive: Callable[[DomainOptions], Callable[[float], float]]):
    def make(options, user: UserOptions, rng: np.random.Generator) -> TiltUser:
        return TiltUser(
            perceive(user),
            rng,
            noise_sd=user.noise_sd,
            lapse=user.lapse,
            name=name,
            threshold=getattr(user, "threshold", POLICY_THRESHOLD),
            lapse_steps=getattr(user, "lapse_steps", 1.0),
            dead_zone=float(getattr(options, "dead_zone", 0.0) or 0.0),
        )

    return make


SIMULATED_USERS = {
    "half": SimulatedUser(
        UserOptions,
        _maker("half", lambda u: lambda shown: 0.5 * shown),
        "perceives half the shown angle (the original study's simulated user)",
    ),
    "offset": SimulatedUser(
        OffsetUserOptions, _maker("offset", lambda u: lambda shown: shown + u.offset), "perceives the shown angle plus a constant offset"
    ),
    "unbiased": SimulatedUser(UserOptions, _maker("unbiased", lambda u: lambda shown: shown), "perceives the shown angle as it is"),
    "late": SimulatedUser(
        LateUserOptions,
        _maker("late", lambda u: lambda shown: shown),
        "outside the family: perceives the truth but fires late (past 0.12 rad)",
    ),
    "deadzone": SimulatedUser(
        DeadZoneUserOptions,
        _maker("deadzone", lambda u: lambda shown: displayed(shown, u.zone)),
        "outside the family: a perceptual dead zone (tilts shrunk toward level by 0.1 rad)",
    ),
    "noisy": SimulatedUser(
        NoisyUserOptions,
        _maker("noisy", lambda u: lambda shown: 0.5 * shown),
        "outside the family: half the angle, noisier, with lapses that hold a random key for several steps",
    ),
}
USERS = tuple(SIMULATED_USERS)


def simulated_user(name: str, rng: np.random.Generator, **options) -> TiltUser:
    """One of `SIMULATED_USERS` by name with its options (for tests and benchmarks)."""
    if name not in SIMULATED_USERS:
        raise ValueError(f"unknown simulated user {name!r}; expected one of {', '.join(USERS)}")
    spec = SIMULATED_USERS[name]
    return spec.make(None, spec.Options(**options), rng)
