"""Speed figures for the ASE core on 2D navigation.

Prints the assistant's per-step latency (median, p99) for naive ASE and ASE, simulated
episodes per second for each condition, and the time to refit theta on pooled data.
Run: .venv/bin/python benchmarks/bench_gridnav.py [--episodes 40]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from assistant.loop import run_episode
from assistant.synthesis import synthesize_observation
from assistant.timing import TimedAssistant
from domains.gridnav.env import GridNavEnv
from domains.gridnav.experiment import step_measures
from domains.gridnav.models import GridNavModels


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=40)
    args = ap.parse_args()
    models = GridNavModels()
    env = GridNavEnv(world=models.world)
    rng = np.random.default_rng(0)
    user = models.simulated_user(0.0, np.random.default_rng(1))
    print(f"{'condition':<12} {'step median':>12} {'step p99':>10} {'episodes/s':>11}")
    demos = []
    for cond in ("unassisted", "random", "naive_ase", "ase"):
        timed = TimedAssistant(models.make_assistant(cond, rng))
        t0 = time.perf_counter()
        for i in range(args.episodes):
            ep = run_episode(env, timed, user, seed=i, measure=step_measures)
            demos.append((ep.shown, ep.actions, ep.task))
        eps = args.episodes / (time.perf_counter() - t0)
        ms = np.asarray(timed.times) * 1e3
        print(f"{cond:<12} {np.median(ms):>9.3f} ms {np.percentile(ms, 99):>7.3f} ms {eps:>11.1f}")
    # Eq. 3 over every one of the 78 observations in one array operation (the assistants above
    # score only the objects actually in front, as the original did)
    ase = models.make_assistant("ase", rng)
    obs, info = env.reset(seed=0)
    ase.reset(obs, info)
    times = []
    for _ in range(2000):
        t0 = time.perf_counter()
        _, _, scores = synthesize_observation(ase.belief, ase.user_prior, ase._u_obs, rng)
        times.append(time.perf_counter() - t0)
    ms = np.asarray(times) * 1e3
    print(f"synthesis over all {scores.size} candidates: median {np.median(ms):.3f} ms, p99 {np.percentile(ms, 99):.3f} ms")
    for n in (10, 30, 120):
        ase = models.make_assistant("ase", rng)
        for shown, actions, task in demos[:n]:
            ase.record(shown, actions, task)
        t0 = time.perf_counter()
        fit = ase.refit()
        dt = time.perf_counter() - t0
        print(f"refit on {n:>3} episodes: {dt:6.2f} s, {fit.iterations} Adam iterations, theta_hat = {fit.params['theta']:.4f}")


if __name__ == "__main__":
    main()
