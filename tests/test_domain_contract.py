"""The domain contract (`domains.base.DomainPlugin`), checked on every registered domain.

A new domain must add its small test options to ``CASES`` (the first test fails until it
does); everything else here runs unchanged on it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env

from assistant.loop import run_episode
from domains.base import AssistantContext, Controls, Demo, DomainPlugin, ModelVersion
from domains.registry import available_domains, get_plugin
from sessions.protocol import ProtocolError, parse_protocol
from sessions.run.replay import replay
from sessions.run.runner import Study
from sessions.run.simulate import run_participants
from sessions.store import Store


def _mnist_options(tmp_path) -> dict:
    from domains.mnist.testing import tiny_weights

    return {"weights": tiny_weights(tmp_path, micro=True), "user_model": "rnn", "fit": {"iterations": 5}}


def _carracing_options(tmp_path) -> dict:
    from domains.carracing.testing import tiny_weights

    return {"weights": tiny_weights(), "max_steps": 12, "delay": 2}


# domain -> small options for tests (tiny networks, short fits)
CASES = {
    "gridnav": lambda tmp_path: {"fit": {"iterations": 20}},
    "lander": lambda tmp_path: {"fit": {"iterations": 20}, "max_steps": 40},
    "mnist": _mnist_options,
    "indoor": lambda tmp_path: {"max_steps": 30, "user_model": "fit"},
    "carracing": _carracing_options,
}
DOMAINS = available_domains()


@pytest.fixture(scope="module")
def weights_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("weights")


@pytest.fixture(params=DOMAINS)
def case(request, weights_dir):
    plugin: DomainPlugin = get_plugin(request.param)
    return plugin, plugin.options(CASES[request.param](weights_dir))


def test_every_domain_has_a_case():
    assert set(DOMAINS) == set(CASES), "add the new domain's test options to CASES"


def _user(plugin, options, seed):
    users = plugin.simulated_users()
    spec = users[plugin.default_user]
    return spec.make(options, spec.Options(), np.random.default_rng(seed))


def _episode(plugin, options, condition, seed, user_model=None):
    cond = plugin.conditions()[condition]
    if cond.learns and user_model is None:
        family = plugin.user_model
        user_model = family.load(family.initial(options), options)
    assistant = cond.make(AssistantContext(options, np.random.default_rng(seed), user_model if cond.learns else None))
    env = plugin.make_env(options)
    try:
        return run_episode(
            env, assistant, _user(plugin, options, seed), seed=seed, options=plugin.reset_options(options, False), measure=plugin.measures
        )
    finally:
        env.close()


def test_plugin_declares_its_parts(case):
    plugin, options = case
    assert plugin.name in DOMAINS and plugin.description and plugin.controls.keys
    assert plugin.default_user in plugin.simulated_users()
    assert "unassisted" in plugin.conditions() and plugin.learning_conditions()
    assert plugin.simulation is not None and plugin.simulation.protocol


def test_env_passes_gymnasium_check(case):
    plugin, options = case
    env = plugin.make_env(options)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_same_seeds_same_episode(case):
    plugin, options = case
    for condition in plugin.conditions():
        a, b = (_episode(plugin, options, condition, seed=5) for _ in range(2))
        assert json.dumps(plugin.codec.encode(a.shown)) == json.dumps(plugin.codec.encode(b.shown)), condition
        assert a.actions == b.actions and a.task == b.task


def test_measures_are_json_and_episode_measures_are_numbers(case):
    plugin, options = case
    ep = _episode(plugin, options, "unassisted", seed=2)
    steps = [json.loads(json.dumps(s.measures)) for s in ep.steps]
    summary = plugin.episode_measures(steps)
    assert summary and all(isinstance(v, float) for v in summary.values()), summary


def test_codec_round_trips_what_is_shown(case):
    plugin, options = case
    ep = _episode(plugin, options, "unassisted", seed=4)
    for shown in ep.shown[:5]:
        stored = json.loads(json.dumps(plugin.codec.encode(shown)))
        assert plugin.codec.same(stored, shown)
        assert plugin.codec.same(json.loads(json.dumps(plugin.codec.encode(plugin.codec.decode(stored)))), shown)


def test_frames_are_rgb_uint8(case):
    plugin, options = case
    env = plugin.make_env(options)
    obs, info = env.reset(seed=1, options=plugin.reset_options(options, True))
    screen = plugin.make_screen(options, practice=True)
    screen.bind(env)
    screen.reset(info.get("task"))
    assistant = plugin.conditions()["unassisted"].make(AssistantContext(options, np.random.default_rng(0)))
    frame = np.asarray(screen.frame(assistant.reset(obs, info)))
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and min(frame.shape[:2]) >= 64
    env.close()


def test_fit_store_load_round_trip(case, tmp_path):
    plugin, options = case
    family = plugin.user_model
    demos = []
    for seed in range(3):
        ep = _episode(plugin, options, "unassisted", seed=seed)
        demos.append(Demo([plugin.codec.decode(json.loads(json.dumps(plugin.codec.encode(o)))) for o in ep.shown], ep.actions, ep.task))
    version = family.fit(demos, options, seed=1)
    assert isinstance(version, ModelVersion)
    store = Store(tmp_path / "s.sqlite")
    study = store.ensure_study("t", plugin.name, 0, "{}")
    vid = store.add_model_version(study, None, version, [], 0.0)
    back = store.read.load_model_version(vid)
    assert back.params == json.loads(json.dumps(version.params)) and back.sha256 == version.sha256
    # the loaded version drives the learning condition exactly as the fitted one does
    direct = _episode(plugin, options, plugin.learning_conditions()[0], seed=9, user_model=family.load(version, options))
    stored = _episode(plugin, options, plugin.learning_conditions()[0], seed=9, user_model=family.load(back, options))
    assert json.dumps(plugin.codec.encode(direct.shown)) == json.dumps(plugin.codec.encode(stored.shown))
    store.close()


def test_two_episode_dry_run_replays_exactly(case, tmp_path):
    """A baseline episode, a fit on it, an ASE episode with the fitted version: replay
    reproduces every shown observation from the store alone."""
    plugin, options = case
    learner = plugin.learning_conditions()[0]
    data = {
        "name": f"contract-{plugin.name}",
        "domain": plugin.name,
        "seed": 3,
        "instructions": "go",
        "options": json.loads(options.model_dump_json()),
        "blocks": [
            {"name": "base", "conditions": ["unassisted"], "episodes": 1},
            {"name": "learn", "conditions": [learner], "episodes": 1, "retrain": {"data_blocks": ["base"]}},
        ],
    }
    protocol = parse_protocol(yaml.safe_dump(data))
    store = Store(tmp_path / "dry.sqlite")
    study = Study(protocol, store)
    try:
        run_participants(study, 1, progress=False)
    finally:
        study.retrainer.shutdown()
    eps = store.read.episodes(status="finished")
    assert len(eps) == 2 and eps[1]["model_version_id"] is not None
    results = replay(store.read)
    assert len(results) == 2 and all(r.ok for r in results), [(r.mismatches, r.error) for r in results]
    store.close()


def test_unknown_option_refused_by_protocol_check(case):
    plugin, _ = case
    text = (
        f"name: t\ndomain: {plugin.name}\ninstructions: go\noptions: {{warp_speed: 9}}\n"
        "blocks:\n  - name: a\n    conditions: [unassisted]\n    episodes: 1\n"
    )
    with pytest.raises(ProtocolError) as err:
        parse_protocol(text, "p.yaml")
    assert any("options.warp_speed" in line for line in err.value.errors), err.value.errors


def test_real_time_controls_need_a_rate():
    with pytest.raises(ValueError, match="realtime=True needs rate_hz"):
        Controls(keys={"a": 0}, legend={}, realtime=True)
    assert Controls(keys={"a": 0}, legend={}, realtime=True, rate_hz=15).rate_hz == 15


def test_a_domain_without_a_sweep_is_named_in_one_line():
    from sessions.run.sweep import sweep_command_of

    with pytest.raises(ValueError, match="^domain 'gridnav' has no sweep$"):
        sweep_command_of(get_plugin("gridnav"))
    assert sweep_command_of(get_plugin("carracing")) is get_plugin("carracing").sweep_command
