"""An honest participant while another connection floods the server or sends 40 MB messages.

A study server (``StudyApp`` as ``ase-study serve`` runs it, typed links) runs in a child
process of its own; an honest participant plays it in headless Chromium (playwright); the
attacker is a raw websocket client in another child process (``tests/raw_ws.py``: it
registers as a tab with ``?pid=ATTACK1``, finds its hidden channel input and floods it with
changing values at full speed, reconnecting whenever it is closed; or sends channel values of
40 MB). Each phase is a new participant:

- turn-based (gridnav): the latency of a step, measured in the page: key down to the next
  frame on screen (``performance.now()``), median and p99 over ``--steps`` steps;
- real-time (lander, 15 steps/s): frames the page received per second while its task ran,
  arrow keys held in turns.

Phases: ``baseline`` (nobody else), ``flood``, ``big`` and ``baseline2`` (the baseline again:
how far the machine's load moved it during the run); ``--mode before`` runs the server
with the gate only (`study_app.web.gate`: the attacker has a valid typed id, so it is let in)
and no per-connection limits (viser's own 50 MiB, no budget, the old channel), ``after`` with
`study_app.web.inbound` too. Printed per phase: the figures, the attacker's messages and CPU
seconds (it runs on the same machine: what it burns, the server and browser lack), the
server's CPU seconds, its peak RSS (VmHWM) and the load average (the machine may be shared:
compare within a run). In ``after`` mode the server also reports what the honest page sent (its peak messages per
second, over any 1 s, and its longest message): what the budget must allow.

    .venv/bin/python benchmarks/bench_flood.py [--mode before,after] [--task gridnav,lander] [--steps 40]

The honest participant is a real browser, or with ``--player bot`` the scripted participant of
``ase-study bot`` (`study_app.bot`: key down to the next new frame, as it measures; real-time
keys held), which needs no browser and is what an experimenter load-tests a deployment with.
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

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PROTOCOLS = {"gridnav": ROOT / "tests" / "data" / "gridnav_small.yaml", "lander": ROOT / "tests" / "data" / "lander_small.yaml"}
RAW_WS = ROOT / "tests" / "raw_ws.py"
CHROMIUM = os.environ.get("ASE_CHROMIUM", "/usr/bin/chromium")


# -- the server, in its own process ------------------------------------------------------------
def serve(mode: str, protocol: str, db: str) -> None:
    """The child: a StudyApp on a free port; prints its base URL, then on stdin's end one JSON
    line (the honest connections' peak rate and longest message; inbound's figures)."""
    import collections

    from study_app.serving.app import StudyApp
    from study_app.serving.server import StudyServer
    from study_app.web import inbound
    from study_app.web.door import Door

    seen: dict[str, list] = collections.defaultdict(list)
    if mode == "before":  # as the server was before study_app.web.inbound (issue 23), the gate kept
        from study_app.web import keys

        def gate_only(self):  # viser's own message limits; the gate (who may connect) as it is now
            return Door(check_request=self._gate.check_request, on_response=self._gate.on_response)

        StudyServer._door = gate_only
        keys.MAX_VALUE = keys.MAX_EVENTS = sys.maxsize  # no cap on the channel's value
        keys.MAX_DEPTH = sys.getrecursionlimit()
        keys.Channel._pull = lambda self, target: self.feed(target.value)  # a pool job per update, all parked on the lock
    else:
        admit = inbound.Inbound._admit

        def counted(self, meter, raw):
            if meter.pid != "ATTACK1":
                seen[meter.address].append((time.monotonic(), len(raw)))
            return admit(self, meter, raw)

        inbound.Inbound._admit = counted
    app = StudyApp(Path(protocol), Path(db), port=0, participant_options={"min_dwell_s": 0.0})
    print(app.server.url, flush=True)
    sys.stdin.read()
    honest = {"peak_per_s": 0, "longest_bytes": 0}
    for stamps in seen.values():
        ts = np.array([t for t, _ in stamps])
        honest["peak_per_s"] = max(honest["peak_per_s"], int(max(np.searchsorted(ts, ts + 1.0) - np.arange(len(ts)))))
        honest["longest_bytes"] = max(honest["longest_bytes"], max(n for _, n in stamps))
    figures = app.server.inbound.figures() if mode == "after" else {}
    print(json.dumps({"honest": honest, "inbound": figures}), flush=True)
    app.close()


class Server:
    def __init__(self, mode: str, task: str, tmp: Path):
        src = PROTOCOLS[task].read_text() + "\nlinks: typed\n"
        protocol = tmp / f"{task}.yaml"
        protocol.write_text(src)
        cmd = [sys.executable, __file__, "--serve", mode, str(protocol), str(tmp / f"{task}-{mode}.sqlite")]
        self.log = tmp / f"{task}-{mode}.log"  # the server's stderr (a pipe nobody reads would fill and block it)
        with self.log.open("w") as err:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=err, text=True, cwd=ROOT)
        self.url = self.proc.stdout.readline().strip()
        if not self.url:
            raise SystemExit(f"bench_flood: the server did not start: {self.log.read_text()[-2000:]}")

    def log_lines(self) -> int:
        return len(self.log.read_text(errors="replace").splitlines())

    def memory_mib(self) -> dict[str, float]:
        lines = Path(f"/proc/{self.proc.pid}/status").read_text().splitlines()
        kib = {k: int(v.split()[0]) for k, v in (ln.split(":", 1) for ln in lines) if k in ("VmRSS", "VmHWM")}
        return {"rss": kib["VmRSS"] / 1024, "peak": kib["VmHWM"] / 1024}

    def cpu_s(self) -> float:
        return cpu_s(self.proc.pid)

    def close(self) -> dict:
        self.proc.stdin.close()
        try:
            out = self.proc.stdout.readline()
            self.proc.wait(30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out = ""
        return json.loads(out) if out.strip() else {}


def cpu_s(pid: int) -> float:
    """CPU seconds (user + system) process ``pid`` has used so far."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Attacker:
    """tests/raw_ws.py in a child process: ``flood`` (until stopped) or ``big`` (COUNT messages)."""

    def __init__(self, kind: str, url: str, big_count: int, nice: int = 0):
        args = ["flood", url, "3600"] if kind == "flood" else ["big", url, str(big_count), "40"]
        self.proc = subprocess.Popen(
            ["nice", "-n", str(nice)] * bool(nice) + [sys.executable, str(RAW_WS), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            cwd=ROOT,
        )

    def stop(self) -> dict:
        cpu = None
        if self.proc.poll() is None:
            cpu = cpu_s(self.proc.pid)
            self.proc.terminate()
        try:
            out, _ = self.proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out = ""
        report = json.loads(out.strip().splitlines()[-1]) if out.strip() else {"note": "stopped before it reported"}
        report["cpu_s"] = cpu
        return report


# -- the honest participant (Chromium) ---------------------------------------------------------
def play_gridnav(page, steps: int, on_task) -> list[float]:
    from browser_helpers import step_latencies

    return step_latencies(page, steps, on_task)


def play_lander(page, on_task, deadline_s: float = 180.0) -> tuple[float, float]:
    """(frames received per second while the task page was up, seconds measured)."""
    from browser_helpers import current_page, task_turns

    frames = seconds = 0.0
    for k, _ in enumerate(task_turns(page, deadline_s, on_task)):
        key = ("ArrowLeft", "ArrowRight")[k % 2]
        n0, t0 = page.evaluate("[window.__ase.nf, performance.now()]")
        page.keyboard.down(key)
        time.sleep(0.5)
        page.keyboard.up(key)
        time.sleep(0.5)
        n1, t1 = page.evaluate("[window.__ase.nf, performance.now()]")
        if current_page(page) == "task":
            frames += n1 - n0
            seconds += (t1 - t0) / 1000
    return (frames / seconds if seconds else float("nan")), seconds


def phase(browser, server: Server, task: str, kind: str, pid: str, steps: int, big_count: int, nice: int = 0) -> dict:
    ctx = browser.new_context(viewport={"width": 1000, "height": 760})
    page = ctx.new_page()
    page.goto(f"{server.url}?pid={pid}")
    page.wait_for_function("window.__ase !== undefined && window.__ase.el !== null", timeout=60000)
    attacker: list[Attacker] = []
    out: dict = {}

    def on_task():
        if kind != "baseline":
            attacker.append(Attacker(kind, server.url, big_count, nice))
            time.sleep(1.0)  # the attack is under way before measuring

    cpu0, t0 = server.cpu_s(), time.monotonic()
    try:
        if task == "gridnav":
            lat = play_gridnav(page, steps, on_task)
            out: dict = {
                "steps": len(lat),
                "median_ms": float(np.median(lat)) if lat else None,
                "p99_ms": float(np.percentile(lat, 99)) if lat else None,
            }
        else:
            fps, secs = play_lander(page, on_task)
            out = {"fps": fps, "seconds": secs}
    finally:
        out["attacker"] = attacker[0].stop() if attacker else {}
        ctx.close()
    out["server_cpu_s"], out["wall_s"] = server.cpu_s() - cpu0, time.monotonic() - t0
    out["memory_mib"] = server.memory_mib()
    out["load"] = os.getloadavg()[0]
    return out


def phase_bot(server: Server, task: str, kind: str, pid: str, steps: int, big_count: int, nice: int = 0, seconds: float = 12.0) -> dict:
    """`phase` with ``ase-study bot`` as the honest participant: the attack starts once its
    task shows frames; what is measured is what came after."""
    import threading

    from study_app.bot.scripted import Bot

    bot = Bot(f"{server.url}?pid={pid}", timeout=60)
    thread = threading.Thread(target=bot.run, daemon=True)
    cpu0, t0 = server.cpu_s(), time.monotonic()
    thread.start()
    attacker: list[Attacker] = []
    out: dict = {}
    try:
        end = time.monotonic() + 120
        while bot.frames < 3 and bot.end is None and time.monotonic() < end:
            time.sleep(0.05)
        if kind != "baseline":
            attacker.append(Attacker(kind, server.url, big_count, nice))
            time.sleep(1.0)  # the attack is under way before measuring
        n0, l0, m0 = bot.frames, len(bot.latencies), time.monotonic()
        if task == "gridnav":
            while len(bot.latencies) - l0 < steps and bot.end is None and time.monotonic() < end + 120:
                time.sleep(0.05)
            lat = [x * 1000 for x in bot.latencies[l0:]]
            out = {
                "steps": len(lat),
                "median_ms": float(np.median(lat)) if lat else None,
                "p99_ms": float(np.percentile(lat, 99)) if lat else None,
            }
        else:
            time.sleep(seconds)
            out = {"fps": (bot.frames - n0) / (time.monotonic() - m0), "seconds": time.monotonic() - m0}
    finally:
        out["attacker"] = attacker[0].stop() if attacker else {}
        bot.stop()
        thread.join(10)
    out["server_cpu_s"], out["wall_s"] = server.cpu_s() - cpu0, time.monotonic() - t0
    out["memory_mib"] = server.memory_mib()
    out["load"] = os.getloadavg()[0]
    return out


def run(args) -> list[dict]:
    from playwright.sync_api import sync_playwright

    sys.path.insert(0, str(ROOT / "tests" / "browser"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox", "--disable-gpu"], headless=True)
        for mode in args.mode.split(","):
            for task in args.task.split(","):
                server = Server(mode, task, Path(tmp))
                try:
                    # the baseline again at the end: how far the machine's load moves it in one run
                    for i, name in enumerate(("baseline", "flood", "big", "baseline2")):
                        kind = name.rstrip("2")
                        count = args.big_before if mode == "before" else args.big_after
                        pid = f"P{i + 1:02d}"
                        if args.player == "bot":
                            r = phase_bot(server, task, kind, pid, args.steps, count, args.attacker_nice)
                        else:
                            r = phase(browser, server, task, kind, pid, args.steps, count, args.attacker_nice)
                        r.update(mode=mode, task=task, phase=name, player=args.player)
                        rows.append(r)
                        print(_line(r), flush=True)
                finally:
                    report = server.close()
                    print(f"  {mode} {task}: the server logged {server.log_lines():,} lines", flush=True)
                    if report:
                        print(
                            f"  {mode} {task}: the honest pages sent at most {report['honest']['peak_per_s']} messages in 1 s, "
                            f"the longest {report['honest']['longest_bytes']:,} bytes; inbound {report['inbound']}",
                            flush=True,
                        )
        browser.close()
    return rows


def _line(r: dict) -> str:
    if r["task"] == "gridnav":
        fig = f"step latency median {r['median_ms']:.0f} ms, p99 {r['p99_ms']:.0f} ms ({r['steps']} steps)" if r["steps"] else "no steps"
    else:
        fig = f"{r['fps']:.1f} frames/s over {r['seconds']:.0f} s"
    a = r["attacker"]
    att = ""
    if "sent" in a and "connections" in a:
        att = f"; attacker sent {a['sent']:,} in {a['connections']} connections ({a['closed_by_server']} closed by the server)"
    elif "count" in a:
        att = f"; attacker sent {a['sent']} of {a['count']} x {a['megabytes']:g} MB ({a['refused']} refused)"
    if a.get("cpu_s") is not None:
        att += f", attacker CPU {a['cpu_s']:.1f} s"
    m = r["memory_mib"]
    mem = f"server RSS {m['rss']:.0f} MiB, peak {m['peak']:.0f} MiB"
    cpu = f"server CPU {r['server_cpu_s']:.1f} s in {r['wall_s']:.0f} s"
    return f"{r['mode']:6s} {r['task']:7s} {r['phase']:9s} {fig}{att}; {cpu}; {mem}; load {r['load']:.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mode", default="before,after", help="before (no limits), after (study_app.web.inbound), or both")
    ap.add_argument("--task", default="gridnav,lander")
    ap.add_argument("--steps", type=int, default=40, help="gridnav steps measured per phase")
    ap.add_argument("--big-before", type=int, default=2, help="40 MB messages sent to a server without limits (each costs it ~800 MB)")
    ap.add_argument("--big-after", type=int, default=20, help="40 MB messages sent to a server with limits")
    ap.add_argument(
        "--attacker-nice",
        type=int,
        default=0,
        help="run the attacker at this niceness (it shares this machine's cores; a remote one would not)",
    )
    ap.add_argument(
        "--player", choices=("chromium", "bot"), default="chromium", help="the honest participant: headless Chromium or ase-study bot"
    )
    ap.add_argument("--json", action="store_true", help="also print every figure as one JSON line")
    ap.add_argument("--serve", nargs=3, metavar=("MODE", "PROTOCOL", "DB"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.serve:
        serve(*args.serve)
        return
    rows = run(args)
    if args.json:
        print(json.dumps(rows))


if __name__ == "__main__":
    main()
