"""The lander's plugin (`domains.base.DomainPlugin`): options, conditions, the user-model
family, simulated users, measures, the screen and the simulation's protocol edits.

The method itself is checked here without the session pipeline too: the family is fitted
on episodes run with `assistant.loop.run_episode` and a simulated user, and ASE built from
that version (and, as an ablation, from the initial one) plays paired starts.
"""

import copy
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydantic import ValidationError
from scipy import stats

from assistant.loop import run_episode
from assistant.perception import LogisticPerception, PerceptionASE, ShowFeature
from domains.base import AssistantContext, Demo, DomainPlugin, ModelVersion, Screen
from domains.lander.env import TiltLanderEnv
from domains.lander.plugin import PLUGIN, LanderOptions
from domains.lander.render import render_screen
from domains.lander.user_model import LanderFamily, exaggeration_ratio
from domains.lander.users import LAPSE, NOISE_SD, OFFSET, TiltUser, simulated_user
from domains.registry import get_plugin
from sessions.run.simulate import configure_simulation, simulation_parser, simulation_values

ROOT = Path(__file__).resolve().parent.parent
OPTIONS = PLUGIN.options({"dead_zone": 0.0})  # no display dead zone: the half/offset/unbiased users stay in ASE's family


def _ctx(model=None, seed=0):
    return AssistantContext(OPTIONS, np.random.default_rng(seed), model)


def _episodes(condition, user, seeds, model=None, user_seed=0):
    env, rng = PLUGIN.make_env(OPTIONS), np.random.default_rng(user_seed)
    out = []
    for s in seeds:
        assistant = PLUGIN.conditions()[condition].make(_ctx(model))
        out.append(
            run_episode(env, assistant, user_for(user, rng), seed=s, measure=PLUGIN.measures, options=PLUGIN.reset_options(OPTIONS, False))
        )
    return out


def user_for(name, rng, **options):
    spec = PLUGIN.simulated_users()[name]
    return spec.make(OPTIONS, spec.Options(**options), rng)


def _summary(ep):
    return PLUGIN.episode_measures([s.measures for s in ep.steps])


@pytest.fixture(scope="module")
def half_demos():
    eps = _episodes("unassisted", "half", range(100, 110))
    return [Demo(e.shown, e.actions, None) for e in eps]


