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


@pytest.fixture(scope="module")
def mnist_weights(tmp_path_factory):
    from domains.mnist.testing import tiny_weights

    return tiny_weights(tmp_path_factory.mktemp("mnist_view"), micro=True)


def _mnist_view(weights, condition, steps, user_model="encoder"):
    plugin = get_plugin("mnist")
    options = plugin.options({"weights": weights, "index": 7, "user_model": user_model, "fit": {"iterations": 1}})
    family = plugin.user_model
    model = family.load(family.initial(options), options)
    assistant = plugin.conditions()[condition].make(AssistantContext(options, np.random.default_rng(0), model))
    env = plugin.make_env(options)
    obs, info = env.reset(seed=0, options=plugin.reset_options(options, False))
    assistant.reset(obs, info)
    for _ in range(steps - 1):
        obs, _, _, _, info = env.step(0)
        assistant.step(0, obs, info)
    beliefs = assistant.beliefs()
    return plugin.draw_beliefs(options, *beliefs, info), beliefs


def test_mnist_belief_view_decodes_both_beliefs_beside_the_rows_shown(mnist_weights):
    first, (own, user) = _mnist_view(mnist_weights, "ase", 1)
    _check_image(first)
    assert own.space == user.space == "encoder" and len(user.seen) == 1
    assert np.isfinite(belief_kl(own, user)) and belief_kl(own, user) > 0
    later, (own5, user5) = _mnist_view(mnist_weights, "ase", 6)
    _check_image(later)
    np.testing.assert_array_equal(own5.mean, own.mean)  # the target: f after the whole digit
    assert len(user5.seen) == 6 and np.any(user5.mean != user.mean)
    assert later.shape == first.shape and np.any(later != first)
    # the picture of a belief is f's decoding of it: a changed belief, a changed picture
    plugin, options = get_plugin("mnist"), get_plugin("mnist").options({"weights": mnist_weights})
    assert np.any(plugin.decode_belief(options, user) != plugin.decode_belief(options, user5))


def test_mnist_f_theta_has_no_decoder_and_the_view_says_so(mnist_weights):
    image, (own, user) = _mnist_view(mnist_weights, "ase", 2, user_model="rnn")
    _check_image(image)
    assert user.space == "f_theta:policy"
    plugin = get_plugin("mnist")
    assert plugin.decode_belief(plugin.options({"weights": mnist_weights}), user) is None
    assert (
        get_plugin("mnist").conditions()["unassisted"].make(AssistantContext(plugin.options({}), np.random.default_rng(0))).beliefs()
        is None
    )


def test_carracing_belief_view_decodes_the_world_models_latent():
    from domains.carracing.testing import tiny_weights

    plugin = get_plugin("carracing")
    options = plugin.options({"weights": tiny_weights(), "delay": 3, "max_steps": 20})
    family = plugin.user_model
    assistant = plugin.conditions()["ase"].make(
        AssistantContext(options, np.random.default_rng(0), family.load(family.initial(options), options))
    )
    env = plugin.make_env(options)
    obs, info = env.reset(seed=0)
    assistant.reset(obs, info)
    images = []
    for _ in range(8):
        obs, _, _, _, info = env.step(0)
        assistant.step(0, obs, info)
        own, user = assistant.beliefs()
        assert own.space == "world_model" and belief_kl(own, user) == 0.0  # the singleton user follows what ASE shows
        images.append(plugin.draw_beliefs(options, own, user, info))
    for image in images:
        _check_image(image)
    assert any(np.any(a != b) for a, b in zip(images, images[1:]))


def test_the_indicator_kinds_default_screen_points_its_needle_at_the_drawn_value():
    from domains.kinds.indicator import Indicator, IndicatorScreen

    dial = Indicator(key="v", low=-1.0, high=1.0, label="pole", drawn=lambda v, options: 0.5 * v)
    frames = {v: IndicatorScreen(dial).frame(v) for v in (-1.0, 0.0, 1.0, 2.0)}
    for f in frames.values():
        _check_image(f)
    assert np.any(frames[-1.0] != frames[1.0]) and np.any(frames[0.0] != frames[1.0])
    np.testing.assert_array_equal(frames[2.0], IndicatorScreen(dial).frame(2.0))
    plain = Indicator(key="v", low=-1.0, high=1.0, label="pole")
    np.testing.assert_array_equal(IndicatorScreen(plain).frame(0.5), frames[1.0])  # drawn at half the shown value
