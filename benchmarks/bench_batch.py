"""Simulated studies against the floor of their environment (issue 24); prints figures, not a test.

For ``--domain`` (default lander), in one run:

- the floor: the bare env (`DomainPlugin.make_env` with the simulation protocol's options)
  stepped with random actions: steps/s and episodes/s;
- ``simulate-study`` of the domain's simulation protocol (``Simulation.protocol``, e.g.
  protocols/lander_sim.yaml) with ``--participants`` simulated participants into a fresh
  SQLite file, as the CLI runs it: one by one, and batched (`DomainPlugin.run_batch`, where
  the domain has one). Per run: wall time, steps/s and episodes/s, the ratio of the bare
  env's steps/s to the run's; and how much of the wall time went into the user-model fits
  (the sum of the retrainer's fit times; both paths wait for every fit before the next
  episode) with the steps/s of the rest of the run (the episodes and their store writes).
  Wall time and CPU time both: CPU seconds (this process's, the fits' on their thread)
  vary less on a machine shared with other work;
- with ``--power N``: the wall time of ``ase-study power <domain> --participants 12
  --studies N --workers 2`` on the domain's shipped study protocol (the issue asks for 200
  studies; a smaller N gives a time per study, extrapolated to 200 and labelled so).

    nice -n 10 .venv/bin/python benchmarks/bench_batch.py --domain lander [--participants 12] [--power 4]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from domains.registry import get_plugin  # noqa: E402
from sessions.protocol import parse_protocol, read_protocol_text, shipped_protocol  # noqa: E402
from sessions.run.batch import batches  # noqa: E402
from sessions.run.runner import Study  # noqa: E402
from sessions.run.simulate import default_protocol, dry_run_store, run_participants  # noqa: E402


def bare_env(plugin, options, episodes: int) -> tuple[int, float, float]:
    """Steps, wall seconds and CPU seconds of ``episodes`` episodes of the bare env with random actions."""
    env = plugin.make_env(options)
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    try:
        for k in range(episodes):
            env.reset(seed=k)
            env.action_space.seed(k)
            while True:
                steps += 1
                _, _, terminated, truncated, _ = env.step(env.action_space.sample())
                if terminated or truncated:
                    break
    finally:
        env.close()
    return steps, time.perf_counter() - t0, time.process_time() - c0


def study(path: Path, participants: int, batched: bool, db: Path) -> dict:
    """One ``simulate-study`` run (`sessions.run.simulate.simulate_study`'s path, ``batched``
    chosen) with the wall and CPU time its fits took (on the retrainer's thread)."""
    text = read_protocol_text(path)
    protocol = parse_protocol(text, path)
    fits: list[tuple[float, float]] = []
    with dry_run_store(db, protocol.name) as store:
        s = Study(protocol, store, text)
        fit = s.retrainer._fit

        def timed(*args, **kwargs):
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                return fit(*args, **kwargs)
            finally:
                fits.append((time.perf_counter() - t0, time.thread_time() - c0))

        s.retrainer._fit = timed  # type: ignore[method-assign]
        try:
            t0, c0 = time.perf_counter(), time.process_time()
            counts = run_participants(s, participants, progress=False, batched=batched)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        finally:
            s.retrainer.shutdown()
        steps = store.read.query("SELECT COUNT(*) AS n FROM steps")[0]["n"]
        store.close()
    return {
        "wall": wall,
        "cpu": cpu,
        "steps": steps,
        "episodes": sum(counts["episodes"].values()),
        "fits": len(fits),
        "fit_s": sum(f[0] for f in fits),
        "fit_cpu": sum(f[1] for f in fits),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--domain", default="lander")
    ap.add_argument("--participants", type=int, default=12, help="simulated participants of simulate-study (default 12, the CLI's)")
    ap.add_argument("--env-episodes", type=int, default=100, help="episodes of the bare env (default 100)")
    ap.add_argument("--power", type=int, default=0, metavar="N", help="also time ase-study power with N studies of 12 (default: not)")
    ap.add_argument("--skip-one-by-one", action="store_true", help="only the batched run (the one-by-one run is the slow one)")
    args = ap.parse_args()
    plugin = get_plugin(args.domain)
    if plugin.simulation is None:
        sys.exit(f"--domain: {args.domain!r} has no simulation protocol")
    path = default_protocol(plugin.simulation)
    protocol = parse_protocol(read_protocol_text(path), path)
    first = next(b for b in protocol.blocks if not b.practice)
    options = plugin.options({**protocol.options, **first.options})
    print(f"{args.domain}: {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}, {args.participants} simulated participants")
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())} on {os.cpu_count()} CPUs")

    steps, seconds, cpu = bare_env(plugin, options, args.env_episodes)
    floor, floor_cpu = steps / seconds, steps / cpu
    print(
        f"bare env, random actions: {floor:8.0f} steps/s {args.env_episodes / seconds:7.1f} episodes/s wall; "
        f"{floor_cpu:8.0f} steps/s {args.env_episodes / cpu:7.1f} episodes/s of CPU "
        f"({args.env_episodes} episodes, {steps / args.env_episodes:.0f} steps each)"
    )
    runs = [False, True] if batches_of(plugin, path) else [False]
    if args.skip_one_by_one:
        runs = [r for r in runs if r] or runs
    with tempfile.TemporaryDirectory() as tmp:
        for batched in runs:
            r = study(path, args.participants, batched, Path(tmp) / f"{'batched' if batched else 'one'}.sqlite")
            name = "batched   " if batched else "one by one"
            for label, total, fit, env_rate in (("wall", r["wall"], r["fit_s"], floor), ("CPU ", r["cpu"], r["fit_cpu"], floor_cpu)):
                rest = total - fit
                print(
                    f"simulate-study {name}, {label}: {r['steps'] / total:7.0f} steps/s {r['episodes'] / total:6.1f} episodes/s "
                    f"({total:6.1f} s, the env {env_rate / (r['steps'] / total):5.1f}x faster); {r['fits']} fits {fit:6.1f} s; "
                    f"outside them {r['steps'] / rest:6.0f} steps/s {r['episodes'] / rest:5.1f} episodes/s "
                    f"(the env {env_rate / (r['steps'] / rest):.2f}x faster)"
                )
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    if args.power:
        cli = Path(sys.executable).with_name("ase-study")
        cmd = [str(cli), "power", args.domain, "--participants", "12", "--studies", str(args.power), "--workers", "2", "--json"]
        t0 = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        power = json.loads(out.stdout)["power"]
        print(
            f"ase-study power {args.domain} (protocols/{shipped_protocol(args.domain).name}), "
            f"{args.power} studies x 12 participants, 2 workers: "
            f"{wall:.1f} s (Ray start-up included), {wall / args.power:.1f} s per study; power {power}"
        )
        if args.power != 200:
            print(f"  extrapolated to 200 studies (not measured): {wall / args.power * 200 / 60:.0f} min")


def batches_of(plugin, path: Path) -> bool:
    """Whether simulate-study of ``path`` would step its participants together."""
    with dry_run_store(":memory:", "probe") as store:
        s = Study(parse_protocol(read_protocol_text(path), path), store)
        try:
            return batches(s)
        finally:
            s.retrainer.shutdown()


if __name__ == "__main__":
    main()
