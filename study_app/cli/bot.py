"""``ase-study bot``: scripted participants over the real websocket (`study_app.bot`), to
load-test a deployment or play a session through the real server."""

from __future__ import annotations

import argparse
import json
import sys

from study_app.cli.common import between, examples

MAX_BOTS = 1000
_steps = between(int, 1, 10_000_000, "a number of steps")
_duration = between(float, 0.1, 7 * 86400, "seconds (at most a week)")
_seed = between(int, 0, 2**32 - 1, "a seed")


def _summary(r: dict) -> str:
    """One line of a bot's result, for people."""
    parts = [f"{r['steps']} steps" + (f" ({r['mode']})" if r["mode"] else "")]
    lat = r["latency_ms"]
    if lat:
        parts.append(f"key to next frame median {lat['median']:g} ms, p99 {lat['p99']:g} ms (n={lat['n']})")
    if r["fps"] is not None:
        parts.append(f"{r['fps']:g} frames/s, longest gap {r['max_gap_ms']:g} ms, {r['frames_skipped']} frames skipped")
    parts.append(f"{len(r['pages'])} pages, {r['seconds']:g} s")
    return f"{r['link']}: {r['end']}: " + "; ".join(parts)


def _cmd_bot(args: argparse.Namespace) -> int:
    from study_app.bot import Bot, run_bots
    from study_app.bot.scripted import ENDED_OK

    if len(args.links) > MAX_BOTS:
        raise ValueError(f"LINK: at most {MAX_BOTS} links at once, got {len(args.links)}")
    options = {"steps": args.steps, "seconds": args.seconds, "timeout": args.timeout, "seed": args.seed}
    for link in args.links:
        Bot(link, **options)  # a bad link is refused before any connection is made
    results = run_bots(args.links, **options)
    for r in results:
        print(json.dumps(r) if args.json else _summary(r), flush=True)
    failed = [r for r in results if r["end"] not in ENDED_OK]
    for r in failed:
        print(f"ase-study bot: {r['link']}: ended ({r['end']}): {r['end_text'] or 'no reason given'}", file=sys.stderr)
    return 1 if failed else 0


def add_bot(sub) -> None:
    bot = sub.add_parser(
        "bot",
        help="join a running study as scripted participants over the websocket and report latency and frame rate",
        description="Each LINK (a participant's link) gets one scripted participant that joins as a browser would: it "
        "agrees to consent, clicks through pages, answers forms with the first option, presses the task's keys "
        "(turn-based: as soon as each frame arrives; real-time: held) until the closing page. It reports the steps, "
        "the latency from a key to the next frame, the frame rate of real-time tasks and the pages it went through. "
        "Exit code 1 when a bot did not reach the closing page (or --steps, --seconds).",
        epilog=examples(
            "ase-study bot 'http://localhost:8080/?pid=P01&k=SIGNATURE'",
            "ase-study bot 'http://localhost:8080/?pid=P01&k=SIG1' 'http://localhost:8080/?pid=P02&k=SIG2' --seconds 60 --json",
        ),
    )
    bot.add_argument("links", nargs="+", metavar="LINK", help="a participant's link, http(s)://HOST:PORT/?pid=...")
    bot.add_argument("--steps", type=_steps, default=None, help="stop after this many steps (default: play to the closing page)")
    bot.add_argument("--seconds", type=_duration, default=None, help="stop after this many seconds")
    bot.add_argument(
        "--timeout", type=_duration, default=60.0, help="give up when the server shows nothing new for this many seconds (default 60)"
    )
    bot.add_argument("--seed", type=_seed, default=0, help="which task keys are pressed (default 0)")
    bot.add_argument("--json", action="store_true", help="print each bot's measurements as one JSON object per line")
    bot.set_defaults(func=_cmd_bot)


COMMANDS = {"bot": add_bot}
