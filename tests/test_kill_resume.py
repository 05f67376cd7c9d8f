"""SIGKILL a running `simulate-study` mid-episode, restart it, and check nothing was lost or doubled."""

import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from sessions.run.replay import replay
from sessions.store import Store

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


def command(db, *extra):
    return [sys.executable, "-m", "study_app.cli", "simulate-study", str(SMALL), "--participants", "2", "--db", str(db), *extra]


def snapshot(db):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
    try:
        return dict(
            con.execute("SELECT e.id, COUNT(s.t) FROM episodes e LEFT JOIN steps s ON s.episode_id = e.id GROUP BY e.id").fetchall()
        ), con.execute("SELECT id FROM episodes WHERE status = 'running'").fetchall()
    except sqlite3.OperationalError:
        return {}, []
    finally:
        con.close()


def test_sigkill_mid_episode_then_resume(tmp_path):
    db = tmp_path / "killed.sqlite"
    proc = subprocess.Popen(command(db, "--pace", "0.01"), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen: dict[int, int] = {}
    deadline = time.time() + 240
    try:
        while time.time() < deadline:
            time.sleep(0.05)
            if not db.exists():
                continue
            counts, running = snapshot(db)
            # wait until the second participant is underway and an episode is part done
            if len(counts) >= 9 and running and 3 <= counts.get(running[0][0], 0) < 22:
                seen = counts
                os.kill(proc.pid, signal.SIGKILL)
                break
        else:
            raise AssertionError("simulate-study never reached the point to kill it")
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL

    after_kill, running = snapshot(db)
    killed_episode = running[0][0]
    for ep, n in seen.items():  # every step committed before the kill is still there
        assert after_kill[ep] >= n

    done = subprocess.run(command(db), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "1 resumed" in done.stdout

    store = Store(db)
    eps = store.read.episodes()
    killed = next(e for e in eps if e["id"] == killed_episode)
    assert killed["status"] == "aborted" and len(store.read.steps(killed_episode)) >= seen[killed_episode]
    for p in store.read.participants(1):
        assert p["status"] == "finished"
        finished = Counter(e["schedule_index"] for e in eps if e["participant_id"] == p["id"] and e["status"] == "finished")
        assert set(finished.values()) == {1} and len(finished) == 7  # every episode once, none twice
    steps = store.read.query("SELECT episode_id, t, COUNT(*) AS n FROM steps GROUP BY episode_id, t HAVING n > 1")
    assert steps == []
    redo = [e for e in eps if e["schedule_index"] == killed["schedule_index"] and e["participant_id"] == killed["participant_id"]]
    assert [e["attempt"] for e in redo] == [0, 1] and redo[0]["env_seed"] == redo[1]["env_seed"]
    results = replay(store.read)
    assert results and all(r.ok for r in results)
    store.close()
