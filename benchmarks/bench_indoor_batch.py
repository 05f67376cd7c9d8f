"""Simulated indoor studies against the speed of the environment itself (issue 24).

Prints, from one run, steps/s and episodes/s of (a) the bare env (`ase/IndoorNav-v0` at the
protocol's options) stepped with uniformly random actions, the floor; (b) the simulated
study of protocols/indoor_sim.yaml one participant and one episode at a time, the path
``ase-study simulate-study`` takes without a batching domain (SQLite file, a transaction
per step); (c) the same study batched (`domains.kinds.tabular_batch`, the path
``simulate-study`` takes now); and each one's ratio to the floor. Rates are per second
of this process's CPU time (all three are single-threaded), so that other jobs on a
shared machine do not enter them; wall seconds are printed beside. The floor is measured
again before each study; every study starts with no soft-Q policy cached (each computes
its goals' policies, as a fresh process does). With ``--power-studies`` it also times ``ase-study power`` on the protocol
(12 participants, ``--workers``; ``--power-episodes`` per block, default the protocol's).

    nice -n 10 .venv/bin/python benchmarks/bench_indoor_batch.py --participants 2
    nice -n 10 .venv/bin/python benchmarks/bench_indoor_batch.py --participants 1 --power-studies 2 --power-episodes 10
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from domains.registry import get_plugin  # noqa: E402
from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol  # noqa: E402


def protocol_with(episodes: int | None):
    path = shipped_protocol("indoor_sim")
    data = yaml.safe_load(read_protocol_text(path))
    if episodes is not None:
        for block in data["blocks"]:
            block["episodes"] = episodes
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


def bare_env(protocol, episodes: int) -> tuple[int, float, float]:
    """The floor: reset and step the env with random actions, nothing else."""
    plugin = get_plugin("indoor")
    options = plugin.options(protocol.options)
    env = plugin.make_env(options)
    rng = np.random.default_rng(0)
    n_actions = int(env.action_space.n)
    steps = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(episodes):
        env.reset(seed=i)
        while True:
            steps += 1
            _, _, terminated, truncated, _ = env.step(int(rng.integers(n_actions)))
            if terminated or truncated:
                break
    return steps, time.perf_counter() - t0, time.process_time() - c0


def study(protocol, text: str, participants: int, batched: bool) -> tuple[int, int, float, float]:
    """A dry run as simulate-study makes it (a SQLite file), one by one or batched."""
    from sessions.run.runner import Study
    from sessions.run.simulate import dry_run_store, run_participants

    with tempfile.TemporaryDirectory() as tmp, dry_run_store(Path(tmp) / "dry-run.sqlite", protocol.name) as store:
        s = Study(protocol, store, text)
        try:
            t0, c0 = time.perf_counter(), time.process_time()
            run_participants(s, participants, progress=False, batched=batched)
            dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        finally:
            s.retrainer.shutdown()
        steps = store.read.query("SELECT count(*) AS n FROM steps")[0]["n"]
        episodes = store.read.query("SELECT count(*) AS n FROM episodes")[0]["n"]
    return steps, episodes, dt, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--participants", type=int, default=2, help="simulated participants per study (default 2)")
    ap.add_argument("--episodes", type=int, default=None, help="episodes per block (default: the protocol's, 100)")
    ap.add_argument("--power-studies", type=int, default=0, help="also time ase-study power with this many studies of 12")
    ap.add_argument("--power-episodes", type=int, default=None, help="power's episodes per block (default: the protocol's)")
    ap.add_argument("--workers", type=int, default=2, help="power's workers (default 2)")
    args = ap.parse_args()
    protocol, text = protocol_with(args.episodes)
    import assistant.torch_threads  # noqa: F401  (torch loads before the clocks: the batched run imports it)
    from domains.indoor.user_model import models_of

    plugin = get_plugin("indoor")
    models = models_of(plugin.options(protocol.options))
    _ = models.world.view_share  # the floor's ray cast, once per process
    per_participant = sum(b.episodes for b in protocol.blocks)
    print(f"{protocol.name}: {args.participants} participants x {per_participant} episodes")
    print(f"{'':<30} {'steps':>8} {'episodes':>9} {'wall s':>7} {'CPU s':>7} {'steps/s':>9} {'episodes/s':>11} {'x env':>6}")

    def show(name: str, steps: int, episodes: int, dt: float, cpu: float, floor: float) -> None:
        rate = steps / cpu
        print(
            f"{name:<30} {steps:>8} {episodes:>9} {dt:>7.2f} {cpu:>7.2f} {rate:>9.0f} {episodes / cpu:>11.1f} {floor / rate:>6.2f}",
            flush=True,
        )

    for batched in (False, True):
        env_steps, env_dt, env_cpu = bare_env(protocol, per_participant * args.participants)
        show("bare env, random actions", env_steps, per_participant * args.participants, env_dt, env_cpu, env_steps / env_cpu)
        models._policies.clear()
        steps, episodes, dt, cpu = study(protocol, text, args.participants, batched)
        show(f"simulate-study, {'batched' if batched else 'one by one'}", steps, episodes, dt, cpu, env_steps / env_cpu)
    if args.power_studies:
        from sessions.run.power import format_power, power_analysis

        full, _ = protocol_with(args.power_episodes)
        t0 = time.perf_counter()
        result = power_analysis(full, [12], args.power_studies, 0, workers=args.workers, progress=False)
        dt = time.perf_counter() - t0
        label = f"{args.power_studies} studies x 12 participants x {sum(b.episodes for b in full.blocks)} episodes"
        print(f"ase-study power ({label}, {args.workers} workers): {dt:.1f} s wall, {dt / args.power_studies:.1f} s per study")
        print(format_power(result))


if __name__ == "__main__":
    main()
