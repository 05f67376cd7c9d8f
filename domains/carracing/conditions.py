"""The Car Racing conditions: each a factory of one episode's assistant.

Shown observations are dicts: a frame of the env (``frame``, ``frame_t``: the step it was
rendered at, ``delayed``) or a synthesized one (``z``: a VAE latent the screen decodes,
``delayed`` 0). The store keeps them compact (`CarCodec`), never pixels.

- unassisted: the ambient observation, the stale frame during a delay.
- ase (paper section 4.1.2): the assistant's belief is the world model's RNN state, fed the
  live frames and, during a delay, its own predictions: each delayed step it rolls the RNN
  forward from the last live state with the actions taken since (one step per step, the
  mixture mode) and shows the VAE decoding of the predicted current latent, flagged not
  delayed; without delay, the live frame.
- random: during a delay, the decoding of a random latent (N(0, I)); the live frame otherwise.
- oracle (simulations only): the live frame always, read from the true state: no delay.
"""

from __future__ import annotations

import numpy as np

from assistant.base import Assistant, Unassisted
from domains.base import AssistantContext, Condition
from domains.carracing.env import observation


def synthesized(z: np.ndarray) -> dict:
    return {"z": np.asarray(z, dtype=np.float32), "delayed": 0}


class WorldModelASE(Assistant):
    """Undo the delay with the world model (see the module docstring)."""

    name = "ase"

    def __init__(self, world_model):
        self.wm = world_model

    def reset(self, obs, info):
        self.t = 0
        self.state = self.wm.initial_state()
        self.z = self.wm.encode(obs["frame"])
        self.predicted = False
        self.shown = obs
        return obs

    def step(self, action, obs, info):
        self.state = self.wm.step(self.state, self.z, int(action), self.t)
        self.t += 1
        if obs["delayed"]:
            self.z = self.wm.predict(self.state)
            self.predicted = True
            self.shown = synthesized(self.z)
            return self.shown
        self.z = self.wm.encode(obs["frame"])
        self.predicted = False
        self.shown = obs
        return obs

    def beliefs(self):
        """(its latent of the current frame: encoded when live, predicted during a delay; the
        latent the participant takes from what was shown, every frame taken as live). Both
        are the shown frame's latent: the singleton user model follows what ASE shows."""
        from assistant.divergence import DiagonalGaussian

        own = np.asarray(self.z, dtype=float).reshape(-1)
        zero = np.zeros(own.size)
        return (DiagonalGaussian(own, zero, "world_model"), DiagonalGaussian(own, zero, "world_model", seen=self.shown))


class RandomLatent(Assistant):
    name = "random"

    def __init__(self, rng: np.random.Generator, dim: int):
        self.rng, self.dim = rng, dim

    def reset(self, obs, info):
        return obs

    def step(self, action, obs, info):
        return synthesized(self.rng.standard_normal(self.dim)) if obs["delayed"] else obs


class Oracle(Assistant):
    """No delay: the live frame of the true state (simulations only)."""

    name = "oracle"

    def reset(self, obs, info):
        return observation(info["frame"], info["t"], False)

    def step(self, action, obs, info):
        return observation(info["frame"], info["t"], False)


def _ase(ctx: AssistantContext) -> WorldModelASE:
    if ctx.user_model is None:
        raise ValueError("the ase condition needs the world model (CarRacingFamily.load of a version)")
    return WorldModelASE(ctx.user_model)


def _random(ctx: AssistantContext) -> RandomLatent:
    from domains.carracing.networks import Z

    return RandomLatent(ctx.rng, Z)


CONDITIONS = {
    "unassisted": Condition(lambda ctx: Unassisted(), description="the ambient frame: the stale one during a delay"),
    "ase": Condition(
        _ase, learns=True, description="during a delay, the VAE decoding of the world model's prediction of the current frame"
    ),
    "random": Condition(_random, description="during a delay, the decoding of a random latent"),
    "oracle": Condition(lambda ctx: Oracle(), description="the live frame always: no delay (simulations only)"),
}
