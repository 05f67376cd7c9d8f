"""Simulated participants for MNIST: a recurrent encoder that sees one row per step, and a labeller.

- The paper's bandwidth-limited user (Q1): the assistant's own encoder f, fed one row per
  step, labelling with the classifier trained on f's latent state.
- The Q4 user: its own LSTM classifier, whose state ASE does not know.

Both answer the most probable label. (A user maximising expected score never needs "not
sure": the top label of ten has probability >= 0.1, so guessing it scores at least the
0.1 that "not sure" earns.) ``not_sure_below``
makes one answer "not sure" when its top probability is below that, and ``temperature``
> 0 samples labels instead (softmax of logits / temperature), for less tidy users.
"""

from __future__ import annotations

import numpy as np

from assistant.latent import NumpyLSTM
from domains.mnist.env import NOT_SURE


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

    def answer_task(self):
        return None  # the task is always "say which digit this is"; there is nothing to ask


def bandwidth_user(models, rng=None, **kw) -> LatentLabelUser:
    """The paper's Q1 user: the assistant's encoder f, one row per step, f's latent classifier."""
    return LatentLabelUser(models.np_encoder, models.np_classifier, rng, **kw)


def q4_user(models, rng=None, **kw) -> LatentLabelUser:
    """The Q4 user: a separately trained LSTM classifier."""
    return LatentLabelUser(models.np_q4, models.np_q4_head, rng, **kw)
