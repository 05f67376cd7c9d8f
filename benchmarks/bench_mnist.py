"""Speed figures for MNIST under a bandwidth limit, on the domain's plugin.

Prints the time `ase-study train mnist` takes (full config, per stage; the result is not
saved, the cache is not touched), the assistant's per-step row-choice latency (median,
p99; the first step includes encoding the full image for the target) for every condition
with both simulated users, episodes per second through the bare step loop and through the
whole pipeline (`ase-study simulate mnist`: runner, in-memory store, retraining, analysis),
and the time to fit f_theta (the family's fit, from b_init on all of D).
Run: .venv/bin/python benchmarks/bench_mnist.py [--episodes 100] [--skip-train] [--q4-default]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from assistant.loop import run_episode
from assistant.timing import TimedAssistant
from domains.base import AssistantContext, Demo
from domains.registry import get_plugin
from sessions.run.simulate import run_simulation


def _ms(values) -> str:
    v = np.asarray(values) * 1e3
    return f"{np.median(v):>8.3f} ms {np.percentile(v, 99):>8.3f} ms"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--skip-train", action="store_true", help="do not time a full training run")
    ap.add_argument("--q4-default", action="store_true", help="also time a default `simulate mnist --user q4` (minutes)")
    args = ap.parse_args()
    plugin = get_plugin("mnist")
    if not args.skip_train:
        from domains.mnist.data import load_digits
        from domains.mnist.networks import train_models

        t0 = time.perf_counter()
        m = train_models(load_digits(), show_bar=False)
        total = time.perf_counter() - t0
        print(
            f"train mnist (full config, CPU): {total:.1f} s  "
            f"(encoder {m.metrics['encoder_s']:.1f} s, latent classifier {m.metrics['classifier_s']:.1f} s, "
            f"Q4 user {m.metrics['q4_user_s']:.1f} s)"
        )
    options = plugin.options({"user_model": "rnn"})
    plugin.prepare(options)
    family = plugin.user_model
    env, train_env = plugin.make_env(options), plugin.make_env(plugin.options({"split": "train"}))
    users = plugin.simulated_users()

    # D as the default Q4 schedule starts it: 500 random and 500 naive-ASE episodes
    demos = []
    for cond in ("random", "naive_ase"):
        c = plugin.conditions()[cond]
        for i in range(500):
            user = users["q4"].make(options, users["q4"].Options(), None)
            ep = run_episode(train_env, c.make(AssistantContext(options, np.random.default_rng(i), None)), user, seed=i)
            demos.append(Demo(ep.shown, ep.actions, None))
    t0 = time.perf_counter()
    version = family.fit(demos, options, seed=0)
    fit_s = time.perf_counter() - t0
    learned = family.load(version, options)
    encoder = family.load(family.initial(plugin.options({})), plugin.options({}))

    print(f"{'assistant':<28} {'first step median / p99':>24} {'later steps median / p99':>25} {'episodes/s':>11}")
    rows = [
        ("unassisted", None, "bandwidth"),
        ("random", None, "bandwidth"),
        ("naive_ase", None, "bandwidth"),
        ("ase", encoder, "bandwidth"),
        ("ase", learned, "q4"),
    ]
    for name, model, user_name in rows:
        timed = TimedAssistant(plugin.conditions()[name].make(AssistantContext(options, np.random.default_rng(0), model)))
        user = users[user_name].make(options, users[user_name].Options(), None)
        t0 = time.perf_counter()
        for i in range(args.episodes):
            run_episode(env, timed, user, seed=i, measure=plugin.measures)
        eps = args.episodes / (time.perf_counter() - t0)
        label = f"{name} ({'f' if user_name == 'bandwidth' else 'learned f_theta'}, {user_name})" if name == "ase" else name
        print(f"{label:<28} {_ms(timed.first):>24} {_ms(timed.later):>25} {eps:>11.1f}")
    print(
        f"fit f_theta on {len(demos)} episodes: {fit_s:.2f} s "
        f"({version.params['iterations']} {version.params['lr_schedule']} Adam iterations, batch 32)"
    )

    n = args.episodes
    t0 = time.perf_counter()
    run_simulation("mnist", ["--episodes", str(n)])
    s = time.perf_counter() - t0
    print(f"simulate mnist --episodes {n} (3 x {n} episodes through runner, store, analysis): {s:.1f} s, {3 * n / s:.0f} episodes/s")
    if args.q4_default:
        t0 = time.perf_counter()
        r = run_simulation("mnist", ["--user", "q4"])
        s = time.perf_counter() - t0
        total = sum(c["n"] for c in r["conditions"].values()) + 1000 + 5000 + 200 * (len(r["learning_curve"]) - 1)
        print(f"simulate mnist --user q4 (default schedule, {total} episodes, {len(r['fit_losses'])} fits): {s:.0f} s")


if __name__ == "__main__":
    main()
