"""Car Racing's ASE condition in the browser: the rate it delivers, the lag, and where a step goes.

A study server (``StudyApp``, as ``ase-study serve`` runs it) plays Car Racing with the
observation delay, ASE only, to N headless Chromium pages at once (playwright, in a child
process, so that the server process's CPU time is the server's alone). Each page holds
the arrow keys in the browser test's pattern. Printed for each N:

- steps/s delivered against the 20 steps/s target (the worst participant, and the median),
  from the store's ``frame_sent`` times as the browser test measures it; frames the pages
  received;
- lag in steps (median and p95 over the steps a key event landed on);
- ms per step of every stage on the stepping thread (the env's physics and pygame drawing,
  the world model's RNN step and VAE encode, the VAE decode of a predicted frame, the
  enlargement, the JPEG encoding, the websocket send through viser, the store's commit),
  the clock's sleep and how late it woke;
- the server process's CPU ms per step and the browsers' (Chromium and playwright) CPU
  ms per step, and the load average (the machine may be shared).

``--capacity`` then finds the real-time sessions one server holds at >= 0.99 of the rate
(doubling, as `bench_capacity` does for the lander): stand-in participants that draw and
JPEG-encode every frame as the browser participant does, without a websocket.

The world model's networks have the same shapes in every preset (the presets differ in
training only), so the step's cost does not depend on the preset; the tiny one loads
from the test cache (`domains.carracing.testing`).

    .venv/bin/python benchmarks/bench_carracing_browser.py [--participants 1,4] [--steps 200] [--capacity]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
RATE = 20.0
PATTERN = [("ArrowLeft", 0.5), (None, 0.3), ("ArrowRight", 0.5), (None, 0.3)]


# -- the per-stage profile (the server process) ----------------------------------------------
class Profile:
    """Milliseconds spent in each wrapped function, per call, from every thread."""

    def __init__(self):
        self.ms: dict[str, list[float]] = defaultdict(list)
        self.cpu: dict[str, float] = defaultdict(float)
        self.late: list[float] = []
        self._lock = threading.Lock()

    def add(self, stage: str, ms: float, cpu_ms: float = 0.0) -> None:
        with self._lock:
            self.ms[stage].append(ms)
            self.cpu[stage] += cpu_ms

    def wrap(self, owner, name: str, stage: str) -> None:
        inner = getattr(owner, name)

        def timed(*args, **kwargs):
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                return inner(*args, **kwargs)
            finally:
                self.add(stage, 1000 * (time.perf_counter() - t0), 1000 * (time.thread_time() - c0))

        setattr(owner, name, timed)

    def clear(self) -> None:
        with self._lock:
            self.ms.clear()
            self.cpu.clear()
            self.late.clear()


STAGES = [
    ("env step (physics + pygame drawing)", "domains.carracing.env", "ObservationDelay", "step"),
    ("world model: RNN step + encode/predict", "domains.carracing.conditions", "WorldModelASE", "step"),
    ("  of which VAE encode (live frame)", "domains.carracing.networks", "WorldModel", "encode"),
    ("screen frame (decode + enlarge)", "domains.carracing.render", "CarRacingScreen", "frame"),
    ("  of which VAE decode (predicted frame)", "domains.carracing.networks", "WorldModel", "decode"),
    ("image encoding (JPEG)", "study_app.participation.screen_feed", None, "encode_frame"),
    ("websocket send (viser)", "study_app.web.view", "ClientView", "push_frame"),
    ("store commit", "sessions.store", "Store", "append_step"),
    ("participant.act (all of the above on the frame)", "study_app.participation.participant", "BrowserParticipant", "act"),
]


def install(profile: Profile) -> None:
    import importlib

    from assistant import loop

    for stage, module, cls, name in STAGES:
        mod = importlib.import_module(module)
        profile.wrap(getattr(mod, cls) if cls else mod, name, stage)

    tick = loop.RealTimeClock.tick

    def timed_tick(self):
        t0 = time.perf_counter()
        due = self._next
        tick(self)
        now = time.perf_counter()
        profile.add("clock: sleeping to the deadline", 1000 * (now - t0))
        if due is not None:
            profile.late.append(1000 * (time.monotonic() - due))

    loop.RealTimeClock.tick = timed_tick


# -- CPU time of the browsers (the child process and its descendants) ------------------------
def tree_cpu_s(root: int) -> float:
    """CPU seconds (user + system) of ``root`` and every live descendant (Linux /proc)."""
    tick = os.sysconf("SC_CLK_TCK")
    children: dict[int, list[int]] = defaultdict(list)
    stat: dict[int, float] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            text = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2 :].split()
        children[int(fields[1])].append(int(entry))
        stat[int(entry)] = (int(fields[11]) + int(fields[12]) + int(fields[13]) + int(fields[14])) / tick
    total, todo = 0.0, [root]
    while todo:
        p = todo.pop()
        total += stat.get(p, 0.0)
        todo.extend(children.get(p, ()))
    return total


# -- the browsers (a child process) -----------------------------------------------------------
async def _drive(page, url: str) -> list:
    await page.goto(url)
    await page.wait_for_function("window.__ase !== undefined && window.__ase.el !== null", timeout=30000)
    current = "(() => { const e = document.querySelector('[data-ase-page]'); return e && e.dataset.asePage; })()"
    k = 0
    while True:
        now = await page.evaluate(current)
        if now == "closing":
            return await page.evaluate("window.__ase.fl")
        if now in ("instructions", "transition", "break", "feedback"):
            await page.click("#ase-continue")
            await page.wait_for_function(f"{current} !== {now!r}")
        elif now == "answer_task":
            await page.locator('input[name="ase-q0"]').first.check()
            await page.click("#ase-submit")
            await page.wait_for_function(f"{current} !== 'answer_task'")
        elif now == "task":
            key, hold = PATTERN[k % len(PATTERN)]
            k += 1
            if key:
                await page.keyboard.down(key)
                await asyncio.sleep(hold)
                await page.keyboard.up(key)
            else:
                await asyncio.sleep(hold)
        else:
            await asyncio.sleep(0.1)


async def _browsers(urls: list[str]) -> None:
    from playwright.async_api import async_playwright

    sys.path.insert(0, str(ROOT / "tests" / "browser"))
    from conftest import CHROMIUM, CHROMIUM_ARGS

    async with async_playwright() as pw:
        browser = await pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        pages = []
        for _ in urls:
            ctx = await browser.new_context(viewport={"width": 1000, "height": 800})
            pages.append(await ctx.new_page())
        received = await asyncio.gather(*(_drive(p, u) for p, u in zip(pages, urls)))
        cpu = tree_cpu_s(os.getpid())
        print(json.dumps({"received": received, "cpu_s": cpu}), flush=True)
        await browser.close()


# -- one run -----------------------------------------------------------------------------------
def protocol_file(folder: Path, steps: int, delay: int, condition: str = "ase") -> Path:
    from domains.carracing.testing import tiny_weights

    proto = {
        "name": f"carracing-rate-{time.time_ns()}",
        "domain": "carracing",
        "seed": 5,
        "instructions": "Hold the arrow keys to steer.",
        "options": {"weights": tiny_weights(), "delay": delay, "max_steps": steps, "scale": 6},
        "blocks": [{"name": "main", "conditions": [condition], "episodes": 1}],
    }
    path = folder / "carracing_rate.yaml"
    path.write_text(yaml.safe_dump(proto))
    return path


def _pct(a, q) -> float:
    return float(np.percentile(np.asarray(a, dtype=float), q)) if len(a) else float("nan")


def browser_run(n: int, steps: int, delay: int, profile: Profile, condition: str = "ase") -> dict:
    from study_app.serving.app import StudyApp

    with tempfile.TemporaryDirectory() as d:
        app = StudyApp(
            protocol_file(Path(d), steps, delay, condition), Path(d) / "rate.sqlite", port=0, participant_options={"min_dwell_s": 0.0}
        )
        try:
            app.wait_ready(600)
            pids = [f"R{k}" for k in range(n)]
            urls = [app.server.participant_url(p) for p in pids]
            load0 = os.getloadavg()[0]
            profile.clear()
            cpu0, wall0 = time.process_time(), time.perf_counter()
            child = subprocess.Popen(
                [sys.executable, __file__, "--browsers", json.dumps(urls)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
            )
            deadline = time.monotonic() + 120 + steps
            while child.poll() is None and not app.errors and time.monotonic() < deadline:
                time.sleep(0.2)
            if child.poll() is None:
                child.kill()
                child.wait()
                raise SystemExit(f"the server failed: {app.errors[0]!r}" if app.errors else "the browsers did not finish in time")
            stdout, stderr = child.communicate()
            cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
            load1 = os.getloadavg()[0]
            if child.returncode != 0:
                raise SystemExit(f"the browsers failed: {stderr.strip().splitlines()[-1:]}")
            out = json.loads(stdout.strip().splitlines()[-1])
            if app.errors:
                raise SystemExit(f"the server failed: {app.errors[0]!r}")
            rates, lags, shares, total_steps = [], [], [], 0
            for pid, received in zip(pids, out["received"]):
                row = app.store.read.participant(app.study.study_id, pid)
                for e in app.store.read.episodes(row["id"]):
                    st = app.store.read.steps(e["id"])
                    total_steps += len(st)
                    sent = np.array([s["frame_sent"] for s in st])
                    rates.append((len(sent) - 1) / (sent[-1] - sent[0]))
                    lags += [s["lag_steps"] for s in st if s["lag_steps"] is not None]
                    got = np.asarray(received, dtype=float).reshape(-1, 2)
                    got = got[(got[:, 1] >= 1000 * sent[0] - 1) & (got[:, 1] <= 1000 * sent[-1] + 200)]
                    shares.append(len(got) / len(st))
        finally:
            app.close()
    return {
        "n": n,
        "condition": condition,
        "rates": sorted(rates),
        "lag_median": float(np.median(lags)) if lags else float("nan"),
        "lag_p95": _pct(lags, 95),
        "received": min(shares),
        "steps": total_steps,
        "server_cpu_ms": 1000 * cpu / total_steps,
        "browser_cpu_ms": 1000 * out["cpu_s"] / total_steps,
        "wall_s": wall,
        "load": (load0, load1),
        "profile": {k: list(v) for k, v in profile.ms.items()},
        "cpu": dict(profile.cpu),
        "late": list(profile.late),
    }


def report(r: dict) -> None:
    worst, median = r["rates"][0], r["rates"][len(r["rates"]) // 2]
    print(
        f"{r['n']} participant(s), {r['condition']}: worst {worst:.2f} steps/s ({worst / RATE:.3f} of {RATE:.0f}), median {median:.2f} "
        f"({median / RATE:.3f}); pages received >= {r['received']:.3f} of the frames; lag in steps median "
        f"{r['lag_median']:.0f}, p95 {r['lag_p95']:.0f}; load average {r['load'][0]:.2f} -> {r['load'][1]:.2f}"
    )
    print(
        f"  CPU per step: server process {r['server_cpu_ms']:.1f} ms, browsers {r['browser_cpu_ms']:.1f} ms "
        f"({r['steps']} steps in {r['wall_s']:.1f} s); one core's worth of server CPU steps "
        f"{1000 / RATE / r['server_cpu_ms']:.1f} sessions at {RATE:.0f} steps/s"
    )
    steps = r["steps"]
    print(f"  {'stage (on the stepping threads)':48s} {'CPU ms/step':>11s} {'wall ms/step':>12s}  wall p95 per call")
    for stage, *_ in [*STAGES, ("clock: sleeping to the deadline",)]:
        ms = r["profile"].get(stage, [])
        if ms:
            cpu = r["cpu"].get(stage, 0.0) / steps
            print(f"  {stage:48s} {cpu:11.2f} {sum(ms) / steps:12.2f}  {_pct(ms, 95):7.2f} ms ({len(ms)} calls)")
    if r["late"]:
        print(f"  {'clock: woke after the deadline':48s} median {_pct(r['late'], 50):5.2f} ms, p95 {_pct(r['late'], 95):5.2f} ms")


# -- capacity: stand-ins, no websocket --------------------------------------------------------
class FrameDrawingClient:
    """Draws and JPEG-encodes each frame like `BrowserParticipant.act`, then holds a key."""

    def __init__(self):
        self.screen, self.sent = None, []

    def begin_episode(self, context) -> None:
        self.screen = context.screen

    def reset(self, task) -> None:
        self.screen.reset(task)

    def act(self, shown):
        from study_app.participation.frames import encode_frame

        encode_frame(self.screen.frame(shown), "jpeg")
        self.sent.append(time.monotonic())
        return (len(self.sent) // 10) % 3  # none, left, right, ten steps each

    def answer_task(self, question):
        return None


def capacity_run(n: int, steps: int, delay: int) -> tuple[float, float, float]:
    """(worst, median fraction of the rate, server CPU ms per step) of n sessions at once."""
    from sessions.protocol import parse_protocol
    from sessions.run.runner import SessionRunner, Study
    from sessions.store import Store

    with tempfile.TemporaryDirectory() as d:
        protocol = parse_protocol(protocol_file(Path(d), steps, delay).read_text())
        store = Store(str(Path(d) / "capacity.sqlite"))
        study = Study(protocol, store)
        from domains.carracing.networks import world_model_of

        world_model_of(study.options(protocol.options))  # loaded before the clock starts
        clients = [FrameDrawingClient() for _ in range(n)]
        runners = [SessionRunner(study, f"c{k:03d}", clients[k], realtime=True) for k in range(n)]
        threads = [threading.Thread(target=r.run) for r in runners]
        cpu0 = time.process_time()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        cpu = time.process_time() - cpu0
        study.retrainer.shutdown()
        store.close()
    fr = sorted((len(c.sent) - 1) / ((c.sent[-1] - c.sent[0]) * RATE) for c in clients)
    return fr[0], fr[len(fr) // 2], 1000 * cpu / sum(len(c.sent) for c in clients)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--participants", default="1,4", help="comma-separated numbers of participants at once (default 1,4; '' for none)")
    p.add_argument("--steps", type=int, default=200, help="steps per episode (default 200: 10 s)")
    p.add_argument("--delay", type=int, default=5, help="the observation delay (default 5)")
    p.add_argument("--condition", default="ase", choices=("ase", "unassisted"), help="the condition played (default ase)")
    p.add_argument("--capacity", action="store_true", help="also find the sessions one server holds at >= 0.99 of the rate")
    p.add_argument("--max", type=int, default=16, help="with --capacity: the largest number of sessions tried")
    p.add_argument("--browsers", help=argparse.SUPPRESS)  # the child process: drive these URLs
    args = p.parse_args()
    if args.browsers:
        asyncio.run(_browsers(json.loads(args.browsers)))
        return
    try:
        counts = [int(x) for x in args.participants.split(",") if x.strip()]
    except ValueError:
        raise SystemExit(f"--participants: expected comma-separated numbers, got {args.participants!r}") from None
    print(
        f"Car Racing, {args.condition}, delay {args.delay}, {args.steps} steps, target {RATE:.0f} steps/s; {os.cpu_count()} CPUs",
        flush=True,
    )
    profile = Profile()
    install(profile)
    for n in counts:
        report(browser_run(n, args.steps, args.delay, profile, args.condition))
    if args.capacity:
        held, n = 0, 1
        while n <= args.max:
            load = os.getloadavg()[0]
            worst, median, cpu = capacity_run(n, args.steps, args.delay)
            ok = worst >= 0.99
            print(
                f"{n:3d} sessions (stand-ins, no websocket): worst {worst:.3f}, median {median:.3f} of the rate; "
                f"server CPU {cpu:.1f} ms/step; load {load:.2f}{'' if ok else '  <- below 0.99'}",
                flush=True,
            )
            if not ok:
                break
            held, n = n, n * 2
        print(f"held at >= 0.99 of the rate: {held} Car Racing ASE sessions (doubling; the next step failed or was not tried)")


if __name__ == "__main__":
    main()
