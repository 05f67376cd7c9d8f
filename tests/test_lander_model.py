"""The logistic perception model, its fit (assistant/perception.py) and the lander's hard-coded policy."""

import math

import numpy as np
import pytest
import torch

from assistant.perception import LogisticPerception, PerceptionASE, ShowFeature, class_weights, fit_perception_model
from domains.lander.actions import LEFT, NOOP, RIGHT
from domains.lander.user_model import (
    N_ACTIONS,
    POLICY_THRESHOLD,
    ThrusterPolicy,
    exaggeration_ratio,
    hard_policy,
    perceived_at,
    true_angle,
    user_model,
)


def test_default_model_perceives_what_is_shown():
    m = user_model()
    assert m.parameters_dict()["theta"] == pytest.approx([0.0, 2 / math.pi])
    x = np.linspace(-0.5, 0.5, 11)
    np.testing.assert_allclose(m.perceive(x), x, rtol=0.01)  # the logistic saturates slowly
    np.testing.assert_allclose(m.inverse(x), x, rtol=0.01)


def test_inverse_is_analytic_and_clipped():
    m = LogisticPerception(-math.pi, math.pi, theta=(0.1, 0.35))
    x = np.linspace(-2.0, 2.0, 41)
    np.testing.assert_allclose(m.inverse(m.perceive(x)), x, atol=1e-9)
    # a user who perceives about half: ASE shows about double
    half = LogisticPerception(-math.pi, math.pi, theta=(0.0, 1 / math.pi))
    assert half.inverse(0.1) == pytest.approx(0.2, rel=0.01)
    # targets the model cannot reach within [-pi, pi] are shown at the ends
    weak = LogisticPerception(-math.pi, math.pi, theta=(0.0, 0.1))
    assert weak.inverse(3.0) == pytest.approx(math.pi) and weak.inverse(-3.0) == pytest.approx(-math.pi)
    assert LogisticPerception(-1, 1, theta=(0.0, 0.0)).inverse(0.3) == pytest.approx(0.3)


def test_policy_counters_the_perceived_tilt():
    pol = ThrusterPolicy()
    logp = pol(torch.tensor([0.0, 0.3, -0.3], dtype=torch.float64))
    np.testing.assert_allclose(torch.exp(logp).sum(-1).detach().numpy(), 1.0, atol=1e-12)
    assert logp.argmax(-1).tolist() == [NOOP, RIGHT, LEFT]
    assert [hard_policy(x) for x in (0.0, 0.3, -0.3, POLICY_THRESHOLD * 0.9)] == [NOOP, RIGHT, LEFT, NOOP]
    assert set(pol.parameters_dict()) == {"threshold", "temperature", "lapse"}


def test_class_weights_balance_the_actions():
    a = np.array([0] * 90 + [1] * 4 + [2] * 6)
    w = class_weights(a, 3)[a]
    assert w.sum() == pytest.approx(1.0)
    assert [w[a == k].sum() for k in range(3)] == pytest.approx([1 / 3] * 3)
    assert class_weights(np.array([0, 0, 2]), 3)[1] == 0.0


def _synthetic(theta, n, seed):
    """Actions drawn from the model's own policy (well specified), mostly no-ops as in play."""
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    shown = rng.normal(0.0, 0.12, size=n)
    truth = LogisticPerception(-math.pi, math.pi, theta=theta)
    with torch.no_grad():
        p = torch.exp(ThrusterPolicy(temperature=0.01, lapse=0.02)(truth(torch.as_tensor(shown))))
    return shown, torch.multinomial(p, 1, generator=gen).squeeze(1).numpy()


@pytest.mark.parametrize("theta", [(0.0, 1 / math.pi), (0.06, 2 / math.pi), (-0.03, 1.0)])
def test_fit_recovers_theta_from_actions(theta):
    shown, actions = _synthetic(theta, 3000, seed=1)
    m, pol = user_model(), ThrusterPolicy()
    fit = fit_perception_model(m, pol, shown, actions, n_actions=N_ACTIONS, lr=5e-2, iterations=2000)
    got = m.parameters_dict()["theta"]
    assert got[0] == pytest.approx(theta[0], abs=0.01)
    assert got[1] == pytest.approx(theta[1], rel=0.05)
    assert fit.losses[-1] < fit.losses[0] and fit.iterations < 2000


