"""The one KL per kind of belief (`assistant.divergence`) against the textbook formulas."""

import numpy as np
import pytest
import torch

from assistant.divergence import DiagonalGaussian, belief_kl, categorical_kl, gaussian_kl


def test_categorical_kl_broadcasts_one_p_against_many_q():
    rng = np.random.default_rng(0)
    p, q = rng.dirichlet(np.ones(5)), rng.dirichlet(np.ones(5), size=(2, 3))
    got = categorical_kl(np.log(p)[None, None, :], np.log(q))
    assert got.shape == (2, 3)
    np.testing.assert_allclose(got, np.sum(p * (np.log(p) - np.log(q)), axis=-1), rtol=1e-12)


def test_gaussian_kl_against_the_closed_form_and_the_standard_normal():
    rng = np.random.default_rng(1)
    mu_p, mu_q, lv_p, lv_q = rng.normal(size=(4, 6))
    var_p, var_q = np.exp(lv_p), np.exp(lv_q)
    expected = np.sum(np.log(np.sqrt(var_q / var_p)) + (var_p + (mu_p - mu_q) ** 2) / (2 * var_q) - 0.5)
    assert gaussian_kl(mu_p, lv_p, mu_q, lv_q) == pytest.approx(expected, rel=1e-12)
    assert gaussian_kl(mu_p, lv_p) == pytest.approx(gaussian_kl(mu_p, lv_p, np.zeros(6), np.zeros(6)), rel=1e-12)
    assert gaussian_kl(mu_p, lv_p, mu_p, lv_p) == pytest.approx(0.0, abs=1e-12)


def test_gaussian_kl_keeps_torch_gradients():
    mu = torch.zeros(2, 3, requires_grad=True)
    lv = torch.zeros(2, 3, requires_grad=True)
    kl = gaussian_kl(mu + 1.0, lv)
    assert kl.shape == (2,) and torch.allclose(kl, torch.full((2,), 1.5))
    kl.sum().backward()
    assert torch.allclose(mu.grad, torch.ones(2, 3))


def test_belief_kl_reads_either_kind():
    a = DiagonalGaussian(np.zeros(3), np.zeros(3))
    b = DiagonalGaussian(np.ones(3), np.zeros(3))
    assert belief_kl(a, b) == pytest.approx(1.5)  # half the squared distance at unit variance
    assert belief_kl(np.log([0.5, 0.5]), np.log([0.25, 0.75])) == pytest.approx(0.5 * np.log(2) + 0.5 * np.log(2 / 3))
