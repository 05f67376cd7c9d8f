"""MNIST simulated studies against the environment's own speed (issue 24).

Prints, in one run (the default networks, trained on first use; BLAS and torch as the code
sets them):

- the floor: the bare ``MNISTBandwidthEnv`` stepped with random answers (reset + 28 steps
  per episode, as an episode of a study has);
- ``ase-study simulate-study protocols/mnist_sim.yaml`` (12 simulated participants, 600
  episodes each, a database file, as the CLI runs it) one by one (`sessions.run.runner`) and
  batched (`sessions.run.batch` with `domains.mnist.batch`), in steps/s and episodes/s, each
  with its ratio to the floor and the domain's share (seconds in ``run_batch``; the rest
  is the runner and the store); the two stores are compared row for row; and the batched
  run once more into an in-memory store written per episode (as ``simulate`` and ``power``);
- ``ase-study power`` on a shipped MNIST protocol (``--power-protocol``, default
  protocols/mnist.yaml; 12 participants, ``--power-studies`` studies, 2 workers), its wall
  time as the command takes it (a subprocess: Ray's start included).

Run: .venv/bin/python benchmarks/bench_mnist_batch.py [--participants 12] [--one-by-one 12]
[--episodes 200] [--power-studies 200] [--power-protocol mnist] [--skip-power]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from domains.mnist import batch as mnist_batch  # noqa: E402
from domains.registry import get_plugin  # noqa: E402
from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol  # noqa: E402
from sessions.run.runner import Study  # noqa: E402
from sessions.run.simulate import dry_run_store, run_participants  # noqa: E402
from sessions.store import Reader, Store  # noqa: E402


def bare_env(episodes: int) -> tuple[int, float]:
    """(steps, seconds) of the env alone with uniformly random answers."""
    plugin = get_plugin("mnist")
    env = plugin.make_env(plugin.options({}))
    rng = np.random.default_rng(0)
    steps = 0
    t0 = time.perf_counter()
    for i in range(episodes):
        env.reset(seed=i)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(int(rng.integers(0, 11)))
            done = terminated or truncated
            steps += 1
    return steps, time.perf_counter() - t0


class _Timed:
    """Seconds spent in `domains.mnist.batch.run_batch` (the domain's share of a batched run)."""

    def __init__(self):
        self.seconds = 0.0
        self._run = mnist_batch.run_batch

    def __call__(self, *args, **kwargs):
        t0 = time.perf_counter()
        try:
            return self._run(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t0


def study(protocol, text, participants: int, db: Path | str, batched: bool) -> tuple[int, float, float]:
    """(steps, seconds, of them in the domain's run_batch) of a dry run: to a database file
    as ``simulate-study`` runs it, or ``":memory:"`` with steps written per episode as
    ``simulate`` and ``power`` run it."""
    timed = _Timed()
    mnist_batch.run_batch = timed
    t0 = time.perf_counter()
    try:
        if db == ":memory:":
            store = Store(db, batch_steps=True)
            s = Study(protocol, store, text)
            try:
                run_participants(s, participants, progress=False, batched=batched)
            finally:
                s.retrainer.shutdown()
            seconds = time.perf_counter() - t0
            steps = store.read.query("SELECT COUNT(*) AS n FROM steps")[0]["n"]
            store.close()
            return int(steps), seconds, timed.seconds
        with dry_run_store(db, protocol.name) as store:
            s = Study(protocol, store, text)
            try:
                run_participants(s, participants, progress=False, batched=batched)
            finally:
                s.retrainer.shutdown()
        seconds = time.perf_counter() - t0
    finally:
        mnist_batch.run_batch = timed._run
    store = Reader.open(db)
    try:
        steps = store.query("SELECT COUNT(*) AS n FROM steps")[0]["n"]
    finally:
        store.close()
    return int(steps), seconds, timed.seconds


def same_rows(a: Path, b: Path) -> bool:
    """The two stores' episodes and steps, ids and clocks aside, are the same."""
    import sqlite3

    def rows(path):
        db = sqlite3.connect(path)
        try:
            return db.execute(
                "SELECT p.pid, e.schedule_index, e.condition, e.env_seed, e.assistant_seed, e.user_seed, e.task, e.answer, "
                "s.t, s.ambient, s.shown, s.action, s.reward, s.measures FROM steps s JOIN episodes e ON s.episode_id = e.id "
                "JOIN participants p ON e.participant_id = p.id ORDER BY p.pid, e.schedule_index, s.t"
            ).fetchall()
        finally:
            db.close()

    return rows(a) == rows(b)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--participants", type=int, default=12, help="simulated participants of the batched run (default 12)")
    ap.add_argument("--one-by-one", type=int, default=12, help="simulated participants of the one-by-one run (default 12)")
    ap.add_argument("--episodes", type=int, default=None, help="episodes per block (default: the protocol's, 200)")
    ap.add_argument("--env-episodes", type=int, default=3000)
    ap.add_argument("--power-studies", type=int, default=200)
    ap.add_argument("--power-protocol", default="mnist", help="a shipped protocol's name or a file (default mnist)")
    ap.add_argument("--skip-power", action="store_true")
    args = ap.parse_args()

    plugin = get_plugin("mnist")
    plugin.prepare(plugin.options({}))
    path = shipped_protocol("mnist_sim")
    data = yaml.safe_load(read_protocol_text(path))
    if args.episodes:
        for block in data["blocks"]:
            block["episodes"] = args.episodes
    protocol, text = validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)
    per_episode = 28

    steps, dt = bare_env(args.env_episodes)
    floor = steps / dt
    print(f"bare env, random answers        : {floor:>9,.0f} steps/s {floor / per_episode:>8,.0f} episodes/s ({steps} steps in {dt:.2f} s)")
    with tempfile.TemporaryDirectory() as tmp:
        dbs = {}
        for batched, n in ((True, args.participants), (False, args.one_by_one)):
            if n <= 0:
                continue
            db = Path(tmp) / f"{'batched' if batched else 'one'}.sqlite"
            steps, dt, domain = study(protocol, text, n, db, batched)
            dbs[batched] = (db, n)
            rate = steps / dt
            print(
                f"simulate-study mnist_sim, {'batched   ' if batched else 'one by one'}: {rate:>9,.0f} steps/s "
                f"{rate / per_episode:>8,.1f} episodes/s, {floor / rate:5.1f}x the env ({n} participants, {steps} steps in {dt:.2f} s"
                + (f"; {domain:.2f} s of it in the domain's run_batch, the rest runner and store)" if batched else ")")
            )
        if args.participants > 0:
            steps, dt, domain = study(protocol, text, args.participants, ":memory:", True)
            rate = steps / dt
            print(
                f"the same, batched, in-memory store (as simulate and power): {rate:>9,.0f} steps/s, {floor / rate:5.1f}x the env "
                f"({dt:.2f} s, {domain:.2f} s in run_batch)"
            )
        if len(dbs) == 2 and dbs[True][1] == dbs[False][1]:
            print(f"the two stores hold the same rows: {same_rows(dbs[True][0], dbs[False][0])}")

    if not args.skip_power:
        power = str(Path(args.power_protocol)) if args.power_protocol.endswith((".yaml", ".yml")) else args.power_protocol
        cmd = [
            str(ROOT / ".venv" / "bin" / "ase-study"),
            "power",
            power,
            "--participants",
            "12",
            "--studies",
            str(args.power_studies),
            "--workers",
            "2",
        ]
        t0 = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        print(f"ase-study power {power} --participants 12 --studies {args.power_studies} --workers 2: {dt:.1f} s (exit {out.returncode})")
        print("\n".join("    " + line for line in (out.stdout or out.stderr).strip().splitlines()[-8:]))


if __name__ == "__main__":
    main()
