"""Hypothesis spaces of user belief updates b_theta, and their maximum-likelihood fit (Eq. 4-5).

A `TabularBeliefModel` is a torch module that yields the user's (log) initial belief,
dynamics and observation model as functions of its parameters theta. The fit unrolls the
Bayes filter over whole demonstrations in torch and back-propagates the action likelihood
of Eq. 4 (a hindsight policy weighted by the predicted belief) through it with Adam.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch
from torch import nn

from assistant.scalar_fit import UNIT_GRID, minimise_scalar
from assistant.torch_threads import torch_threads


class TabularBeliefModel(nn.Module):
    """Base class: a user who runs the Bayes filter of Eq. 1 with parameterised models."""

    def log_init(self) -> torch.Tensor:  # [S]
        raise NotImplementedError

    def log_trans(self) -> torch.Tensor:  # [A, S, S']
        raise NotImplementedError

    def log_obs(self) -> torch.Tensor:  # [S, O]
        raise NotImplementedError

    def parameters_dict(self) -> dict:
        """Plain (JSON-friendly) values of the interpretable parameters."""
        raise NotImplementedError

    #: (low, high) where the hypothesis space is one bounded scalar (`set_scalar` sets it):
    #: such a family is fitted by a bounded one-dimensional search instead of Adam
    scalar_bounds: tuple[float, float] | None = None

    def set_scalar(self, value: float) -> None:
        raise NotImplementedError

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(log_init, log_trans, log_obs) as numpy arrays, for fast per-step use."""
        with torch.no_grad():
            return (self.log_init().double().numpy(), self.log_trans().double().numpy(), self.log_obs().double().numpy())


class ObservationWeighting(TabularBeliefModel):
    """A user who may not know what some observations mean.

    For the observations in ``weighted``, the user's weight is
    ``theta * p(o|s) + (1 - theta) * mean_s p(o|s)``, and p_theta(.|s) is that weighting
    renormalised over observations for every state, so each row is a distribution (the
    paper: p_theta(o|s) proportional to theta * p(o|s) for the weighted o). theta = 1 is
    the true model; theta = 0 makes those observations carry no information about the state
    except through the normalisation (seeing one is a little likelier where fewer other
    observations compete). The weighted observations are mixed with their state-marginal,
    as the original code did, rather than only scaled by theta: with the paper's bare
    ``theta * p`` renormalised, theta cancels from every posterior for any theta > 0 (the
    user would learn as much from set (a) at theta = 0.01 as at 1). theta = sigmoid(v).
    The user's dynamics are the true ones mixed with uniform by ``dyn_smoothing``.
    """

    # buffers (register_buffer), declared for the type checker
    _obs: torch.Tensor
    _log_trans: torch.Tensor
    _log_init: torch.Tensor
    _mask: torch.Tensor

    def __init__(
        self,
        obs_prob: np.ndarray,
        trans_prob: np.ndarray,
        init_prob: np.ndarray,
        weighted: np.ndarray,
        theta: float = 0.5,
        dyn_smoothing: float = 0.1,
        obs_floor: float = 1e-9,
    ):
        super().__init__()
        n_states = trans_prob.shape[1]
        trans = (1.0 - dyn_smoothing) * trans_prob + dyn_smoothing / n_states
        self.register_buffer("_obs", torch.as_tensor(obs_prob, dtype=torch.float64))
        self.register_buffer("_log_trans", torch.log(torch.as_tensor(trans, dtype=torch.float64)))
        self.register_buffer("_log_init", torch.log(torch.as_tensor(init_prob, dtype=torch.float64)))
        mask = torch.zeros(obs_prob.shape[1], dtype=torch.bool)
        mask[torch.as_tensor(np.asarray(weighted), dtype=torch.long)] = True
        self.register_buffer("_mask", mask)
        self.obs_floor = obs_floor
        theta = float(np.clip(theta, 1e-9, 1 - 1e-9))
        self.logit = nn.Parameter(torch.tensor(np.log(theta / (1 - theta)), dtype=torch.float64))

    @property
    def theta(self) -> torch.Tensor:
        return torch.sigmoid(self.logit)

    def log_init(self) -> torch.Tensor:
        return self._log_init

    def log_trans(self) -> torch.Tensor:
        return self._log_trans

    def log_obs(self) -> torch.Tensor:
        p = self._obs
        mixed = self.theta * p + (1 - self.theta) * p.mean(dim=0, keepdim=True)
        p = torch.where(self._mask[None, :], mixed, p)
        p = p / p.sum(dim=1, keepdim=True)  # a distribution over observations for every state
        return torch.log(p + self.obs_floor)

    def parameters_dict(self) -> dict:
        return {"theta": float(self.theta.detach())}

    def set_theta(self, theta: float) -> None:
        theta = float(np.clip(theta, 1e-9, 1 - 1e-9))
        with torch.no_grad():
            self.logit.fill_(np.log(theta / (1 - theta)))

    scalar_bounds = (0.0, 1.0)

    def set_scalar(self, value: float) -> None:
        self.set_theta(value)


