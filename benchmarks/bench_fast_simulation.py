"""Speed figures for issue 16's first half: fits of theta, and simulated participants run together.

Prints, for gridnav (all on this process, BLAS and torch on one thread where the code sets it):

- the refit of theta against pooled episodes (10, 30, 120, 480) by the bounded search
  (``fit.method: auto``, the default) and by Adam through the unrolled filter (``adam``,
  the earlier fit), with the negative log-likelihood each reaches;
- how long a participant waits before the ASE block of the shipped study (the
  retrainer's ``ensure`` in a one-by-one dry run: the pooled fit on every earlier
  participant's baseline);
- simulated episodes per second through the whole pipeline (runner, store, fits,
  `sessions.run.simulate.run_participants`), batched and one by one, for one simulated
  participant playing ``--episodes`` episodes per condition of ``protocols/gridnav_sim.yaml``;
- a whole simulated 12-participant study of ``protocols/gridnav.yaml``, batched and one by one.

Run: .venv/bin/python benchmarks/bench_fast_simulation.py [--episodes 400] [--participants 12]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import yaml

from assistant.loop import run_episode
from assistant.user_model import Demonstration, PaddedDemos, sequence_log_likelihood
from domains.base import AssistantContext, Demo
from domains.gridnav.user_model import models_of
from domains.registry import get_plugin
from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol
from sessions.run.runner import Study
from sessions.run.simulate import run_participants
from sessions.store import Store


def _demos(plugin, options, n: int) -> list[Demo]:
    """n episodes of a user blind to set (a), half unassisted and half naive ASE."""
    conds, users = plugin.conditions(), plugin.simulated_users()["bayes"]
    initial = plugin.user_model.load(plugin.user_model.initial(options), options)
    env = plugin.make_env(options)
    out = []
    for i in range(n):
        user = users.make(options, users.Options(theta=0.0), np.random.default_rng(1000 + i))
        cond = conds["unassisted" if i % 2 else "naive_ase"]
        ep = run_episode(
            env, cond.make(AssistantContext(options, np.random.default_rng(i), initial if cond.learns else None)), user, seed=i
        )
        out.append(Demo(ep.shown, ep.actions, ep.task))
    return out


def _fits(plugin) -> None:
    demos = _demos(plugin, plugin.options({"dyn_smoothing": 0.1}), 480)
    print(
        f"{'pooled episodes':>15} {'bounded':>10} {'evaluations':>12} {'adam':>9} {'iterations':>11} "
        f"{'theta bounded / adam':>22} {'NLL bounded / adam':>22}"
    )
    for n in (10, 30, 120, 480):
        row = {}
        for method in ("auto", "adam"):
            options = plugin.options({"dyn_smoothing": 0.1, "fit": {"method": method}})
            t0 = time.perf_counter()
            version = plugin.user_model.fit(demos[:n], options, seed=0)
            row[method] = (time.perf_counter() - t0, len(version.losses), version.params["theta"])
        models = models_of(plugin.options({"dyn_smoothing": 0.1}))
        padded = PaddedDemos.of(
            [Demonstration(np.asarray(d.shown), np.asarray(d.actions), models.log_policies[int(d.task)]) for d in demos[:n]]
        )
        nll = {m: -sequence_log_likelihood(models.user_model(row[m][2]).matrices(), padded).sum() for m in row}
        print(
            f"{n:>15} {row['auto'][0]:>8.3f} s {row['auto'][1]:>12} {row['adam'][0]:>7.2f} s {row['adam'][1]:>11} "
            f"{row['auto'][2]:>10.4f} / {row['adam'][2]:<9.4f} {nll['auto']:>10.2f} / {nll['adam']:<10.2f}"
        )


def _protocol(name: str, episodes: int | None = None):
    path = shipped_protocol(name)
    data = yaml.safe_load(read_protocol_text(path))
    if episodes is not None:
        for block in data["blocks"]:
            block["episodes"] = episodes * len(block["conditions"])
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


def _study(protocol, text, participants: int, batched: bool, waits: list | None = None) -> tuple[int, float]:
    store = Store(":memory:", batch_steps=True)
    study = Study(protocol, store, text)
    if waits is not None:  # time what a participant waits for the fit before the ASE block
        ensure = study.retrainer.ensure

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return ensure(*args, **kwargs)
            finally:
                waits.append(time.perf_counter() - t0)

        study.retrainer.ensure = timed
    try:
        t0 = time.perf_counter()
        counts = run_participants(study, participants, progress=False, batched=batched)
        return sum(counts["episodes"].values()), time.perf_counter() - t0
    finally:
        study.retrainer.shutdown()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=400, help="episodes per condition for the episodes/s figure")
    ap.add_argument("--participants", type=int, default=12)
    args = ap.parse_args()
    plugin = get_plugin("gridnav")
    _fits(plugin)
    protocol, text = _protocol("gridnav_sim", args.episodes)
    for batched in (True, False):
        fits: list[float] = []
        n, dt = _study(protocol, text, 1, batched, fits)
        print(
            f"episodes/s, {'batched' if batched else 'one by one':<10}: {n / dt:7.1f} ({n} episodes of one simulated participant "
            f"in {dt:.2f} s, its fit on {2 * args.episodes} episodes included); "
            f"{n / (dt - sum(fits)):7.1f} without the fit's {sum(fits):.2f} s"
        )
    protocol, text = _protocol("gridnav")
    for batched in (True, False):
        waits: list[float] = []
        n, dt = _study(protocol, text, args.participants, batched, waits)
        line = (
            f"the shipped study, {args.participants} simulated participants, "
            f"{'batched' if batched else 'one by one':<10}: {dt:.2f} s ({n} episodes)"
        )
        if not batched:
            line += f"; wait before the ASE block: median {np.median(waits):.3f} s, max {max(waits):.3f} s"
        print(line)


if __name__ == "__main__":
    main()
