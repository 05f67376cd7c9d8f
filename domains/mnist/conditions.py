"""The MNIST conditions: each a factory of one episode's assistant.

All of them show one row observation per step and never show a row twice. They are the
latent kind's (`domains.kinds.latent.candidate_conditions`) with MNIST's candidates (the
unshown rows), full observation (all 28 rows) and random baseline:

- unassisted: the ambient row (top to bottom), passed through.
- random: the unshown rows in a random order drawn from the episode's assistant generator.
- naive_ase: `LatentSynthesisAssistant` with the assistant's own encoder f as the user
  model (b_init = b): the target is f's state after all 28 rows, top to bottom.
- ase: the same chooser with the user model of the episode's model version
  (``ctx.user_model``, loaded by `domains.mnist.user_model.MNISTFamily`): f itself in the
  paper's study (``user_model: encoder``, so ase and naive_ase are the same assistant), or
  the learned f_theta (``user_model: rnn``, paper Q4), its target computed in f_theta's own
  latent space.
"""

from __future__ import annotations

import numpy as np

from assistant.base import Assistant
from domains.kinds.latent import candidate_conditions
from domains.mnist.data import N_ROWS, all_rows, row_observation


def unshown_rows(obs, info: dict, shown_keys: list) -> tuple[np.ndarray, np.ndarray]:
    """Candidates: the observations of every row not shown yet, and their row indices."""
    mask = np.ones(N_ROWS, dtype=bool)
    mask[list(shown_keys)] = False
    keys = np.flatnonzero(mask)
    return all_rows(info["image"])[keys], keys


def full_image(obs, info: dict) -> np.ndarray:
    """The assistant's full observation as a sequence: all 28 rows, top to bottom."""
    return all_rows(info["image"])


class RandomRows(Assistant):
    """The paper's random baseline: a uniformly random unshown row each step."""

    name = "random"

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def reset(self, obs, info):
        self.order = self.rng.permutation(N_ROWS)
        self.t = 0
        return row_observation(info["image"], int(self.order[0]))

    def step(self, action, obs, info):
        self.t += 1
        return row_observation(info["image"], int(self.order[self.t]))


def _encoder(options):
    from domains.mnist.networks import networks_of

    return networks_of(options).np_encoder


CONDITIONS = candidate_conditions(
    unshown_rows,
    full_image,
    _encoder,
    lambda ctx: RandomRows(ctx.rng),
    descriptions={
        "unassisted": "rows top to bottom",
        "random": "the unshown rows in a random order",
        "naive_ase": "ASE with the assistant's own encoder f as the user model throughout",
        "ase": "ASE with the newest user-model version (f itself with user_model: encoder, the fitted f_theta with rnn)",
    },
)
