"""Speed figures for ASE on 2D navigation, on the domain's plugin.

Prints the assistant's per-step latency (median, p99) for every condition, simulated
episodes per second through the bare step loop and through the whole pipeline
(`ase-study simulate gridnav`: runner, store, retraining, analysis), and the time to fit
theta on pooled data. Run: .venv/bin/python benchmarks/bench_gridnav.py [--episodes 40]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from assistant.loop import run_episode
from assistant.synthesis import synthesize_observation
from assistant.timing import TimedAssistant
from domains.base import AssistantContext, Demo
from domains.registry import get_plugin
from sessions.run.simulate import run_simulation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=40)
    args = ap.parse_args()
    plugin = get_plugin("gridnav")
    options = plugin.options({"dyn_smoothing": 0.2})
    family = plugin.user_model
    env = plugin.make_env(options)
    users = plugin.simulated_users()["bayes"]
    user = users.make(options, users.Options(), np.random.default_rng(1))
    initial = family.load(family.initial(options), options)
    print(f"{'condition':<12} {'step median':>12} {'step p99':>10} {'episodes/s':>11}")
    demos = []
    for name, cond in plugin.conditions().items():
        ctx = AssistantContext(options, np.random.default_rng(0), initial if cond.learns else None)
        timed = TimedAssistant(cond.make(ctx))
        t0 = time.perf_counter()
        for i in range(args.episodes):
            ep = run_episode(env, timed, user, seed=i, measure=plugin.measures)
            demos.append(Demo(ep.shown, ep.actions, ep.task))
        eps = args.episodes / (time.perf_counter() - t0)
        ms = np.asarray(timed.times) * 1e3
        print(f"{name:<12} {np.median(ms):>9.3f} ms {np.percentile(ms, 99):>7.3f} ms {eps:>11.1f}")
    # Eq. 3 over every one of the 78 observations in one array operation (the assistants above
    # score only the objects actually in front, as the original did)
    ase = plugin.conditions()["ase"].make(AssistantContext(options, np.random.default_rng(0), initial))
    obs, info = env.reset(seed=0)
    ase.reset(obs, info)
    times = []
    for _ in range(2000):
        t0 = time.perf_counter()
        _, _, scores = synthesize_observation(ase.belief, ase.user_prior, ase._u_obs, np.random.default_rng(0))
        times.append(time.perf_counter() - t0)
    ms = np.asarray(times) * 1e3
    print(f"synthesis over all {scores.size} candidates: median {np.median(ms):.3f} ms, p99 {np.percentile(ms, 99):.3f} ms")
    for n in (10, 30, 120):
        t0 = time.perf_counter()
        version = family.fit(demos[:n], options, seed=0)
        dt = time.perf_counter() - t0
        print(f"fit on {n:>3} episodes: {dt:6.2f} s, {len(version.losses)} Adam iterations, theta_hat = {version.params['theta']:.4f}")
    t0 = time.perf_counter()
    report = run_simulation("gridnav", ["--episodes", str(args.episodes // 4), "--seed", "0"])
    dt = time.perf_counter() - t0
    n = sum(c["n"] for c in report["conditions"].values())
    print(f"whole pipeline (simulate gridnav, in-memory store): {n} episodes in {dt:.2f} s = {n / dt:.1f} episodes/s (one fit included)")


if __name__ == "__main__":
    main()
