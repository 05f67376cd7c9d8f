"""Soft Q-iteration against a brute-force recursion, and the torch filter against numpy."""

import numpy as np
import pytest
import torch
from scipy.special import logsumexp

from assistant.bayes import filter_step
from assistant.soft_q import log_policy, soft_q_iteration
from assistant.user_model import (
    Demonstration,
    ObservationWeighting,
    PaddedDemos,
    _pad,
    action_log_likelihood,
    fit_user_model,
    sequence_log_likelihood,
    unroll_log_beliefs,
)


@pytest.mark.parametrize("seed", range(5))
def test_soft_q_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    n_a, n_s, horizon = 3, 5, 4
    trans = rng.dirichlet(np.ones(n_s), size=(n_a, n_s))
    rewards = rng.normal(size=(2, n_s))
    q = soft_q_iteration(trans, rewards, horizon)
    for g in range(2):
        v = np.zeros(n_s)
        for _ in range(horizon):
            qq = np.array([[sum(trans[a, s, s2] * (rewards[g, s2] + v[s2]) for s2 in range(n_s)) for a in range(n_a)] for s in range(n_s)])
            v = np.array([logsumexp(qq[s]) for s in range(n_s)])
        np.testing.assert_allclose(q[g], qq, rtol=1e-10)
    lp = log_policy(q)
    np.testing.assert_allclose(np.exp(lp).sum(-1), 1.0)


def small_model(rng, theta=0.4):
    n_s, n_a, n_o = 6, 2, 5
    trans = rng.dirichlet(np.ones(n_s), size=(n_a, n_s))
    obs = rng.dirichlet(np.ones(n_o), size=n_s)
    init = np.full(n_s, 1 / n_s)
    return ObservationWeighting(obs, trans, init, weighted=np.array([0, 2]), theta=theta, dyn_smoothing=0.1)


def test_torch_unroll_matches_numpy_filter():
    rng = np.random.default_rng(0)
    model = small_model(rng)
    log_init, log_trans, log_obs = model.matrices()
    obs = rng.integers(0, 5, size=(3, 7))
    act = rng.integers(0, 2, size=(3, 7))
    got = unroll_log_beliefs(model, torch.as_tensor(obs), torch.as_tensor(act)).detach().numpy()
    for b in range(3):
        belief = None
        for t in range(7):
            belief = filter_step(log_init if belief is None else belief, log_trans, None if t == 0 else act[b, t - 1], log_obs, obs[b, t])
            np.testing.assert_allclose(got[b, t], belief, atol=1e-10)


def test_theta_weights_only_the_named_observations():
    rng = np.random.default_rng(1)
    model = small_model(rng, theta=1.0)
    full = model.log_obs().detach().numpy()
    model.set_theta(0.0)
    blind = model.log_obs().detach().numpy()
    # every row is a distribution (the weighting is renormalised per state, as in the paper)
    np.testing.assert_allclose(np.exp(blind).sum(axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.exp(full).sum(axis=1), 1.0, atol=1e-6)
    # unnamed observations keep their odds within each state (only the state's normaliser changes)
    shift = full[:, [1, 3, 4]] - blind[:, [1, 3, 4]]
    assert np.ptp(shift, axis=1).max() < 1e-6
    # named ones carry nothing but the normaliser: their odds against each other are the same in every state
    assert np.ptp(blind[:, 0] - blind[:, 2]) < 1e-6 and np.ptp(full[:, 0] - full[:, 2]) > 1e-2


def test_likelihood_gradient_flows_to_theta():
    rng = np.random.default_rng(2)
    model = small_model(rng)
    obs = torch.as_tensor(rng.integers(0, 5, size=(2, 4)))
    act = torch.as_tensor(rng.integers(0, 2, size=(2, 4)))
    pol = torch.as_tensor(np.log(rng.dirichlet(np.ones(2), size=(2, 6))))
    ll = action_log_likelihood(model, obs, act, torch.ones(2, 4, dtype=torch.float64), pol).sum()
    ll.backward()
    assert model.logit.grad is not None and torch.isfinite(model.logit.grad)


def test_numpy_likelihood_matches_the_torch_one():
    rng = np.random.default_rng(3)
    model = small_model(rng, theta=0.3)
    demos = [
        Demonstration(rng.integers(0, 5, size=t), rng.integers(0, 2, size=t), np.log(rng.dirichlet(np.ones(2), size=6))) for t in (7, 3, 5)
    ]  # ragged: padding must not count
    torch_ll = action_log_likelihood(model, *_pad(demos)).detach().numpy()
    np.testing.assert_allclose(sequence_log_likelihood(model.matrices(), PaddedDemos.of(demos)), torch_ll, rtol=1e-10)


@pytest.mark.parametrize("user_theta", [0.0, 0.35, 0.8])
def test_the_bounded_fit_finds_the_optimum_adam_approaches(user_theta):
    """Both fits of Eq. 5 on gridnav data from users of three thetas (one at the
    boundary): the bounded search is at least as likely as Adam's answer and close to it."""
    from assistant.loop import run_episode
    from domains.base import AssistantContext
    from domains.gridnav.user_model import models_of
    from domains.registry import get_plugin

    plugin = get_plugin("gridnav")
    options = plugin.options({"dyn_smoothing": 0.2})
    models, conds, users = models_of(options), plugin.conditions(), plugin.simulated_users()["bayes"]
    initial = plugin.user_model.load(plugin.user_model.initial(options), options)
    env = plugin.make_env(options)
    data = []
    for i in range(30):
        user = users.make(options, users.Options(theta=user_theta), np.random.default_rng(100 + i))
        cond = conds["unassisted" if i % 2 else "naive_ase"]
        ep = run_episode(
            env, cond.make(AssistantContext(options, np.random.default_rng(i), initial if cond.learns else None)), user, seed=i
        )
        data.append(Demonstration(np.asarray(ep.shown), np.asarray(ep.actions), models.log_policies[int(ep.task)]))
    padded = PaddedDemos.of(data)

    def nll(theta):
        return -sequence_log_likelihood(models.user_model(theta).matrices(), padded).sum()

    adam = fit_user_model(models.user_model(0.5), data, method="adam").params["theta"]
    fast = fit_user_model(models.user_model(0.5), data).params["theta"]
    assert nll(fast) <= nll(adam) + 1e-6
    assert abs(fast - adam) < 0.03
    assert abs(fast - user_theta) < 0.3  # and it is about the user's


def test_fit_method_is_checked():
    model = small_model(np.random.default_rng(0))
    with pytest.raises(ValueError, match="unknown fit method"):
        fit_user_model(model, [], method="newton")
