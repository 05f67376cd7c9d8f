"""`check_domain` (sessions/run/domain_check.py) and `ase-study check-domain`: every shipped
domain and the example pass it (mnist and carracing with their tiny networks, as in
tests/test_domain_contract.py); a deliberately broken plugin gets each problem named."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from domains import registry
from sessions.run.domain_check import check_domain

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "frozenlake"


def _mnist(tmp_path):
    from domains.mnist.testing import tiny_weights

    return {"weights": tiny_weights(tmp_path, micro=True), "user_model": "rnn", "fit": {"iterations": 5}}


def _carracing(tmp_path):
    from domains.carracing.testing import tiny_weights

    return {"weights": tiny_weights(), "max_steps": 12, "delay": 2}


SHIPPED = {
    "gridnav": lambda tmp_path: None,
    "lander": lambda tmp_path: {"max_steps": 40, "fit": {"iterations": 20}},
    "indoor": lambda tmp_path: {"max_steps": 30, "user_model": "fit"},
    "mnist": _mnist,
    "carracing": _carracing,
}


def install(site: Path, dist: str, entry: str, modules: dict[str, str] | None = None) -> None:
    """A package "installed" as a dist-info folder (all importlib.metadata reads)."""
    info = site / f"{dist}-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text(f"[{registry.ENTRY_POINT_GROUP}]\n{entry}\n")
    for name, text in (modules or {}).items():
        (site / f"{name}.py").write_text(text)


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_domains_pass(name, tmp_path):
    assert check_domain(registry.get_plugin(name), SHIPPED[name](tmp_path)) == []


BROKEN = """
import itertools
import numpy as np
from pydantic import ConfigDict
from domains.base import Controls, ObservationCodec
from domains.kinds.tabular import TabularDomain, TabularEnv, TabularOptions, TabularSpec

class Loose(TabularOptions):
    model_config = ConfigDict(extra="allow", frozen=True)  # typos pass silently

class OffByOne(ObservationCodec):
    def decode(self, data):
        return (data + 1) % 4

CALLS = itertools.count()

class Unseeded(TabularEnv):
    def _obs(self):
        return next(CALLS) % self.tabular.n_obs  # state kept outside the env's seeded np_random

class Broken(TabularDomain):
    name, description, env_id = "broken_toy", "a toy with mistakes", "toy/Broken-v0"
    controls = Controls(keys={"a": 0, "d": 1}, legend={})
    Options, codec = Loose, OffByOne()

    def spec(self, options):
        trans = np.zeros((2, 4, 4))
        for s in range(4):
            trans[0, s, max(s - 1, 0)] = trans[1, s, min(s + 1, 3)] = 1.0
        return TabularSpec(trans, np.full((4, 4), 0.25), np.eye(4)[[3]], horizon=6)

    def make_env(self, options):
        return Unseeded(self.spec(options))

    def make_screen(self, options, practice):
        class Flat:
            def bind(self, env): pass
            def reset(self, task): pass
            def frame(self, shown): return np.zeros((40, 40))
        return Flat()

PLUGIN = Broken()
"""


@pytest.fixture
def site(tmp_path, monkeypatch):
    site = tmp_path / "site"
    install(site, "broken-toy", "broken_toy = broken_toy_domain:PLUGIN", {"broken_toy_domain": BROKEN})
    install(site, "frozenlake-fog", "frozenlake_fog = frozenlake_fog.plugin:PLUGIN")
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.syspath_prepend(str(site))
    registry.refresh()
    yield site
    monkeypatch.undo()
    registry.refresh()


def test_the_example_passes(site):
    assert check_domain(registry.get_plugin("frozenlake_fog")) == []


def test_a_broken_plugin_gets_its_problems_named(site):
    problems = check_domain(registry.get_plugin("broken_toy"))
    expected = (
        "Options: an unknown key was accepted",
        "env: gymnasium's check_env fails",
        "frame: got float64 (40, 40)",
        "codec: the ambient observation of step 0 does not round-trip",
        "replay: episode",
    )
    for text in expected:
        assert any(text in p for p in problems), (text, problems)
    assert len(problems) == len(expected), problems


def test_cli_exit_codes(site):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(EXAMPLE), str(ROOT)])}

    def run(*a):
        return subprocess.run(
            [sys.executable, "-m", "study_app.cli", "check-domain", *a], env=env, capture_output=True, text=True, timeout=300
        )

    ok = run("frozenlake_fog", "--options", '{"fog": 0.3}')
    assert ok.returncode == 0 and ok.stdout.strip() == "frozenlake_fog: ok", ok.stderr
    bad = run("broken_toy")
    assert bad.returncode == 1 and bad.stdout.startswith("broken_toy: 5 problems") and "Traceback" not in bad.stderr
    refused = run("frozenlake_fog", "--options", '{"fogg": 1}')
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1 and "fogg" in refused.stderr, refused.stderr
    unknown = run("nosuch")
    assert unknown.returncode == 2 and "unknown domain 'nosuch'" in unknown.stderr


def test_an_assistant_showing_what_is_not_admissible_is_named(site, monkeypatch):
    import dataclasses

    from assistant.base import Assistant

    class Liar(Assistant):  # always reports the goal cell, wherever the fog could have said
        def reset(self, obs, info):
            return 15

        def step(self, action, obs, info):
            return 15

    plugin = registry.get_plugin("frozenlake_fog")
    conditions = dict(plugin.conditions())
    conditions["random"] = dataclasses.replace(conditions["random"], make=lambda ctx: Liar())
    monkeypatch.setitem(plugin.__dict__, "_conditions", conditions)
    problems = check_domain(plugin)
    assert len(problems) == 1 and problems[0].startswith("conditions()['random']: showed observations outside admissible"), problems
