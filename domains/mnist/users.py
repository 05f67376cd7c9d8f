"""Simulated participants for MNIST: a recurrent encoder that sees one row per step, and a labeller.

- The paper's bandwidth-limited user (Q1): the assistant's own encoder f, fed one row per
  step, labelling with the classifier trained on f's latent state.
- The Q4 user: its own LSTM classifier, whose state ASE does not know.
- ``independent``: a labeller trained apart from everything the assistant has (its own
  seed, an LSTM(64) with an MLP head, `domains.mnist.networks.IndependentConfig`): outside
  the Q1 model (the user is not f) and outside Q4's family (f_theta is an LSTM(32) with a
  linear head). Trained on first use and cached in the user cache folder (`domains.cache`); ``preset: tiny``
  trains a small one in seconds, for tests.

Both answer the most probable label. (A user maximising expected score never needs "not
sure": the top label of ten has probability >= 0.1, so guessing it scores at least the
0.1 that "not sure" earns.) ``not_sure_below``
makes one answer "not sure" when its top probability is below that, and ``temperature``
> 0 samples labels instead (softmax of logits / temperature), for less tidy users.

Each user's probability of the true label after a row is reported by
``internal_measures`` as ``p_true``, stored with the step's measures (never shown to an
assistant). ``weights`` gives a simulated user networks of its own (a weights file);
by default it uses the study's (the domain options' ``weights``, or the cached ones).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field

from domains.base import DomainOptions, SimulatedUser
from domains.mnist.env import NOT_SURE

if TYPE_CHECKING:  # the users' options are read for the CLI's flags: no torch at import
    from assistant.latent import NumpyLSTM


def _softmax(z: np.ndarray) -> np.ndarray:
    z = z - z.max()
    e = np.exp(z)
    return e / e.sum()


class LatentLabelUser:
    """Runs ``encoder`` over the rows it is shown and labels with ``head`` on the latent state.

    ``probs`` (label probabilities after the last row) is exposed for measures only.
    """

    def __init__(
        self,
        encoder: NumpyLSTM,
        head,
        rng: np.random.Generator | None = None,
        *,
        not_sure_below: float = 0.0,
        temperature: float = 0.0,
    ):
        if temperature > 0 and rng is None:
            raise ValueError("a sampling user (temperature > 0) needs an rng")
        self.encoder, self.head, self.rng = encoder, head, rng
        self.not_sure_below, self.temperature = not_sure_below, temperature
        self.state = None
        self.probs: np.ndarray | None = None

    def reset(self, task) -> None:
        self.state = self.encoder.initial_state()
        self.probs = None

    def act(self, shown) -> int:
        self.state = self.encoder.step(self.state, np.asarray(shown, dtype=np.float64)[None, :])
        logits = self.head(self.encoder.mean(self.state))[0]
        self.probs = _softmax(logits)
        if self.temperature > 0:
            label = int(np.argmax(logits / self.temperature + self.rng.gumbel(size=logits.shape)))
        else:
            label = int(np.argmax(logits))
        if self.probs.max() < self.not_sure_below:
            return NOT_SURE
        return label

    def internal_measures(self, info: dict) -> dict:
        """The user's probability of the true label after the row it just saw."""
        return {} if self.probs is None else {"p_true": float(self.probs[int(info["label"])])}

    def answer_task(self, question=None):
        return None  # the task is always "say which digit this is"; there is nothing to ask


def bandwidth_user(models, rng=None, **kw) -> LatentLabelUser:
    """The paper's Q1 user: the assistant's encoder f, one row per step, f's latent classifier."""
    return LatentLabelUser(models.np_encoder, models.np_classifier, rng, **kw)


def q4_user(models, rng=None, **kw) -> LatentLabelUser:
    """The Q4 user: a separately trained LSTM classifier."""
    return LatentLabelUser(models.np_q4, models.np_q4_head, rng, **kw)


class LabellerOptions(DomainOptions):
    not_sure_below: float = Field(0.0, ge=0.0, le=1.0, description='answer "not sure" when the top label probability is below this')
    temperature: float = Field(0.0, ge=0.0, le=1000.0, description="0: the most probable label; > 0: sample softmax(logits / temperature)")
    weights: str | None = Field(None, description="a weights file of the user's own (default: the study's networks)")


class BandwidthUserOptions(LabellerOptions):
    """Options of the Q1 user (the assistant's encoder f with the latent classifier)."""


class Q4UserOptions(LabellerOptions):
    """Options of the Q4 user (its own LSTM classifier)."""


def _networks(options, user: LabellerOptions):
    from domains.mnist.networks import networks_for, networks_of

    if user.weights:
        return networks_for(user.weights, options.cache_dir, options.data_dir)
    return networks_of(options)


def _make(kind):
    def make(options, user: LabellerOptions, rng: np.random.Generator) -> LatentLabelUser:
        return kind(_networks(options, user), rng, not_sure_below=user.not_sure_below, temperature=user.temperature)

    return make


class IndependentUserOptions(DomainOptions):
    """Options of the independently trained labeller (no ``weights``: it has networks of its own)."""

    not_sure_below: float = Field(0.0, ge=0.0, le=1.0, description='answer "not sure" when the top label probability is below this')
    temperature: float = Field(0.0, ge=0.0, le=1000.0, description="0: the most probable label; > 0: sample softmax(logits / temperature)")
    preset: Literal["full", "tiny"] = Field("full", description="full: the cached network; tiny: a small one trained in seconds (tests)")


def make_independent_user(options, user: IndependentUserOptions, rng: np.random.Generator) -> LatentLabelUser:
    from domains.mnist.networks import independent_user_for

    net = independent_user_for(user.preset, options.cache_dir, options.data_dir)
    return LatentLabelUser(net.np_rnn, net.np_head, rng, not_sure_below=user.not_sure_below, temperature=user.temperature)


SIMULATED_USERS = {
    "bandwidth": SimulatedUser(
        BandwidthUserOptions,
        _make(bandwidth_user),
        "the paper's Q1 user: the assistant's encoder f fed one row per step, labelling from f's latent",
    ),
    "q4": SimulatedUser(Q4UserOptions, _make(q4_user), "the Q4 user: a separately trained LSTM classifier whose state ASE does not know"),
    "independent": SimulatedUser(
        IndependentUserOptions,
        make_independent_user,
        "outside every family: a labeller trained apart (own seed, LSTM(64) with an MLP head)",
    ),
}