@dataclass
class Demonstration:
    """One episode of D: the observations the user saw, their actions, and the task's log-policy [S, A]."""

    observations: np.ndarray
    actions: np.ndarray
    log_policy: np.ndarray


@dataclass
class FitResult:
    params: dict
    losses: list[float] = field(default_factory=list)
    iterations: int = 0


def _pad(demos: list[Demonstration]) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    horizon = max(len(d.actions) for d in demos)
    n = len(demos)
    obs = torch.zeros((n, horizon), dtype=torch.long)
    act = torch.zeros((n, horizon), dtype=torch.long)
    mask = torch.zeros((n, horizon), dtype=torch.float64)
    for i, d in enumerate(demos):
        t = len(d.actions)
        obs[i, :t] = torch.as_tensor(np.asarray(d.observations[:t]), dtype=torch.long)
        act[i, :t] = torch.as_tensor(np.asarray(d.actions), dtype=torch.long)
        mask[i, :t] = 1.0
    pol = torch.as_tensor(np.stack([d.log_policy for d in demos]), dtype=torch.float64)
    return obs, act, mask, pol


@dataclass
class PaddedDemos:
    """D as arrays for the likelihood without gradients: observations and actions [B, T]
    (zero past an episode's end), the mask of real steps, and pi(a_t | s) [B, T, S]."""

    obs: np.ndarray
    actions: np.ndarray
    mask: np.ndarray
    action_prob: np.ndarray

    @classmethod
    def of(cls, demos: list[Demonstration]) -> PaddedDemos:
        obs, act, mask, pol = (x.numpy() for x in _pad(demos))
        pol_a = np.take_along_axis(pol, np.broadcast_to(act[:, None, :], (pol.shape[0], pol.shape[1], act.shape[1])), axis=2)
        return cls(obs, act, mask.astype(bool), np.exp(pol_a.transpose(0, 2, 1)))


def sequence_log_likelihood(matrices: tuple[np.ndarray, np.ndarray, np.ndarray], demos: PaddedDemos) -> np.ndarray:
    """Eq. 4 summed over each sequence's steps [B], by the scaled forward filter in numpy:
    the same quantity as `action_log_likelihood` without building a graph (the bounded
    fit evaluates it a few dozen times). ``matrices``: `TabularBeliefModel.matrices`."""
    log_init, log_trans, log_obs = matrices
    trans, obs_p = np.exp(log_trans), np.exp(log_obs)  # [A, S, S'], [S, O]
    n, horizon = demos.obs.shape
    b = np.broadcast_to(np.exp(log_init - log_init.max()), (n, log_init.size)).copy()
    total = np.zeros(n)
    by_action = [[np.flatnonzero(demos.actions[:, t] == a) for a in range(trans.shape[0])] for t in range(horizon - 1)]
    for t in range(horizon):
        if t > 0:
            pred = np.empty_like(b)
            for a, rows in enumerate(by_action[t - 1]):
                if rows.size:
                    pred[rows] = b[rows] @ trans[a]
            b = pred
        b *= obs_p[:, demos.obs[:, t]].T
        b /= b.sum(axis=1, keepdims=True)
        step = np.log(np.einsum("bs,bs->b", b, demos.action_prob[:, t]))
        total += np.where(demos.mask[:, t], step, 0.0)
    return total


