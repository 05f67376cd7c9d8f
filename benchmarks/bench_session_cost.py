"""The server's CPU per step of one participant's session, for each shipped domain: the
figures `study_app.serving.capacity` derives ``serve``'s default ``--max-participants`` from.

Each domain's shipped protocol (its options, its costliest condition: ASE where it has
one; Car Racing with the tiny world model from the test cache, whose networks have the
shapes of every preset's) runs one session in this process as ``ase-study serve`` runs it
(`SessionRunner`, every step committed to an SQLite store), with a stand-in participant
that draws and encodes every frame as `BrowserParticipant` does (JPEG for real-time
domains, PNG otherwise) and then presses a random task key. The clock is virtual (no waiting), so the
process's CPU time over the steps is the work of a step: environment, assistant, frame,
encoding and store. Nothing crosses a websocket: `study_app.serving.capacity.VIEWER_MS`
adds viser's part, measured with a browser (`bench_carracing_browser.py`). The load average is printed with each
figure (the CPU time per step does not depend on it much; the wall time does).

    .venv/bin/python benchmarks/bench_session_cost.py [--domains gridnav,lander] [--steps 300]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
DOMAINS = ("gridnav", "indoor", "mnist", "lander", "carracing")


class StandIn:
    """Draws and encodes each frame like `BrowserParticipant`, then presses a random key."""

    def __init__(self, seed: int = 0):
        self.rng = np.random.default_rng(seed)
        self.screen, self.controls, self.steps, self.cpu = None, None, 0, 0.0

    def begin_episode(self, context) -> None:
        self.screen, self.controls = context.screen, context.controls

    def reset(self, task) -> None:
        self.screen.reset(task)

    def act(self, shown):
        from study_app.participation.frames import encode_frame

        encode_frame(self.screen.frame(shown), "jpeg" if self.controls.realtime else "png")
        self.steps += 1
        actions = list(self.controls.keys.values())
        action = actions[int(self.rng.integers(len(actions)))]
        self.screen.observe_action(action)
        return action

    def answer_task(self, question):
        return 0


def protocol_for(domain: str, steps: int) -> dict:
    """The shipped protocol's options and costliest condition, one block of episodes."""
    data = yaml.safe_load((ROOT / "protocols" / f"{domain}.yaml").read_text())
    conditions = [c for b in data["blocks"] for c in b["conditions"]]
    condition = "ase" if "ase" in conditions else conditions[-1]
    options = dict(data.get("options") or {})
    if domain in ("lander", "carracing"):
        options["max_steps"] = steps
    if domain == "carracing":  # every preset has the same networks, so the same cost per step
        from domains.carracing.testing import tiny_weights

        options["weights"] = tiny_weights()
    return {
        "name": f"cost-{domain}-{time.time_ns()}",
        "domain": domain,
        "seed": 3,
        "instructions": "Play.",
        "options": options,
        "blocks": [{"name": "main", "conditions": [condition], "episodes": 200}],
    }


def measure(domain: str, steps: int) -> dict:
    from sessions.protocol import parse_protocol
    from sessions.run.runner import SessionRunner, Study
    from sessions.store import Store

    data = protocol_for(domain, steps)
    with tempfile.TemporaryDirectory() as d:
        store = Store(Path(d) / "cost.sqlite")
        study = Study(parse_protocol(yaml.safe_dump(data)), store)
        study.plugin.prepare(study.options(study.protocol.options))
        client = StandIn()
        runner = SessionRunner(study, "c000", client, realtime=False)
        load0 = os.getloadavg()[0]
        cpu0, wall0 = time.process_time(), time.perf_counter()
        items = [it for it in runner.schedule if it.kind == "episode"]
        n = 0
        while client.steps < steps and n < len(items):
            runner.run_episode(items[n], n + 1, len(items))
            n += 1
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
        load1 = os.getloadavg()[0]
        study.retrainer.shutdown()
        store.close()
    controls = study.plugin.controls
    return {
        "domain": domain,
        "condition": data["blocks"][0]["conditions"][0],
        "realtime": bool(controls.realtime),
        "rate_hz": controls.rate_hz,
        "steps": client.steps,
        "episodes": n,
        "cpu_ms_per_step": round(1000 * cpu / client.steps, 2),
        "wall_ms_per_step": round(1000 * wall / client.steps, 2),
        "load": [round(load0, 1), round(load1, 1)],
        "cores": len(os.sched_getaffinity(0)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domains", default=",".join(DOMAINS))
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    for domain in args.domains.split(","):
        row = measure(domain, args.steps)
        if args.json:
            print(json.dumps(row), flush=True)
        else:
            print(
                f"{row['domain']:10} {row['condition']:11} {'real-time' if row['realtime'] else 'turn-based':10} "
                f"{row['cpu_ms_per_step']:7.2f} CPU ms/step  {row['wall_ms_per_step']:7.2f} wall ms/step  "
                f"{row['steps']} steps  load {row['load'][0]}-{row['load'][1]} on {row['cores']} cores",
                flush=True,
            )


if __name__ == "__main__":
    main()
