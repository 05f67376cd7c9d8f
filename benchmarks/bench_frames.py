"""Real-time frame streaming through the browser path: frames/s received, latency, step lag.

Runs the synthetic real-time domain (``study_app.serving.synthetic``: held keys, frames drawn with
numpy, ``--size`` like Lunar Lander's 600x400) through ``assistant.loop.run_episode`` with a
``RealTimeClock`` and one `BrowserParticipant` per headless Debian Chromium tab (each in its
own browser context), at each ``--rates`` with each ``--participants`` count at once. The
driver holds keys down and up in every tab. Prints, per configuration:

- sent/s: frames the server handed to viser per second, per participant;
- shown/s: frames each tab displayed per second (the onload of each frame), mean over tabs,
  and the share of sent frames shown (viser drops an unsent frame when a newer one comes);
- latency: server send -> browser display, ms (one clock: same machine);
- lag: steps between the frame on screen at a key event and the step the action landed on
  (1 is the best possible in real time), median / p95 / max;
- encode: JPEG encode ms per frame.

Usage: ``.venv/bin/python benchmarks/bench_frames.py [--rates 15 20] [--participants 1 4]
[--seconds 6]``. Needs /usr/bin/chromium. Numbers depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from assistant.base import Unassisted  # noqa: E402
from assistant.loop import RealTimeClock, run_episode  # noqa: E402
from study_app.serving import synthetic  # noqa: E402
from study_app.serving.server import StudyServer  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def pct(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def run_config(browser, rate: float, n: int, seconds: float, size: tuple[int, int]) -> dict:
    steps = int(round(seconds * rate))
    server = StudyServer("127.0.0.1", 0, participant_options={"min_dwell_s": 0.0})
    contexts, pages, parts, threads, episodes = [], [], [], [], {}
    try:
        for i in range(n):
            ctx = browser.new_context(viewport={"width": 900, "height": 700})
            page = ctx.new_page()
            page.goto(server.participant_url(f"bench{i}"))
            contexts.append(ctx)
            pages.append(page)
        for i in range(n):
            p = server.wait_for_participant(f"bench{i}", timeout=60)
            p.configure(
                controls=synthetic.controls(rate),
                screen=synthetic.make_screen(max_steps=steps, size=size),
                max_steps=steps,
                image_format="jpeg",
            )
            parts.append(p)

        def play(i, p):
            env = synthetic.DotEnv(max_steps=steps)
            episodes[i] = run_episode(env, Unassisted(), p, clock=RealTimeClock(rate))

        for i, p in enumerate(parts):
            th = threading.Thread(target=play, args=(i, p), daemon=True)
            th.start()
            threads.append(th)
        for page in pages:
            page.wait_for_selector("#ase-banner", timeout=30000)
        for page in pages:  # the first press starts each episode
            page.keyboard.press("d")
        keys = ["ArrowRight", "ArrowLeft"]
        k = 0
        while any(th.is_alive() for th in threads):
            for page in pages:
                page.keyboard.down(keys[k % 2])
            time.sleep(0.3)
            for page in pages:
                page.keyboard.up(keys[k % 2])
            time.sleep(0.2)
            k += 1
        for th in threads:
            th.join()
        shown_rates, latencies, lags, sent_rates, encode, ratios = [], [], [], [], [], []
        for page, p in zip(pages, parts):
            sent = {t.frame: t.frame_sent for t in p.timings}
            log = page.evaluate("window.__ase.fl")
            shown = [(int(f), ts / 1000.0) for f, ts in log if int(f) in sent]
            if len(shown) > 1:
                span = shown[-1][1] - shown[0][1]
                shown_rates.append((len(shown) - 1) / span if span > 0 else float("nan"))
            ratios.append(len({f for f, _ in shown}) / max(1, len(sent)))
            latencies += [(ts - sent[f]) * 1000.0 for f, ts in shown]
            times = [t.frame_sent for t in p.timings]
            # rate over the play itself (the first step waits for the start press)
            if len(times) > 2:
                sent_rates.append((len(times) - 2) / (times[-1] - times[1]))
            lags += [t.lag_steps for t in p.timings[1:] if t.lag_steps is not None]
            encode += [t.encode_ms for t in p.timings]
        return {
            "rate": rate,
            "n": n,
            "steps": steps,
            "sent_per_s": statistics.mean(sent_rates) if sent_rates else float("nan"),
            "shown_per_s": statistics.mean(shown_rates) if shown_rates else float("nan"),
            "shown_share": statistics.mean(ratios),
            "lat_med": pct(latencies, 0.5),
            "lat_p95": pct(latencies, 0.95),
            "lag_med": pct(lags, 0.5),
            "lag_p95": pct(lags, 0.95),
            "lag_max": max(lags) if lags else float("nan"),
            "n_lags": len(lags),
            "encode_ms": statistics.mean(encode) if encode else float("nan"),
        }
    finally:
        for ctx in contexts:
            ctx.close()
        server.stop()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="frames/s and step lag of real-time play in headless Chromium")
    ap.add_argument("--rates", type=float, nargs="+", default=[15.0, 20.0])
    ap.add_argument("--participants", type=int, nargs="+", default=[1, 4])
    ap.add_argument("--seconds", type=float, default=6.0, help="episode length (default 6 s)")
    ap.add_argument("--size", default="400x600", help="frame HxW (default 400x600, like Lunar Lander)")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.lower().split("x"))
    from playwright.sync_api import sync_playwright

    rows = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            for rate in args.rates:
                for n in args.participants:
                    rows.append(run_config(browser, rate, n, args.seconds, size))
        finally:
            browser.close()
    print(f"synthetic real-time domain, {size[1]}x{size[0]} JPEG frames, {args.seconds:g} s episodes, headless Chromium on this machine")
    print(
        f"{'steps/s':>7} {'tabs':>4} {'sent/s':>7} {'shown/s':>8} {'shown':>6} {'latency ms':>14} "
        f"{'lag steps med/p95/max':>22} {'(n)':>5} {'encode ms':>9}"
    )
    for r in rows:
        print(
            f"{r['rate']:>7g} {r['n']:>4} {r['sent_per_s']:>7.1f} {r['shown_per_s']:>8.1f} {r['shown_share'] * 100:>5.0f}% "
            f"{r['lat_med']:>6.1f} / {r['lat_p95']:<6.1f} {r['lag_med']:>8g} / {r['lag_p95']:g} / {r['lag_max']:g}"
            f"{r['n_lags']:>9} {r['encode_ms']:>9.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
