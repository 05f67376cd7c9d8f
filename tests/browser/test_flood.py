"""An honest participant in Chromium while another connection floods the server (issue 23).

The attacker is ``tests/raw_ws.py`` in a process of its own (a thread here would share the
server's GIL), at the lowest CPU priority (it stands for a client on another machine): a tab
of its own, its hidden channel input flooded with changing values at full speed, reopened
whenever the server closes it. The full figures, before and after the
limits and for a real-time task too, are ``benchmarks/bench_flood.py``'s.

The issue's goal is an honest step latency within 10% of its baseline. On the shared 2-core
machine the tests run on (load average often 4 to 10) two runs of the same baseline differ by
more than that, so this asserts what holds reliably there: a bounded slowdown (the median under
the flood at most twice the baseline's plus 50 ms; without the limits it was 15 times), and it
prints the figures with the load.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from browser_helpers import step_latencies

RAW_WS = Path(__file__).resolve().parents[1] / "raw_ws.py"
SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


def test_an_honest_participant_keeps_its_pace_while_another_connection_floods(make_app, open_url, tmp_path):
    typed = tmp_path / "typed.yaml"
    typed.write_text(SMALL.read_text() + "links: typed\n")
    app = make_app(protocol=typed)
    page = open_url(app.server.participant_url("P01"))
    baseline = step_latencies(page, 20)
    # niced: a remote attacker would not take this machine's two cores from the server and the browser
    cmd = ["nice", "-n", "19", sys.executable, str(RAW_WS), "flood", app.server.url, "600"]
    attacker = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        assert attacker.stdout.readline().strip() == "flooding", "the attacker did not start"
        flooded = step_latencies(page, 20)
    finally:
        attacker.terminate()
        out, _ = attacker.communicate(timeout=20)
    sent = json.loads(out.strip().splitlines()[-1])
    figures = app.server.inbound.figures()
    b, f = float(np.median(baseline)), float(np.median(flooded))
    print(
        f"step latency median {b:.0f} -> {f:.0f} ms, p99 {np.percentile(baseline, 99):.0f} -> {np.percentile(flooded, 99):.0f} ms "
        f"while a connection flooded ({sent['sent']:,} messages sent, {figures['closed_flooding']} closed); load {os.getloadavg()[0]:.1f}"
    )
    assert len(baseline) == len(flooded) == 20 and not app.errors
    assert sent["sent"] > 5000, sent  # the flood was real
    assert f <= 2 * b + 50, (baseline, flooded)
    assert figures["closed_flooding"] >= 1, figures  # and it was stopped
