"""`ase-study serve` stops on Ctrl-C (SIGINT) and SIGTERM, also when it was started with
SIGINT ignored, as a background job of a non-interactive shell (nohup, `cmd &`, CI) is."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_serve_stops_on_a_signal_even_when_started_with_sigint_ignored(tmp_path, sig):
    proc = subprocess.Popen(
        [sys.executable, "-m", "study_app.cli", "serve", str(SMALL), "--db", str(tmp_path / "s.sqlite"), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    try:
        lines = [proc.stdout.readline() for _ in range(3)]
        assert any(line.startswith("participants: ") for line in lines), lines
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert "stopping; every step so far is stored" in err
