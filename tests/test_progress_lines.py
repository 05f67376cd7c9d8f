"""Progress that still reports when stderr is not a terminal (`assistant.progress`): a plain
line every few seconds instead of tqdm turning itself off."""

from __future__ import annotations

import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from assistant.progress import progress_bar

ROOT = Path(__file__).resolve().parents[1]
LINE = re.compile(r"^power gridnav-simulation: (\d+)/(\d+) \(\d+%\) \[")


def _bar_output(monkeypatch, interval: str, steps: int, pause: float, show=None) -> str:
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setenv("TQDM_MININTERVAL", interval)
    for _ in progress_bar(range(steps), desc="work", show=show):
        time.sleep(pause)
    return err.getvalue()


def test_off_a_terminal_the_bar_is_lines(monkeypatch):
    lines = _bar_output(monkeypatch, "0.05", 6, 0.06).splitlines()
    assert len(lines) >= 3 and "\r" not in "".join(lines)
    assert all(re.match(r"^work: \d/6 \(\d+%\) \[", line) for line in lines), lines
    assert lines[-1].startswith("work: 6/6 (100%)")  # the end is recorded too


def test_a_short_run_stays_quiet_and_show_false_hides_it(monkeypatch):
    assert _bar_output(monkeypatch, "30", 3, 0.0) == ""  # done before the first interval
    assert _bar_output(monkeypatch, "0.01", 3, 0.03, show=False) == ""


def test_power_reports_progress_through_a_pipe_while_it_runs():
    """``ase-study power`` with stderr piped (not a terminal): progress lines arrive while it
    runs, well before it ends and prints its table."""
    env = {**os.environ, "TQDM_MININTERVAL": "0.2", "COLUMNS": "100"}
    cmd = [sys.executable, "-m", "study_app.cli", "power", "gridnav_sim", "--participants", "2", "--studies", "8"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = []  # (progress done, total, when)
    for line in proc.stderr:
        if m := LINE.match(line):
            seen.append((int(m[1]), int(m[2]), time.monotonic()))
    out = proc.stdout.read()
    assert proc.wait(timeout=120) == 0, out
    ended = time.monotonic()
    assert "power of gridnav-simulation" in out
    assert seen and seen[-1][:2] == (8, 8), seen
    during = [when for done, total, when in seen if done < total]
    assert during and ended - during[0] > 0.5, seen  # reported while running, not only at the end
