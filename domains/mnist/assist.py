"""The assistants of each MNIST condition, built on the generic ones in `assistant`.

All of them show one row observation per step and never show a row twice.

- unassisted: the ambient row (top to bottom), passed through.
- random: the unshown rows in a seeded random order.
- naive_ase / ase with the bandwidth user: `LatentSynthesisAssistant` with the assistant's
  encoder f as the user model (the paper's singleton hypothesis space); the target is f's
  state after all 28 rows, top to bottom.
- ase with the Q4 user: `LearnedLatentASE`, an RNN f_theta (32 units) with a policy over
  the 11 answers, fitted to the user's labels by Algorithm 1; the distance is taken between
  predicted answer distributions by default (``readout="policy"``), since the fit only
  identifies what f_theta's state says about answers.
"""

from __future__ import annotations

import numpy as np
import torch

from assistant.base import Assistant, Unassisted
from assistant.latent import LatentSynthesisAssistant, LearnedLatentASE, RNNUserModel
from domains.mnist.data import N_CLASSES, N_ROWS, OBS_DIM, all_rows, row_observation

CONDITIONS = ("unassisted", "random", "naive_ase", "ase")
N_ACTIONS = N_CLASSES + 1
USER_MODEL_HIDDEN = 32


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


def latent_ase(models, rng: np.random.Generator, name: str = "ase") -> LatentSynthesisAssistant:
    """ASE whose user model is the assistant's own encoder (naive ASE for any other user)."""
    return LatentSynthesisAssistant(models.np_encoder, unshown_rows, full_image, rng, name=name)


def new_user_model(seed: int, models=None, init: str = "random") -> RNNUserModel:
    """A fresh f_theta. ``init="encoder"`` starts its LSTM from f's weights (b_init = b)."""
    torch.manual_seed(seed)
    net = RNNUserModel(OBS_DIM, N_ACTIONS, hidden=USER_MODEL_HIDDEN)
    if init == "encoder":
        if models is None or models.encoder.rnn.hidden_size != USER_MODEL_HIDDEN:
            raise ValueError("init='encoder' needs the models, with a 32-unit encoder")
        net.rnn.load_state_dict(models.encoder.rnn.state_dict())
    elif init != "random":
        raise ValueError(f"init must be 'random' or 'encoder', not {init!r}")
    return net


def learned_ase(
    models,
    rng: np.random.Generator,
    *,
    seed: int = 0,
    refit_every: int = 1,
    fit_kwargs: dict | None = None,
    init: str = "random",
    readout: str = "policy",
) -> LearnedLatentASE:
    """Algorithm 1 with the RNN user model f_theta (paper Q4).

    ``readout="policy"`` (the default) compares predicted answer distributions, "hidden"
    the LSTM hidden states as the paper wrote it; see `RNNUserModel.latent_model` for why,
    and the README for what each measured.
    """
    return LearnedLatentASE(
        new_user_model(seed, models, init), unshown_rows, full_image, rng,
        readout=readout, refit_every=refit_every, fit_kwargs={"seed": seed, **(fit_kwargs or {})},
    )


def make_assistant(condition: str, models, rng: np.random.Generator, *, learned: bool = False, **learn_kwargs) -> Assistant:
    """The assistant of a condition; ``learned`` makes "ase" learn f_theta (Q4) instead of using f."""
    if condition == "unassisted":
        return Unassisted()
    if condition == "random":
        return RandomRows(rng)
    if condition == "naive_ase":
        return latent_ase(models, rng, name="naive_ase")
    if condition == "ase":
        return learned_ase(models, rng, **learn_kwargs) if learned else latent_ase(models, rng)
    raise ValueError(f"unknown condition {condition!r} for mnist; expected one of {', '.join(CONDITIONS)}")