def test_registered_plugin_and_light_import():
    assert get_plugin("lander") is PLUGIN and isinstance(PLUGIN, DomainPlugin)
    assert PLUGIN.env_id == "ase/TiltLander-v0" and PLUGIN.default_user == "half"
    assert PLUGIN.condition_names() == ("unassisted", "ase") and PLUGIN.learning_conditions() == ("ase",)
    assert PLUGIN.simulation.protocol == "lander_sim" and (ROOT / "protocols" / "lander_sim.yaml").exists()
    code = (
        "import sys, domains.lander, domains.lander.plugin as p; from sessions.run.simulate import simulation_parser; "
        "simulation_parser(p.PLUGIN); p.PLUGIN.simulated_users(); p.PLUGIN.options({}); "
        "print(sorted(m for m in ('Box2D', 'torch', 'PIL') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert out.strip() == "[]"


def test_options_refuse_unknown_keys_and_loose_types():
    o = PLUGIN.options({"scale": 0.5, "fit": {"iterations": 300}})
    assert isinstance(o, LanderOptions) and o.scale == 0.5 and o.fit.iterations == 300 and o.fit.lr == 5e-2
    assert PLUGIN.options(o) is o and OPTIONS.max_steps == 150 and PLUGIN.options({}).dead_zone == 0.1  # the original's
    for bad in (
        {"scael": 1.0},
        {"fit": {"lr": 0.1, "momentum": 0.9}},
        {"fit": {"iterations": 2.0}},
        {"max_steps": "150"},
        {"scale": 0},
        {"dead_zone": -0.1},
    ):
        with pytest.raises(ValidationError):
            PLUGIN.options(bad)


def test_env_reset_options_and_screen():
    assert PLUGIN.reset_options(OPTIONS, True) == {"practice": True} and PLUGIN.reset_options(OPTIONS, False) is None
    env = PLUGIN.make_env(PLUGIN.options({"max_steps": 20}))
    assert isinstance(env, TiltLanderEnv) and env.max_steps == 20
    env.reset(seed=0, options=PLUGIN.reset_options(OPTIONS, True))
    assert env.practice
    screen = PLUGIN.make_screen(OPTIONS, True)
    assert isinstance(screen, Screen)
    with pytest.raises(RuntimeError):
        screen.frame(0.1)
    screen.bind(env)
    screen.reset(None)
    np.testing.assert_array_equal(screen.frame(0.1), render_screen(env, 0.1, practice=True))
    small = PLUGIN.make_screen(PLUGIN.options({"scale": 0.5, "dead_zone": 0.1}), False)
    small.bind(env)
    np.testing.assert_array_equal(small.frame(-0.2), render_screen(env, -0.2, scale=0.5, dead_zone=0.1))
    assert PLUGIN.task_question(None, np.random.default_rng(0), OPTIONS) is None


def test_measures_and_episode_measures():
    m = PLUGIN.measures({"angle": -0.3, "airborne": True, "t": 4}, 1, {"angle": -0.28, "airborne": True, "t": 5})
    assert m == {"angle": -0.3, "tilt": 0.3, "airborne": True}
    end = PLUGIN.measures(
        {"angle": 0.1, "airborne": True},
        0,
        {"angle": 0.1, "airborne": False, "landed": True, "crashed": False, "touchdown": True, "out_of_bounds": False},
    )
    assert end["landed"] and end["touchdown"] and not end["crashed"] and "perceived" not in end
    steps = [{"tilt": 0.1 * k, "airborne": k < 90} for k in range(100)] + [{"tilt": 0.5, "airborne": False, "landed": True}]
    got = PLUGIN.episode_measures(steps)
    assert got["tilt_mean"] == pytest.approx(np.mean([0.1 * k for k in range(90)]))
    assert got["tilt_at_80"] == pytest.approx(8.0) and got["landed"] == 1.0 and got["steps"] == 101
    short = PLUGIN.episode_measures([{"tilt": 0.2, "airborne": False, "crashed": True}])
    assert math.isnan(short["tilt_mean"]) and short["tilt_at_80"] == 0.2 and short["landed"] == 0.0


def test_simulated_users_have_their_own_options_and_report_what_they_perceived():
    users = PLUGIN.simulated_users()
    assert set(users) == {"half", "offset", "unbiased", "late", "deadzone", "noisy"}
    assert users["half"].Options().model_dump() == {"noise_sd": NOISE_SD, "lapse": LAPSE}
    assert users["offset"].Options().offset == OFFSET
    with pytest.raises(ValidationError):
        users["half"].Options(offset=0.1)  # only the offset user has an offset
    with pytest.raises(ValidationError):
        users["unbiased"].Options(lapse=1.5)
    quiet = {"noise_sd": 0.0, "lapse": 0.0}
    for name, perceived in (("half", 0.15), ("offset", 0.4), ("unbiased", 0.3)):
        u = user_for(name, np.random.default_rng(0), **quiet)
        u.reset(None)
        assert u.internal_measures({"angle": 0.3}) == {}
        assert u.act(0.3) == 2 and u.internal_measures({"angle": 0.3}) == {"perceived": pytest.approx(perceived)}
        assert u.answer_task(None) is None
    assert user_for("offset", np.random.default_rng(0), offset=-0.2, **quiet).perceive(0.0) == -0.2
    assert isinstance(simulated_user("half", np.random.default_rng(0)), TiltUser)
    with pytest.raises(ValueError):
        simulated_user("nobody", np.random.default_rng(0))


def test_episode_through_the_loop_stores_the_perceived_angle_and_shows_the_truth_unassisted():
    ep = _episodes("unassisted", "unbiased", [3])[0]
    assert 50 < len(ep.steps) <= 150
    assert all(isinstance(s.shown, float) and s.shown == s.measures["angle"] for s in ep.steps)
    assert all("perceived" in s.measures for s in ep.steps) and ep.steps[-1].measures["touchdown"]
    assert set(_summary(ep)) == {"tilt_mean", "tilt_at_80", "landed", "steps"}
    assert PLUGIN.codec.same(PLUGIN.codec.decode(ep.steps[5].shown), ep.steps[5].shown)


def test_family_initial_is_a_user_who_perceives_what_is_shown():
    family = PLUGIN.user_model
    v = family.initial(OPTIONS)
    assert v.params["theta"] == pytest.approx([0.0, 2 / math.pi]) and set(v.params["policy"]) == {"threshold", "temperature", "lapse"}
    model = family.load(v, OPTIONS)
    assert isinstance(model, LogisticPerception)
    ase = PLUGIN.conditions()["ase"].make(_ctx(model))
    assert isinstance(ase, PerceptionASE) and ase.reset(None, {"angle": 0.1}) == pytest.approx(0.1, abs=1e-3)
    assert isinstance(PLUGIN.conditions()["unassisted"].make(_ctx()), ShowFeature)
    with pytest.raises(ValueError):
        PLUGIN.conditions()["ase"].make(_ctx(None))
    # the assistant no longer learns: what it shows is fixed by the version it was built with
    assert not any(hasattr(ase, k) for k in ("record", "refit", "end_episode", "fits", "user_model_params"))


def test_family_fit_is_deterministic_from_scratch_and_learns_half_perception(half_demos):
    family = LanderFamily()
    seen = []
    a = family.fit(half_demos, OPTIONS, seed=0, progress=lambda f, msg: seen.append(f))
    b = family.fit(half_demos, OPTIONS, seed=0)
    assert isinstance(a, ModelVersion) and a.params == b.params and a.losses == b.losses and a.artifact is None
    assert a.losses[-1] < a.losses[0] and len(a.losses) < OPTIONS.fit.iterations
    assert seen and seen[-1] == 1.0 and all(0 <= f <= 1 for f in seen)
    theta = a.params["theta"]
    assert theta[0] == pytest.approx(0.0, abs=0.01) and theta[1] == pytest.approx(1 / math.pi, rel=0.1)
    assert set(a.params["policy"]) == {"threshold", "temperature", "lapse"}
    # the loaded model's ASE shows about double; two episodes' assistants built from it agree
    x, y = (PLUGIN.conditions()["ase"].make(_ctx(family.load(a, OPTIONS), seed=k)) for k in (1, 2))
    assert x.reset(None, {"angle": 0.1}) == y.reset(None, {"angle": 0.1}) == pytest.approx(0.2, rel=0.1)
    assert abs(x.step(0, None, {"angle": 3.1})) <= math.pi
    # the fit options are used
    few = family.fit(half_demos, PLUGIN.options({"fit": {"iterations": 3}}), seed=0)
    assert len(few.losses) == 3
    assert family.fit([], OPTIONS, seed=0).params["theta"] == pytest.approx([0.0, 2 / math.pi])


def test_ase_from_the_fit_lowers_tilt_and_the_initial_model_does_not(half_demos):
    """Algorithm 1 without the session pipeline, on paired starts: the half-angle user's
    tilt goes down with ASE built from the fitted version; the ablation (the fitted model
    replaced by the initial one) shows the indicator at the true angle and gains nothing."""
    family, seeds = LanderFamily(), range(10)
    fitted = family.load(family.fit(half_demos, OPTIONS, seed=0), OPTIONS)
    initial = family.load(family.initial(OPTIONS), OPTIONS)
    una, ase, ablated = (_episodes(c, "half", seeds, m, user_seed=1) for c, m in (("unassisted", None), ("ase", fitted), ("ase", initial)))
    tilt = {k: np.array([_summary(e)["tilt_mean"] for e in eps]) for k, eps in (("una", una), ("ase", ase), ("abl", ablated))}
    ratio = {
        k: exaggeration_ratio([s.measures["angle"] for e in eps for s in e.steps], [x for e in eps for x in e.shown])
        for k, eps in (("ase", ase), ("abl", ablated))
    }
    print(
        f"\nhalf user, 10 paired starts: mean tilt unassisted {tilt['una'].mean():.4f}, ASE {tilt['ase'].mean():.4f}, "
        f"ASE with the initial model {tilt['abl'].mean():.4f}; exaggeration {ratio['ase']:.3f} vs {ratio['abl']:.3f}"
    )
    assert ratio["ase"] > 1.5 and abs(ratio["abl"] - 1.0) < 0.02
    assert stats.ttest_rel(tilt["ase"], tilt["una"], alternative="less").pvalue < 0.01
    # with the same user noise, b_init's inverse is so close to the identity that the
    # ablated episodes mostly replay the unassisted ones: no gain, at most noise
    assert abs(tilt["abl"].mean() - tilt["una"].mean()) < 0.05 * tilt["una"].mean()


def _protocol_data():
    return yaml.safe_load((ROOT / "protocols" / "lander_sim.yaml").read_text())


def _args(argv):
    return simulation_values(PLUGIN, simulation_parser(PLUGIN).parse_args(argv))


def _configure(data, values):
    return configure_simulation(PLUGIN, data, values)


def test_simulation_flags_edit_the_protocol():
    data = _protocol_data()
    assert [b["name"] for b in data["blocks"]] == ["unassisted", "training", "assisted"]
    assert data["blocks"][0]["tasks"] == data["blocks"][2]["tasks"] and "tasks" not in data["blocks"][1]
    assert data["simulated_user"] == {"name": "half", "options": {}}
    default = _configure(copy.deepcopy(data), _args([]))
    assert [b["episodes"] for b in default["blocks"]] == [10, 5, 10] and default["seed"] == 0
    got = _configure(copy.deepcopy(data), _args(["--episodes", "3", "--seed", "7", "--user", "offset", "--train-episodes", "2"]))
    assert [b["episodes"] for b in got["blocks"]] == [3, 2, 3] and got["seed"] == 7
    assert got["simulated_user"] == {"name": "offset", "options": {}}
    assert got["blocks"][1]["retrain"]["after_each_episode"] and got["blocks"][2]["retrain"]["data_blocks"] == ["unassisted", "training"]
    none = _configure(copy.deepcopy(data), _args(["--train-episodes", "0"]))
    assert [b["name"] for b in none["blocks"]] == ["unassisted", "assisted"]
    assert none["blocks"][1]["retrain"]["data_blocks"] == ["unassisted"]
    noisy = _configure(copy.deepcopy(data), _args(["--user-lapse", "0.1", "--user-noise-sd", "0.04"]))
    assert noisy["simulated_user"] == {"name": "half", "options": {"lapse": 0.1, "noise_sd": 0.04}}
    shifted = _configure(copy.deepcopy(data), _args(["--user", "offset", "--user-offset", "-0.05"]))
    assert shifted["simulated_user"] == {"name": "offset", "options": {"offset": -0.05}}
    for bad in (["--episodes", "0"], ["--train-episodes", "-1"], ["--user-offset", "0.1"]):
        with pytest.raises(ValueError):
            _configure(copy.deepcopy(data), _args(bad))
    with pytest.raises(SystemExit):
        _args(["--user", "nobody"])
