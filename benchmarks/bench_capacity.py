"""How many real-time participants one server process holds at the target rate.

N lander sessions run at once in one process, as ``ase-study serve`` runs them (a thread
per participant, the runner's real-time clock at 15 steps/s, every step committed to the
store). Each stand-in participant draws and JPEG-encodes every frame as the browser
participant does, then holds a key; nothing crosses a websocket, so this measures the
server's work per step (environment, assistant, frame, store), not the network. A session
keeps up when it delivers >= 0.99 of its target steps over the measured episode.

Run: .venv/bin/python benchmarks/bench_capacity.py [--max 32] [--db postgresql://...]
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path

import yaml

from sessions.protocol import parse_protocol
from sessions.run.runner import SessionRunner, Study
from sessions.store import Store
from study_app.participation.frames import encode_frame

PROTOCOL = """
name: capacity
domain: lander
seed: 1
instructions: Land.
blocks:
  - name: main
    conditions: [unassisted]
    episodes: 1
"""


class FrameDrawingClient:
    """Draws and encodes each frame like `BrowserParticipant`, then holds one key."""

    def __init__(self):
        self.screen, self.steps, self.t0, self.t1 = None, 0, None, None

    def begin_episode(self, context) -> None:
        self.screen = context.screen

    def reset(self, task) -> None:
        self.screen.reset(task)

    def act(self, shown):
        self.t0 = self.t0 or time.perf_counter()
        encode_frame(self.screen.frame(shown), "jpeg")
        self.steps += 1
        self.t1 = time.perf_counter()
        return 0  # no engine: the lander falls for its max_steps

    def answer_task(self, question):
        return None


def run(n: int, db: str) -> tuple[float, float]:
    """(worst, median) fraction of the target rate delivered, over n sessions at once."""
    protocol = parse_protocol(yaml.safe_dump(yaml.safe_load(PROTOCOL)))
    store = Store(db)
    study = Study(protocol.model_copy(update={"name": f"capacity-{n}-{time.time_ns()}"}), store)
    clients = [FrameDrawingClient() for _ in range(n)]
    runners = [SessionRunner(study, f"c{k:03d}", clients[k], realtime=True) for k in range(n)]
    threads = [threading.Thread(target=r.run) for r in runners]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    rate = study.plugin.controls.rate_hz
    fractions = sorted((c.steps - 1) / ((c.t1 - c.t0) * rate) for c in clients if c.t1 and c.t1 > c.t0)
    study.retrainer.shutdown()
    store.close()
    return fractions[0], fractions[len(fractions) // 2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max", type=int, default=32, help="largest number of sessions tried (doubling from 1)")
    parser.add_argument("--db", default=None, help="store (default: a SQLite file in a temporary folder)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as d:
        db = args.db or str(Path(d) / "capacity.sqlite")
        held = 0
        n = 1
        while n <= args.max:
            worst, median = run(n, db)
            ok = worst >= 0.99
            print(
                f"{n:3d} sessions at 15 steps/s: worst {worst:.3f}, median {median:.3f} of the target rate"
                f"{'' if ok else '  <- below 0.99'}",
                flush=True,
            )
            if not ok:
                break
            held = n
            n *= 2
        print(f"held at >= 0.99 of the target rate: {held} sessions (doubling; the next step failed or was not tried)")


if __name__ == "__main__":
    main()
