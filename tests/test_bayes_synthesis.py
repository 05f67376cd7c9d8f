"""The vectorised filter and synthesis agree with plain loops on random small problems."""

import numpy as np
import pytest

from assistant.bayes import filter_step, normalize, predict, update_batch
from assistant.synthesis import argmin_random_tie, kl_divergence, synthesize_observation


def random_problem(rng, n_states=6, n_actions=3, n_obs=5):
    trans = rng.dirichlet(np.ones(n_states), size=(n_actions, n_states))
    obs = rng.dirichlet(np.ones(n_obs), size=n_states)
    obs[rng.random(obs.shape) < 0.2] = 0.0  # some impossible observations
    obs[:, 0] += 1e-3  # keep every state able to emit something
    obs /= obs.sum(1, keepdims=True)
    prior = rng.dirichlet(np.ones(n_states))
    return trans, obs, prior


def brute_force_posterior(prior, trans_a, obs_col):
    n = len(prior)
    pred = [sum(trans_a[s, s2] * prior[s] for s in range(n)) for s2 in range(n)]
    unnorm = [obs_col[s2] * pred[s2] for s2 in range(n)]
    z = sum(unnorm)
    return [u / z for u in unnorm] if z > 0 else [0.0] * n


@pytest.mark.parametrize("seed", range(20))
def test_filter_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    trans, obs, prior = random_problem(rng)
    with np.errstate(divide="ignore"):
        log_trans, log_obs, log_prior = np.log(trans), np.log(obs), np.log(prior)
    a = int(rng.integers(trans.shape[0]))
    for o in range(obs.shape[1]):
        expected = brute_force_posterior(prior, trans[a], obs[:, o])
        got = np.exp(filter_step(log_prior, log_trans, a, log_obs, o))
        np.testing.assert_allclose(got, expected, atol=1e-12)
    # the batched update gives every candidate's posterior at once, identical to one-at-a-time
    pred = predict(log_prior, log_trans[a])
    batch = update_batch(pred, log_obs)
    for o in range(obs.shape[1]):
        np.testing.assert_allclose(np.exp(batch[o]), brute_force_posterior(prior, trans[a], obs[:, o]), atol=1e-12)


def brute_force_kl(p, q):
    total = 0.0
    for pi, qi in zip(p, q):
        if pi > 0:
            total += pi * (np.log(pi) - np.log(qi)) if qi > 0 else np.inf
    return total


@pytest.mark.parametrize("seed", range(20))
def test_synthesis_matches_brute_force(seed):
    rng = np.random.default_rng(100 + seed)
    trans, obs, prior = random_problem(rng)
    _, user_obs, user_prior = random_problem(rng)
    target = rng.dirichlet(np.ones(len(prior)) * 0.5)
    with np.errstate(divide="ignore"):
        log_target, log_user_prior, log_user_obs = np.log(target), np.log(user_prior), np.log(user_obs)
    chosen, posterior, scores = synthesize_observation(log_target, log_user_prior, log_user_obs, np.random.default_rng(0))
    brute = []
    for o in range(user_obs.shape[1]):
        post = np.asarray(user_prior) * user_obs[:, o]
        post = post / post.sum()
        brute.append(brute_force_kl(target, post))
    brute = np.asarray(brute)
    np.testing.assert_allclose(scores, brute, rtol=1e-9, atol=1e-12)
    assert np.isclose(brute[chosen], np.min(brute))
    np.testing.assert_allclose(np.exp(posterior), user_prior * user_obs[:, chosen] / (user_prior * user_obs[:, chosen]).sum(), atol=1e-12)


def test_candidates_restrict_the_choice():
    rng = np.random.default_rng(3)
    _, obs, prior = random_problem(rng)
    log_obs, log_prior = np.log(obs + 1e-12), np.log(prior)
    target = normalize(np.log(rng.dirichlet(np.ones(len(prior)))))
    chosen, _, scores = synthesize_observation(target, log_prior, log_obs, rng, candidates=np.array([1, 3]))
    assert chosen in (1, 3) and scores.shape == (2,)


def test_ties_are_broken_by_the_seeded_generator():
    scores = np.array([1.0, 0.5, 0.5, 2.0, 0.5])
    picks = {argmin_random_tie(scores, np.random.default_rng(s)) for s in range(50)}
    assert picks == {1, 2, 4}
    again = [argmin_random_tie(scores, np.random.default_rng(7)) for _ in range(3)]
    assert len(set(again)) == 1


def test_kl_is_zero_for_identical_beliefs_and_infinite_off_support():
    with np.errstate(divide="ignore"):
        p = normalize(np.log(np.array([0.5, 0.5, 0.0])))
    assert kl_divergence(p, p[None])[0] == pytest.approx(0.0)
    with np.errstate(divide="ignore"):
        q = np.log(np.array([[1.0, 0.0, 0.0]]))
    assert np.isinf(kl_divergence(p, q)[0])
