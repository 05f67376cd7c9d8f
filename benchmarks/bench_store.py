"""Store and retraining figures.

1. Durable step appends per second (one committed transaction per step, as the runner does),
   with synchronous=NORMAL (the default) and FULL.
2. The time a participant waits between episodes while theta is refit on the pooled data of
   12 gridnav participants (10 baseline episodes each, 120 episodes), measured through the
   real Retrainer and store.

Run: .venv/bin/python benchmarks/bench_store.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from assistant.loop import Step
from sessions.protocol import load_protocol
from sessions.protocol.schedule import build_schedule
from sessions.run.runner import Study
from sessions.run.simulate import simulate_study
from sessions.store import Store

ROOT = Path(__file__).resolve().parent.parent


def bench_appends(tmp: Path, durable: bool, n: int = 5000, batch: bool = False, db: str | None = None, pid: str = "p") -> float:
    store = Store(db or tmp / f"appends-{durable}-{batch}.sqlite", durable=durable, batch_steps=batch)
    study = store.ensure_study("bench", "gridnav", 0, "")
    p = store.add_or_resume_participant(study, pid)
    item = build_schedule(load_protocol(ROOT / "protocols/gridnav.yaml"), 0)[0]
    ep = store.begin_episode(p["id"], item, 0, {"env": 1, "assistant": 2, "user": 3}, None, 5)
    t0 = time.perf_counter()
    for t in range(n):
        store.append_step(ep, Step(t, 17, 42, 2, 0.0, {"distance": 0.5, "at_goal": False}), {"frame_sent": time.time(), "lag_steps": 0})
    store.finish_episode(ep, None, None, 5)
    rate = n / (time.perf_counter() - t0)
    store.close()
    return rate


def bench_postgres(tmp: Path, writers: int = 4, n: int = 2000) -> None:
    """The same appends to PostgreSQL (a throwaway server from Debian's binaries, as the
    tests start one; fsync off there, so this is the protocol's cost, not the disk's), by
    one writer and by ``writers`` at once (servers sharing the database)."""
    import sys
    import threading

    sys.path.insert(0, str(ROOT / "tests"))
    try:
        from postgres_server import PostgresServer
    except ImportError:
        return
    try:
        server = PostgresServer().start()
    except RuntimeError as exc:
        print(f"postgresql: not measured ({exc})")
        return
    try:
        print(f"step appends, PostgreSQL, one writer: {bench_appends(tmp, False, n=n, db=server.new_database()):,.0f} committed steps/s")
        url = server.new_database()
        Store(url).close()
        rates: list[float] = []
        t0 = time.perf_counter()
        threads = [
            threading.Thread(target=lambda k=k: rates.append(bench_appends(tmp, False, n=n, db=url, pid=f"w{k}"))) for k in range(writers)
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert len(rates) == writers, "a writer failed"
        total = writers * n / (time.perf_counter() - t0)
        print(f"step appends, PostgreSQL, {writers} writers at once: {total:,.0f} committed steps/s in all")
    finally:
        server.stop()


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for durable in (False, True):
            print(f"step appends, synchronous={'FULL' if durable else 'NORMAL'}: {bench_appends(tmp, durable):,.0f} committed steps/s")
        print(f"step appends, batched per episode (simulations): {bench_appends(tmp, False, batch=True):,.0f} steps/s")
        bench_postgres(tmp)

        # 12 participants' baseline data: a dry run of the gridnav protocol without its ASE block
        protocol = load_protocol(ROOT / "protocols/gridnav.yaml")
        baseline_only = protocol.model_copy(update={"blocks": protocol.blocks[:2]})
        path = tmp / "baseline.yaml"
        import yaml

        path.write_text(yaml.safe_dump(baseline_only.model_dump(mode="json")))
        db = tmp / "pooled.sqlite"
        t0 = time.perf_counter()
        simulate_study(path, 12, db, progress=False)
        print(f"dry run of 12 participants x 13 episodes: {time.perf_counter() - t0:.1f} s")

        store = Store(db)
        study = Study(protocol, store)  # the full protocol, bound to the same store
        people = store.read.participants(study.study_id)
        last = people[-1]
        item = next(it for it in build_schedule(protocol, last["idx"]) if it.kind == "episode" and it.retrain_before)
        waits = []
        for _ in range(3):
            store.conn.execute("DELETE FROM model_versions")
            study.retrainer._pending.clear()
            waits.append(study.retrainer.ensure(last, item, item.retrain_before, wait=True))
        episodes = study.retrainer.training_episodes(last, item, item.retrain_before)
        ids, demos = [ep["id"] for ep in episodes], study.retrainer.demos(episodes)
        v = store.read.latest_model(study.study_id, last["id"])
        import json

        print(
            f"refit on the pooled data of {len(people)} participants ({len(ids)} episodes, {sum(len(d.actions) for d in demos)} steps): "
            f"wait median {np.median(waits):.2f} s (runs: {', '.join(f'{w:.2f}' for w in waits)}), "
            f"theta_hat = {json.loads(v['params'])['theta']:.4f}, {len(json.loads(v['losses']))} Adam iterations"
        )
        study.retrainer.shutdown()
        store.close()


if __name__ == "__main__":
    main()
