"""The experimenter's live belief view of the indicator and latent kinds: `draw_beliefs` on
real steps of the shipped domains gives a picture that shows the belief (not blank, and
different when the belief differs)."""

import numpy as np
import pytest

from assistant.divergence import belief_kl
from domains.base import AssistantContext, ModelVersion
from domains.registry import get_plugin


def _check_image(image):
    assert isinstance(image, np.ndarray) and image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.shape[0] >= 100 and image.shape[1] >= 200
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 20  # drawn, not a flat canvas


def _lander_view(theta, seed=3, steps=40):
    plugin = get_plugin("lander")
    options = plugin.options({})
    family = plugin.user_model
    model = family.load(ModelVersion({**family.initial(options).params, "theta": list(theta)}), options)
    assistant = plugin.conditions()["ase"].make(AssistantContext(options, np.random.default_rng(0), model))
    env = plugin.make_env(options)
    obs, info = env.reset(seed=seed)
    assistant.reset(obs, info)
    for _ in range(steps):
        obs, _, done, _, info = env.step(0)
        assistant.step(0, obs, info)
    beliefs = assistant.beliefs()
    return plugin.draw_beliefs(options, *beliefs, info), beliefs, info


def test_lander_belief_view_shows_the_predicted_perception():
    identity, (own, user), info = _lander_view((0.0, 2 / np.pi))
    _check_image(identity)
    assert own.marks["true"] == pytest.approx(info["angle"])
    assert np.exp(user.log_p).sum() == pytest.approx(1.0)
    assert np.isfinite(belief_kl(own, user))
    half, (_, half_user), _ = _lander_view((0.0, 1 / np.pi))  # a user who perceives half: ASE shows twice the tilt
    _check_image(half)
    assert half_user.marks["shown"] != pytest.approx(user.marks["shown"])
    assert identity.shape == half.shape and np.any(identity != half)


def test_conditions_without_beliefs_give_none():
    plugin = get_plugin("lander")
    options = plugin.options({})
    assert plugin.conditions()["unassisted"].make(AssistantContext(options, np.random.default_rng(0))).beliefs() is None
