"""Every registered ``ase/`` env passes gymnasium's and Stable-Baselines3's env checkers,
without a warning from either (a warning there is a space or dtype an RL library trips on)."""

import warnings

import gymnasium
import pytest
from gymnasium.utils.env_checker import check_env as gymnasium_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import domains
from domains.registry import available_domains

ENV_IDS = sorted(domains.get_plugin(name).env_id for name in available_domains())


def test_every_domain_env_is_registered():
    assert len(ENV_IDS) >= 5
    assert all(env_id.startswith("ase/") and env_id in gymnasium.registry for env_id in ENV_IDS)


def _render_mode(env_id: str) -> str | None:
    modes = gymnasium.spec(env_id).make().metadata.get("render_modes", [])
    return "rgb_array" if "rgb_array" in modes else None


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env(env_id):
    env = gymnasium.make(env_id, render_mode=_render_mode(env_id))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gymnasium_check_env(env.unwrapped)  # with render_mode set, it checks render() too
    env.close()
    assert not [str(w.message) for w in caught]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_stable_baselines3_check_env(env_id):
    env = gymnasium.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(env, warn=True)
    env.close()
    assert not [str(w.message) for w in caught]
