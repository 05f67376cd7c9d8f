"""The lander's tilt effect with simulated users outside ASE's model family (issue 15).

ASE's family is a logistic perception of the shown angle feeding the hard-coded policy
with a fixed firing threshold and one-step lapses. Outside it: ``late`` (sees the truth,
fires past 0.12 rad), ``deadzone`` (a perceptual dead zone of 0.1 rad), ``noisy`` (half the
angle, more noise, lapses that hold a key for ~5 steps), and the in-family half user
watching the study's display, whose needle has the original's 0.1 rad dead zone (the
default; the simulated users see what the screen draws). Each must still tilt less with
ASE than unassisted, paired over seeds (each seed a simulated participant with 5
unassisted, 2 training and 5 assisted episodes on the unassisted episodes' starts).
"""

import numpy as np
import pytest
from scipy import stats

from sessions.run.simulate import run_simulation


def runs(user, dead_zone, seeds):
    return [
        run_simulation(
            "lander", ["--episodes", "5", "--train-episodes", "2", "--seed", str(s), "--user", user, "--dead-zone", str(dead_zone)]
        )
        for s in seeds
    ]


def tilt(results, cond):
    return np.array([r["conditions"][cond]["tilt_mean"] for r in results])


@pytest.mark.parametrize(("user", "dead_zone"), [("late", 0.0), ("deadzone", 0.0), ("half", 0.1)])
def test_ase_lowers_tilt_for_a_user_outside_the_family(user, dead_zone):
    res = runs(user, dead_zone, range(4))
    una, ase = tilt(res, "unassisted"), tilt(res, "ase")
    p = stats.ttest_rel(ase, una, alternative="less").pvalue
    ratio = np.array([r["exaggeration"] for r in res])
    print(
        f"\n{user} (display dead zone {dead_zone}): tilt unassisted {una.mean():.4f}, ASE {ase.mean():.4f}, p = {p:.2g}; "
        f"exaggeration {ratio.mean():.2f}"
    )
    assert p < 0.05 and ase.mean() < 0.85 * una.mean(), (una, ase, p)
    assert np.all(ratio > 1.2), ratio  # each of them acts as if it saw less tilt than there is


def test_the_display_dead_zone_is_what_simulated_users_see():
    from domains.lander.plugin import PLUGIN

    spec = PLUGIN.simulated_users()["unbiased"]
    quiet = spec.Options(noise_sd=0.0, lapse=0.0)
    shown = PLUGIN.options({})  # the default display: 0.1 rad
    for options, perceived in ((shown, 0.05), (PLUGIN.options({"dead_zone": 0.0}), 0.15)):
        u = spec.make(options, quiet, np.random.default_rng(0))
        u.reset(None)
        u.act(0.15)
        assert u.perceived == pytest.approx(perceived)
    late = PLUGIN.simulated_users()["late"]
    u = late.make(PLUGIN.options({"dead_zone": 0.0}), late.Options(noise_sd=0.0, lapse=0.0), np.random.default_rng(0))
    u.reset(None)
    assert u.act(0.1) == 0 and u.act(0.13) == 2  # fires only past its own threshold
    dz = PLUGIN.simulated_users()["deadzone"]
    u = dz.make(PLUGIN.options({"dead_zone": 0.0}), dz.Options(noise_sd=0.0, lapse=0.0), np.random.default_rng(0))
    u.reset(None)
    u.act(-0.25)
    assert u.perceived == pytest.approx(-0.15)
    noisy = PLUGIN.simulated_users()["noisy"]
    u = noisy.make(PLUGIN.options({}), noisy.Options(lapse=1.0, noise_sd=0.0), np.random.default_rng(3))
    u.reset(None)
    keys = [u.act(0.0) for _ in range(200)]
    runs_of_keys = sum(1 for a, b in zip(keys, keys[1:]) if a != b) + 1
    assert runs_of_keys < 200 / 2  # its lapses hold a key for several steps


@pytest.mark.slow
def test_a_noisy_user_with_held_lapses_is_still_helped():
    res = [run_simulation("lander", ["--seed", str(s), "--user", "noisy", "--dead-zone", "0"]) for s in range(10)]
    una, ase = tilt(res, "unassisted"), tilt(res, "ase")
    p = stats.ttest_rel(ase, una, alternative="less").pvalue
    print(f"\nnoisy user, 10 seeds: tilt unassisted {una.mean():.4f}, ASE {ase.mean():.4f}, p = {p:.2g}")
    assert p < 0.05
