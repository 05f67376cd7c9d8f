"""Speed and memory figures for indoor navigation (paper Q3) at the default floor.

Prints the one-off costs (floor generation, ray cast, a goal's soft Q-iteration), the
assistant's per-step latency (median, p99) for every condition, simulated episodes per
second through the bare step loop and through the whole pipeline (`ase-study simulate
indoor`: runner, in-memory store, analysis), the sizes of the tables, and the process's
peak memory. Run: .venv/bin/python benchmarks/bench_indoor.py [--episodes 40]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from assistant.loop import run_episode
from assistant.timing import TimedAssistant
from domains.base import AssistantContext
from domains.registry import get_plugin
from sessions.run.simulate import run_simulation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=40, help="episodes per condition (default 40)")
    args = ap.parse_args()
    from domains.indoor.floorplan import generate
    from domains.indoor.user_model import models_of
    from domains.indoor.world import IndoorWorld

    plugin = get_plugin("indoor")
    options = plugin.options({})
    t0 = time.perf_counter()
    plan = generate(0)
    t1 = time.perf_counter()
    _ = IndoorWorld(plan).view_share
    t2 = time.perf_counter()
    models = models_of(options)
    world = models.world
    print(
        f"floor: {world.n_states} poses, {world.n_categories} categories; generate {1e3 * (t1 - t0):.0f} ms, "
        f"ray cast of every pose {1e3 * (t2 - t1):.0f} ms"
    )
    times = []
    for g in range(20):
        t0 = time.perf_counter()
        models.log_policy(1000 + g)
        times.append(time.perf_counter() - t0)
    print(f"soft Q-iteration for one goal (to convergence, at most 100 sweeps): median {1e3 * np.median(times):.1f} ms")
    env = plugin.make_env(options)
    spec = plugin.simulated_users()["bandwidth"]
    family = plugin.user_model
    known = family.load(family.initial(options), options)
    print(f"{'condition':<12} {'step median':>12} {'step p99':>10} {'episodes/s':>11} {'steps/episode':>14}")
    for name, cond in plugin.conditions().items():
        timed = TimedAssistant(cond.make(AssistantContext(options, np.random.default_rng(0), known if cond.learns else None)))
        steps = 0
        t0 = time.perf_counter()
        for i in range(args.episodes):
            user = spec.make(options, spec.Options(), np.random.default_rng(100 + i))
            ep = run_episode(env, timed, user, seed=i, measure=plugin.measures)
            steps += len(ep.steps)
        eps = args.episodes / (time.perf_counter() - t0)
        ms = np.asarray(timed.times) * 1e3
        print(f"{name:<12} {np.median(ms):>9.3f} ms {np.percentile(ms, 99):>7.3f} ms {eps:>11.1f} {steps / args.episodes:>14.1f}")
    t0 = time.perf_counter()
    report = run_simulation("indoor", ["--episodes", str(args.episodes // 4), "--seed", "0"])
    dt = time.perf_counter() - t0
    n = sum(c["n"] for c in report["conditions"].values())
    print(f"whole pipeline (simulate indoor, in-memory store): {n} episodes in {dt:.2f} s = {n / dt:.1f} episodes/s")
    s = world.n_states
    tables = {
        "view share [S, K]": world.view_share.nbytes,
        "next_state [A, S]": world.next_state.nbytes,
        "log p(k|s) [S, K]": models.log_single.nbytes,
        "cell distances [C, C]": world.cell_distance.nbytes,
        "one goal's log-policy [S, A]": s * 4 * 8,
    }
    print("tables: " + ", ".join(f"{name} {v / 1e6:.2f} MB" for name, v in tables.items()))
    print(f"(a dense log_trans [A, S, S] in float64 would be {4 * s * s * 8 / 1e6:.0f} MB; none is built)")
    print(f"policies cached: {len(models._policies)} goals, {len(models._policies) * s * 4 * 8 / 1e6:.1f} MB")
    print(f"peak resident memory of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