def test_class_balancing_without_logit_adjustment_would_bias_theta():
    theta = (0.0, 1 / math.pi)
    shown, actions = _synthetic(theta, 3000, seed=2)
    assert np.mean(actions == NOOP) > 0.5
    errors = {}
    for adjusted in (True, False):
        m = user_model()
        fit_perception_model(m, ThrusterPolicy(), shown, actions, n_actions=N_ACTIONS, lr=5e-2, logit_adjusted=adjusted)
        errors[adjusted] = abs(m.parameters_dict()["theta"][1] - theta[1])
    assert errors[True] < 0.02 < errors[False]


def test_minibatch_fit_and_bad_input():
    shown, actions = _synthetic((0.0, 0.5), 2000, seed=3)
    m = user_model()
    fit = fit_perception_model(m, ThrusterPolicy(), shown, actions, n_actions=N_ACTIONS, lr=1e-2, iterations=1500, batch_size=256)
    assert fit.iterations == 1500 and m.parameters_dict()["theta"][1] == pytest.approx(0.5, rel=0.15)
    with pytest.raises(ValueError):
        fit_perception_model(m, ThrusterPolicy(), [0.1, 0.2], [0], n_actions=N_ACTIONS)
    with pytest.raises(ValueError):
        fit_perception_model(m, ThrusterPolicy(), [0.1], [5], n_actions=N_ACTIONS)
    assert fit_perception_model(m, ThrusterPolicy(), [], [], n_actions=N_ACTIONS).iterations == 0


def test_perceived_at_matches_the_model():
    theta = (0.06, 0.5)
    for x in (-0.4, 0.0, 0.25):
        assert perceived_at(theta, x) == pytest.approx(float(user_model(theta).perceive(x)), abs=1e-12)


def test_ase_shows_the_inverse_of_the_model_it_is_given():
    info = {"angle": 0.1}
    assert true_angle(None, info) == 0.1 and ShowFeature(true_angle).step(NOOP, None, info) == 0.1
    ase = PerceptionASE(user_model(), true_angle)
    assert ase.name == "ase" and ase.reset(None, info) == pytest.approx(0.1, abs=1e-3)  # b_init: shows the truth
    half = PerceptionASE(user_model((0.0, 1 / math.pi)), true_angle, name="half")
    assert half.step(NOOP, None, info) == pytest.approx(0.2, rel=0.01) and half.show(0.0) == pytest.approx(0.0, abs=1e-12)
    assert abs(half.step(NOOP, None, {"angle": 3.1})) <= math.pi
    t0 = math.log((math.pi + 0.1) / (math.pi - 0.1))  # perceives +0.1 when shown 0
    assert perceived_at((t0, 2 / math.pi), 0.0) == pytest.approx(0.1)
    shifted = PerceptionASE(user_model((t0, 2 / math.pi)), true_angle)
    assert shifted.show(0.0) == pytest.approx(-0.1, abs=0.005)


def test_fit_reports_progress():
    shown, actions = _synthetic((0.0, 1 / math.pi), 500, seed=5)
    seen = []
    fit = fit_perception_model(
        user_model(),
        ThrusterPolicy(),
        shown,
        actions,
        n_actions=N_ACTIONS,
        lr=5e-2,
        iterations=250,
        rel_tol=0.0,
        progress=lambda f, m: seen.append((f, m)),
    )
    assert fit.iterations == 250 and [f for f, _ in seen] == [0.4, 0.8] and "loss" in seen[0][1]


def test_exaggeration_ratio():
    t = np.linspace(-0.3, 0.3, 61)
    assert exaggeration_ratio(t, 2 * t) == pytest.approx(2.0)
    assert exaggeration_ratio(t, np.where(np.abs(t) < 0.2, t, 5 * t)) == pytest.approx(1.0)
    assert math.isnan(exaggeration_ratio([0.5], [0.5]))
