"""What anonymous connections cost the server (issue 23); prints figures, not a test.

A `StudyServer` (typed ids, the default) runs in a child process; this one, as the attacker:

- ``--handshakes N`` websocket handshakes in a row with no link (what viser's client sent
  before the gate): wall time, and the server's CPU seconds (``/proc/PID/stat``) for them;
- ``--idle M`` such connections opened at once and held: the server's RSS (``/proc/PID/status``)
  before and while they are held (refused ones leave nothing to hold).

Run it against another checkout (e.g. the commit before the gate) with ``--source DIR``: the
child imports ``study_app`` from there, so the two figures come from the same machine and run.

    nice -n 10 .venv/bin/python benchmarks/bench_gate.py [--handshakes 1000] [--idle 400] [--source DIR]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import viser
import websockets.asyncio.client
import websockets.sync.client
from websockets.exceptions import InvalidStatus

ROOT = Path(__file__).resolve().parent.parent
SERVER = """
import sys
# the checkout in argv[1], not the one installed in editable mode (its finder would win over sys.path)
sys.meta_path = [f for f in sys.meta_path if "Editable" not in getattr(f, "__name__", type(f).__name__)]
sys.path.insert(0, sys.argv[1])
import study_app
assert study_app.__file__.startswith(sys.argv[1]), study_app.__file__
from study_app.serving.server import StudyServer
s = StudyServer("127.0.0.1", 0)
print(s.port, flush=True)
sys.stdin.read()
s.stop()
"""
TICK = os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK  # utime + stime


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def handshakes(url: str, n: int) -> dict:
    refused = accepted = 0
    for _ in range(n):
        try:
            websockets.sync.client.connect(url, subprotocols=[f"viser-v{viser.__version__}"], open_timeout=10).close()
            accepted += 1
        except InvalidStatus:
            refused += 1
    return {"refused": refused, "accepted": accepted}


async def hold(url: str, m: int, seconds: float, pid: int) -> dict:
    async def one():
        try:
            return await websockets.asyncio.client.connect(url, subprotocols=[f"viser-v{viser.__version__}"], open_timeout=30)
        except (InvalidStatus, OSError, TimeoutError):
            return None

    conns = await asyncio.gather(*(one() for _ in range(m)))
    held = [c for c in conns if c is not None]
    await asyncio.sleep(seconds)
    rss = rss_mb(pid)
    await asyncio.gather(*(c.close() for c in held))
    return {"held": len(held), "rss_mb": rss}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--handshakes", type=int, default=1000)
    ap.add_argument("--idle", type=int, default=400)
    ap.add_argument("--source", type=Path, default=ROOT, help="the checkout whose study_app the server runs")
    args = ap.parse_args()
    source = str(args.source.resolve())
    proc = subprocess.Popen([sys.executable, "-c", SERVER, source], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        port = int(proc.stdout.readline())
        url = f"ws://127.0.0.1:{port}/"
        time.sleep(1.0)
        out: dict = {"source": str(args.source), "rss_start_mb": round(rss_mb(proc.pid), 1)}
        c0, t0 = cpu_s(proc.pid), time.perf_counter()
        out["handshakes"] = handshakes(url, args.handshakes)
        out["handshakes_wall_s"] = round(time.perf_counter() - t0, 2)
        time.sleep(1.0)  # what the server does after the last one (viser's teardown of accepted ones)
        out["handshakes_server_cpu_s"] = round(cpu_s(proc.pid) - c0, 2)
        time.sleep(2.0)
        before = rss_mb(proc.pid)
        idle = asyncio.run(hold(url, args.idle, 3.0, proc.pid))
        out["idle"] = {
            "attempts": args.idle,
            "held": idle["held"],
            "rss_before_mb": round(before, 1),
            "rss_while_held_mb": round(idle["rss_mb"], 1),
        }
        out["idle"]["rss_added_mb"] = round(idle["rss_mb"] - before, 1)
        print(json.dumps(out, indent=1))
    finally:
        proc.stdin.close()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()


if __name__ == "__main__":
    main()
