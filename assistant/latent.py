"""ASE with encoder beliefs (paper Eq. 2): synthesis by latent distance, and a learned RNN user model.

When a belief is ``N(mu = f(o_0:t), sigma^2 I)``, the KL of Eq. 3 between the assistant's
belief and the predicted user belief tends, as sigma -> 0, to a monotone function of the
Euclidean distance between the two means. So an assistant with a state encoder picks,
among the candidate observations, the one whose predicted user latent lands closest to the
assistant's latent. Every candidate is scored in one batched call.

What is generic here (no domain is named):

- `NumpyLSTM`: an inference-only copy of a one-layer ``torch.nn.LSTM``; one step over a
  batch of K candidates is a couple of small matrix products, far cheaper per step than
  calling torch. Its belief mean is h, or a readout of h.
- `LatentSynthesisAssistant`: the greedy chooser. The domain says what the candidates are
  (e.g. the rows not shown yet) and what the assistant's full observation is (the sequence
  the target latent is computed from).
- `RNNUserModel` / `fit_rnn_user_model`: the multivariate hypothesis space of paper Q4, an
  RNN f_theta with a policy head pi_theta trained end to end on the user's actions (Eq. 5).
  Algorithm 1's outer loop (collect D, refit, use the new model) is the session runner's:
  a domain's user-model family fits f_theta on stored episodes and an assistant is built
  from one loaded, fixed model version (``LatentSynthesisAssistant(f_theta.latent_model())``).

The target is computed in the *user model's* latent space: the state the user model would
reach having seen the assistant's full observation. With the paper's singleton hypothesis
(the user model is the assistant's own encoder) this is exactly the assistant's latent; for
a learned f_theta, whose latent space is not the assistant's, it is the only common space
in which a Euclidean distance means something.

For a learned f_theta the distance can also be taken after a readout of the state through
the policy head (``readout="policy"``: the predicted answer distribution). The fit sees only
actions, so it identifies what the state says about actions and not the geometry of the
hidden state; on MNIST Q4 the hidden-state distance with a learned f_theta did not beat
naive ASE while the policy readout did (numbers in `domains.mnist.plugin`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn

from assistant.base import Assistant
from assistant.divergence import DiagonalGaussian
from assistant.synthesis import argmin_random_tie
from assistant.torch_threads import torch_threads


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (np.tanh(0.5 * x) + 1.0)


class NumpyLSTM:
    """A one-layer LSTM for inference in numpy (float64), weights copied from ``torch.nn.LSTM``.

    States are ``(h, c)``, each [K, H]. The belief mean of a state is its hidden state h,
    or ``readout(h)`` when a readout is given (e.g. a policy head's answer distribution:
    see `RNNUserModel.latent_model`).
    """

    def __init__(self, lstm: nn.LSTM, readout: Callable[[np.ndarray], np.ndarray] | None = None, space: str = ""):
        self.space = space  # names the latent space its means live in (same-sized latents of two models are not comparable)
        if lstm.num_layers != 1 or lstm.bidirectional:
            raise ValueError("NumpyLSTM supports one unidirectional layer")
        sd = {k: v.detach().double().cpu().numpy() for k, v in lstm.state_dict().items()}
        self.w_ih = sd["weight_ih_l0"].T.copy()  # [D, 4H]
        self.w_hh = sd["weight_hh_l0"].T.copy()  # [H, 4H]
        self.bias = sd.get("bias_ih_l0", 0.0) + sd.get("bias_hh_l0", 0.0)
        self.hidden = lstm.hidden_size
        self.readout = readout

    def initial_state(self, batch: int = 1) -> tuple[np.ndarray, np.ndarray]:
        z = np.zeros((batch, self.hidden))
        return z, z.copy()

    def step(self, state: tuple[np.ndarray, np.ndarray], x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One step for a batch of inputs ``x`` [K, D]; ``state`` is [K, H] or [1, H] (broadcast)."""
        h, c = state
        gates = x @ self.w_ih + (h @ self.w_hh + self.bias)
        H = self.hidden
        i, f = _sigmoid(gates[:, :H]), _sigmoid(gates[:, H : 2 * H])
        g, o = np.tanh(gates[:, 2 * H : 3 * H]), _sigmoid(gates[:, 3 * H :])
        c = f * c + i * g
        return o * np.tanh(c), c

    def run(self, xs: np.ndarray, state=None) -> tuple[np.ndarray, np.ndarray]:
        """Feed a sequence ``xs`` [T, D] one step at a time; return the final state."""
        state = state or self.initial_state()
        for x in xs:
            state = self.step(state, x[None, :])
        return state

    def mean(self, state: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """The belief mean(s) of a state, [K, d]."""
        return state[0] if self.readout is None else self.readout(state[0])

    @staticmethod
    def take(state: tuple[np.ndarray, np.ndarray], k: int) -> tuple[np.ndarray, np.ndarray]:
        h, c = state
        return h[k : k + 1].copy(), c[k : k + 1].copy()


def nearest_latent(target: np.ndarray, means: np.ndarray, rng: np.random.Generator) -> tuple[int, np.ndarray]:
    """Index of the candidate mean [K, d] closest (Euclidean) to ``target`` [d]; random tie-break.

    Returns (index, squared distances of all candidates).
    """
    d2 = np.sum((means - np.reshape(target, (1, -1))) ** 2, axis=-1)
    return argmin_random_tie(d2, rng), d2


# Candidates: (obs, info, shown_so_far) -> (candidate observations [K, D], their keys [K]).
# A key identifies a candidate to the domain (e.g. a row index); what is shown is the observation.
CandidateFn = Callable[[Any, dict, list], tuple[np.ndarray, np.ndarray]]
# The assistant's full observation as a sequence [T, D], from which the target latent is computed.
FullObservationFn = Callable[[Any, dict], np.ndarray]


class LatentSynthesisAssistant(Assistant):
    """Greedy Eq. 3 with encoder beliefs in the sigma -> 0 limit (Euclidean distance of means).

    At reset the target latent is the user model's state after the assistant's full
    observation (``full_observation``). Each step it
    advances the predicted user state by every candidate at once, shows the candidate
    closest to the target, and keeps the predicted state it leads to.
    """

    name = "ase"
    user_state: tuple[np.ndarray, np.ndarray]  # the predicted user's LSTM state (set by reset)

    def __init__(
        self,
        user_model: NumpyLSTM,
        candidates: CandidateFn,
        full_observation: FullObservationFn,
        rng: np.random.Generator,
        *,
        name: str | None = None,
    ):
        self.model = user_model
        self.candidates = candidates
        self.full_observation = full_observation
        self.rng = rng
        if name:
            self.name = name
        self.shown: list = []
        self.keys: list = []
        self.last_scores: np.ndarray | None = None

    def _choose(self, obs, info):
        cand, keys = self.candidates(obs, info, self.keys)
        nxt = self.model.step(self.user_state, np.asarray(cand, dtype=np.float64))
        k, self.last_scores = nearest_latent(self.target, self.model.mean(nxt), self.rng)
        self.user_state = self.model.take(nxt, k)
        self.keys.append(keys[k])
        self.shown.append(cand[k])
        return cand[k]

    def reset(self, obs, info):
        full = np.asarray(self.full_observation(obs, info), dtype=np.float64)
        self.target = self.model.mean(self.model.run(full))[0]
        self.user_state = self.model.initial_state()
        self.shown, self.keys = [], []
        return self._choose(obs, info)

    def step(self, action, obs, info):
        return self._choose(obs, info)

    def beliefs(self):
        """(the target latent, the predicted user latent after what was shown) as unit-variance
        Gaussians (their KL is half the squared distance synthesis minimises); the user's
        carries the observations shown so far (``seen``), for pictures of it."""
        if not self.shown:
            return None
        space = getattr(self.model, "space", "")
        user = self.model.mean(self.user_state)[0]
        return (
            DiagonalGaussian(np.asarray(self.target, float), np.zeros(len(self.target)), space),
            DiagonalGaussian(np.asarray(user, float), np.zeros(len(user)), space, seen=list(self.shown)),
        )


# --------------------------------------------------------------------------------------
# The learned user model f_theta (paper Q4) and its fit (Eq. 5).


class RNNUserModel(nn.Module):
    """f_theta: an LSTM over shown observations, with a linear policy head pi_theta over actions.

    The belief is the LSTM state; the head turns it into action logits (Eq. 4 with the
    policy learned end to end, as the paper did for MNIST).
    """

    def __init__(self, obs_dim: int, n_actions: int, hidden: int = 32):
        super().__init__()
        self.obs_dim, self.n_actions, self.hidden = obs_dim, n_actions, hidden
        self.rnn = nn.LSTM(obs_dim, hidden, batch_first=True)
        self.head = nn.Linear(hidden, n_actions)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Action logits [B, T, A] for observation sequences [B, T, D]."""
        out, _ = self.rnn(obs)
        return self.head(out)

    def latent_model(self, readout: str = "hidden") -> NumpyLSTM:
        """Numpy copy for the step loop. ``readout``: what the belief mean is.

        - ``"hidden"``: the LSTM hidden state (the paper's latent mean).
        - ``"policy"``: the policy head's answer distribution softmax(head(h)). Only the
          user's *actions* are observed, so only what the state says about actions is
          identified by the fit; the geometry of h itself is not (two networks with the
          same answers can have arbitrarily different hidden states). Reading the state out
          through pi_theta makes the distance depend only on what was learned.
        """
        if readout == "hidden":
            return NumpyLSTM(self.rnn, space="f_theta:hidden")
        if readout != "policy":
            raise ValueError(f"readout must be 'hidden' or 'policy', not {readout!r}")
        w = self.head.weight.detach().double().numpy().T.copy()
        b = self.head.bias.detach().double().numpy().copy()

        def policy(h: np.ndarray) -> np.ndarray:
            z = h @ w + b
            z = np.exp(z - z.max(axis=-1, keepdims=True))
            return z / z.sum(axis=-1, keepdims=True)

        return NumpyLSTM(self.rnn, readout=policy, space="f_theta:policy")


@dataclass
class SequenceDemo:
    """One episode of D: what the user was shown [T, D] and the actions they took [T].

    Episodes may differ in length (they are padded, and padded steps are ignored)."""

    observations: np.ndarray
    actions: np.ndarray


@dataclass
class RNNFitResult:
    losses: list[float] = field(default_factory=list)
    iterations: int = 0
    episodes: int = 0


def fit_rnn_user_model(
    model: RNNUserModel,
    demos: list[SequenceDemo],
    *,
    iterations: int = 300,
    lr: float = 1e-2,
    batch_size: int = 32,
    seed: int = 0,
    lr_schedule: str = "constant",
    progress: Callable[[int, int], None] | None = None,
    threads: int | None = 1,
) -> RNNFitResult:
    """Eq. 5 for f_theta: Adam on the mean negative log-likelihood of the user's actions.

    Continues from the model's current weights (a family that wants a fit to depend only on
    its data and seed passes a freshly initialised model). Mini-batches of ``batch_size``
    episodes drawn from all of D; every step of an episode contributes p(a_t | o_0:t).
    ``lr_schedule``: ``"constant"``, or ``"cosine"`` (the step size annealed from ``lr`` to
    0 over the iterations, so the fit ends at a settled point rather than wherever the last
    noisy steps left it). ``threads``: torch threads while fitting (1 by default: for a
    network this small, a thread pool on a shared CPU mostly waits).
    """
    if lr_schedule not in ("constant", "cosine"):
        raise ValueError(f"lr_schedule must be 'constant' or 'cosine', not {lr_schedule!r}")
    if not demos:
        return RNNFitResult()
    horizon = max(len(d.actions) for d in demos)
    obs = torch.zeros((len(demos), horizon, model.obs_dim), dtype=torch.float32)
    act = torch.full((len(demos), horizon), -100, dtype=torch.long)  # -100: ignored by the loss
    for i, d in enumerate(demos):
        obs[i, : len(d.actions)] = torch.as_tensor(np.asarray(d.observations[: len(d.actions)]), dtype=torch.float32)
        act[i, : len(d.actions)] = torch.as_tensor(np.asarray(d.actions), dtype=torch.long)
    with torch_threads(threads or None):
        return _fit(model, obs, act, iterations, lr, batch_size, seed, lr_schedule, progress)


def _fit(model, obs, act, iterations, lr, batch_size, seed, lr_schedule, progress) -> RNNFitResult:
    n = len(obs)
    gen = torch.Generator().manual_seed(seed)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(1, iterations)) if lr_schedule == "cosine" else None
    loss_fn = nn.CrossEntropyLoss(ignore_index=-100)
    losses = []
    model.train()
    for it in range(iterations):
        idx = torch.randint(n, (min(batch_size, n),), generator=gen)
        logits = model(obs[idx])
        loss = loss_fn(logits.reshape(-1, model.n_actions), act[idx].reshape(-1))
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        if schedule is not None:
            schedule.step()
        losses.append(float(loss.detach()))
        if progress:
            progress(it + 1, iterations)
    model.eval()
    return RNNFitResult(losses=losses, iterations=iterations, episodes=n)
