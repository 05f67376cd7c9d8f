"""`ase-study serve` stops within seconds on SIGTERM whatever the backlog: with two
participants mid-episode (real-time lander) and a raw websocket client that has just sent a
flood of channel messages, the process exits in a few seconds, every step each participant
was shown up to the last frame is stored, and each episode cut short is kept as aborted
(not left running). Before, the process worked through every queued message first (the
issue measured more than 6 minutes) and then spent seconds more in the interpreter's teardown."""

from __future__ import annotations

import asyncio
import re
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
import raw_ws
import yaml

from study_app.bot.scripted import Bot, run_coroutine

STOP_S = 3.0  # "within seconds": measured 0.35-0.4 s here with a load average of 7 to 12


def _serve(tmp_path):
    proto = tmp_path / "stop.yaml"
    proto.write_text(
        yaml.safe_dump(
            {
                "name": "stop",
                "domain": "lander",
                "seed": 1,
                "links": "typed",
                "instructions": "Land.",
                "options": {"max_steps": 3000},
                "blocks": [{"name": "main", "conditions": ["unassisted"], "episodes": 30}],
            }
        )
    )
    db = tmp_path / "stop.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-m", "study_app.cli", "serve", str(proto), "--db", str(db), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for _ in range(10):
        m = re.match(r"participants: http://[^:]+:(\d+)/", proc.stdout.readline())
        if m:
            return proc, int(m.group(1)), db
    proc.kill()
    pytest.fail(f"serve printed no participants' address: {proc.communicate()[1][-2000:]}")


async def _play_flood_and_stop(proc, port: int) -> tuple[float, int, dict[str, int]]:
    url = f"http://127.0.0.1:{port}/"
    players = {pid: Bot(f"{url}?pid={pid}", timeout=60) for pid in ("P1", "P2")}
    tasks = [asyncio.create_task(p.arun()) for p in players.values()]
    t0 = time.monotonic()
    while not all(len(p.frame_ids) > 15 for p in players.values()):
        assert time.monotonic() - t0 < 60, {pid: (p.pages, len(p.frame_ids)) for pid, p in players.items()}
        await asyncio.sleep(0.05)
    sent = await asyncio.to_thread(raw_ws.backlog, url, 1500, 16_000, "F1")
    shown = {pid: p.frame_ids[-1] for pid, p in players.items()}
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    while proc.poll() is None and time.monotonic() - t0 < 60:
        await asyncio.sleep(0.02)
    stop_s = time.monotonic() - t0
    for p in players.values():
        p.stop()
    await asyncio.gather(*tasks, return_exceptions=True)
    return stop_s, sent, shown


def test_sigterm_under_a_backlog_stops_in_seconds_with_every_step_stored(tmp_path):
    proc, port, db = _serve(tmp_path)
    try:
        stop_s, sent, shown = run_coroutine(_play_flood_and_stop(proc, port))  # beside playwright's loop too
    finally:
        if proc.poll() is None:
            proc.kill()
        err = proc.communicate()[1]
    assert sent > 1_000_000  # the flood was sent (a server that closes a flooding connection sooner is fine)
    assert proc.returncode == 0, err[-2000:]
    assert stop_s < STOP_S, f"stopped in {stop_s:.1f} s"
    assert "stopping; every step so far is stored" in err
    con = sqlite3.connect(db)
    try:
        assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        for pid, last in shown.items():
            rows = con.execute(
                "SELECT e.status, max(s.frame) FROM episodes e JOIN participants p ON p.id = e.participant_id "
                "LEFT JOIN steps s ON s.episode_id = e.id WHERE p.pid = ? GROUP BY e.id ORDER BY e.id",
                (pid,),
            ).fetchall()
            assert rows and all(status in ("finished", "aborted") for status, _ in rows), (pid, rows)  # none left running
            assert max(f for _, f in rows if f is not None) >= last - 1, (pid, rows, last)  # the steps of every frame shown
    finally:
        con.close()