def unroll_log_beliefs(model: TabularBeliefModel, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """Eq. 1 over a batch of sequences: log b_t for every t, shape [B, T, S].

    b_t conditions on observations 0..t and actions 0..t-1.
    """
    log_obs = model.log_obs()
    trans = torch.exp(model.log_trans())  # [A, S, S']
    n_actions, n_states = trans.shape[0], trans.shape[1]
    trans_all = trans.permute(1, 0, 2).reshape(n_states, n_actions * n_states)  # [S, A*S']
    rows = torch.arange(obs.shape[0])
    lik = log_obs[:, obs].permute(1, 2, 0)  # [B, T, S]: every step's likelihood in one gather
    b = model.log_init().expand(obs.shape[0], -1)
    out = []
    for t in range(obs.shape[1]):
        if t > 0:
            # predict for every action in one product, keep the one taken (max-shifted for stability)
            m = b.max(dim=-1, keepdim=True).values
            pred = (torch.exp(b - m) @ trans_all).view(-1, n_actions, n_states)[rows, actions[:, t - 1]]
            b = torch.log(pred) + m
        b = torch.log_softmax(b + lik[:, t], dim=-1)
        out.append(b)
    return torch.stack(out, dim=1)


def action_log_likelihood(model: TabularBeliefModel, obs, actions, mask, log_pol) -> torch.Tensor:
    """Sum over steps of Eq. 4: log sum_s pi(a_t|s) b_theta(s | o_0:t, a_0:t-1), per sequence [B]."""
    log_b = unroll_log_beliefs(model, obs, actions)  # [B, T, S]
    pol_a = torch.gather(log_pol, 2, actions[:, None, :].expand(-1, log_pol.shape[1], -1))  # [B, S, T]
    step_ll = torch.logsumexp(log_b + pol_a.transpose(1, 2), dim=-1)  # [B, T]
    return (step_ll * mask).sum(dim=1)


def fit_user_model(
    model: TabularBeliefModel,
    demos: list[Demonstration],
    *,
    lr: float = 5e-2,
    iterations: int = 1000,
    batch_size: int | None = None,
    rel_tol: float = 1e-6,
    param_tol: float = 1e-4,
    seed: int = 0,
    num_threads: int | None = 1,
    method: str = "auto",
) -> FitResult:
    """Maximum-likelihood theta (Eq. 5), by a bounded one-dimensional search where the
    hypothesis space is one scalar (``method`` "bounded", or "auto" for such a model
    without ``batch_size``: `assistant.scalar_fit`, the likelihood by
    `sequence_log_likelihood`), otherwise ("adam") by Adam through the unrolled filter.

    Minimises the mean negative log-likelihood per action over all of D (full batch, so
    the early stop below applies), or over random mini-batches of ``batch_size`` episodes
    (the original code used 32) when one is given and D is larger. The original code used lr 1e-2 for 1000
    iterations; 5e-2 reaches the same optimum in about a quarter of the iterations (measured
    on gridnav), which matters when a participant waits for the refit. Stops early when the
    full-batch loss changes by less than ``rel_tol`` (relative) between iterations, or when
    no interpretable parameter (``parameters_dict``) moves by more than ``param_tol`` in an
    iteration: when the optimum is on the boundary (theta -> 0), Adam keeps pushing the
    logit with steps of about ``lr`` while the loss barely changes, and only the second
    test ends the fit. Torch runs on ``num_threads`` threads meanwhile (see
    `assistant.torch_threads`).
    """
    if method not in ("auto", "adam", "bounded"):
        raise ValueError(f"unknown fit method {method!r}; expected auto, adam or bounded")
    bounded = method == "bounded" or (method == "auto" and model.scalar_bounds is not None and batch_size is None)
    if bounded and model.scalar_bounds is None:
        raise ValueError(f"{type(model).__name__} is not one bounded scalar; use method adam")
    with torch_threads(num_threads):
        if bounded:
            return _fit_bounded(model, demos)
        return _fit(model, demos, lr, iterations, batch_size, rel_tol, param_tol, seed)


def _fit_bounded(model: TabularBeliefModel, demos: list[Demonstration]) -> FitResult:
    """`minimise_scalar` of the mean negative log-likelihood per action over
    ``model.scalar_bounds``; the losses kept are the values tried, in order."""
    if not demos:
        return FitResult(params=model.parameters_dict())
    padded = PaddedDemos.of(demos)
    n_steps = float(padded.mask.sum())
    assert model.scalar_bounds is not None  # fit_user_model refuses a model without them
    lo, hi = model.scalar_bounds

    def nll(x: float) -> float:
        model.set_scalar(x)
        return float(-sequence_log_likelihood(model.matrices(), padded).sum() / n_steps)

    best, losses = minimise_scalar(nll, [lo + g * (hi - lo) for g in UNIT_GRID])
    model.set_scalar(best)
    return FitResult(params=model.parameters_dict(), losses=losses, iterations=len(losses))


def _flat_params(model: TabularBeliefModel) -> np.ndarray:
    values = [v for v in model.parameters_dict().values() if isinstance(v, (int, float))]
    return np.asarray(values, dtype=float)


def _fit(model, demos, lr, iterations, batch_size, rel_tol, param_tol, seed) -> FitResult:
    if not demos:
        return FitResult(params=model.parameters_dict())
    obs, act, mask, pol = _pad(demos)
    n_steps = float(mask.sum())
    gen = torch.Generator().manual_seed(seed)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    losses: list[float] = []
    full_batch = batch_size is None or len(demos) <= batch_size
    before = _flat_params(model)
    idx: slice | torch.Tensor
    for _ in range(iterations):
        if full_batch:
            idx = slice(None)
            denom = n_steps
        else:
            idx = torch.randperm(len(demos), generator=gen)[:batch_size]
            denom = float(mask[idx].sum())
        loss = -action_log_likelihood(model, obs[idx], act[idx], mask[idx], pol[idx]).sum() / denom
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
        if not full_batch:
            continue
        if len(losses) > 1 and abs(losses[-2] - losses[-1]) <= rel_tol * abs(losses[-2]):
            break
        after = _flat_params(model)
        if after.size and np.max(np.abs(after - before)) < param_tol:
            break
        before = after
    return FitResult(params=model.parameters_dict(), losses=losses, iterations=len(losses))
