"""The simulated driver: a controller on the world model's (z, h), cloned from the expert.

Its belief update is the paper's assumption about people: the world model's RNN fed the
frames it is shown, the delay flag ignored (a stale frame is taken as live). It encodes
what it is shown (a live or stale frame, or the VAE decoding of a synthesized latent),
acts with the cloned controller on (z_t, h_t) and advances h with its action.

``state_error`` (`internal_measures`): the distance between the driver's RNN state and the
true one, the same RNN fed the true frames with the same actions, after the step.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from domains.base import DomainOptions, SimulatedUser


class DriverOptions(DomainOptions):
    lapse: float = Field(0.0, ge=0.0, le=1.0, description="probability of a random key each step")


class Driver:
    def __init__(self, world_model, rng: np.random.Generator, lapse: float = 0.0):
        self.wm, self.rng, self.lapse = world_model, rng, float(lapse)

    def reset(self, task) -> None:
        self.t = 0
        self.state = self.wm.initial_state()
        self.true_state = self.wm.initial_state()
        self._last = None

    def _encode(self, shown) -> np.ndarray:
        if "z" in shown:
            return self.wm.encode_model_frame(self.wm.decode(shown["z"]))
        return self.wm.encode(shown["frame"])

    def act(self, shown) -> int:
        z = self._encode(shown)
        if self.lapse and self.rng.random() < self.lapse:
            key = int(self.rng.integers(3))
        else:
            key = int(np.argmax(self.wm.policy_logits(z, self.state)))
        from domains.carracing.env import frame_step  # Box2D: not at import (the CLI reads the options for its flags)

        live = "frame" in shown and frame_step(shown) == self.t
        self._last = (key, z if live else None, self.t)
        self.state = self.wm.step(self.state, z, key, self.t)
        self.t += 1
        return key

    def internal_measures(self, info: dict) -> dict:
        """The driver's RNN state against the true one after the step just taken."""
        if self._last is None:
            return {}
        key, z, t = self._last
        z_true = z if z is not None else self.wm.encode(info["frame"])
        self.true_state = self.wm.step(self.true_state, z_true, key, t)
        return {"state_error": float(np.linalg.norm(self.state[0] - self.true_state[0]))}

    def answer_task(self, question=None):
        return None  # the task is always "drive along the track"


def _make(options, user: DriverOptions, rng: np.random.Generator) -> Driver:
    from domains.carracing.networks import world_model_of

    return Driver(world_model_of(options), rng, lapse=user.lapse)


SIMULATED_USERS = {
    "driver": SimulatedUser(
        DriverOptions, _make, "a controller on the world model's (z, h) cloned from the expert; takes every frame as live"
    ),
}
