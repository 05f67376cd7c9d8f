"""Lunar Lander played in the browser at 15 steps/s with held thruster keys (issue: tilt lander)."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from browser_helpers import current_page, docs_screenshot, play_step, wait_page

LANDER = Path(__file__).resolve().parents[1] / "data" / "lander_small.yaml"


def test_lander_session_with_held_keys_logs_rate_and_lag(open_url, tmp_path, artifacts):
    from study_app.serving.app import StudyApp

    app = StudyApp(LANDER, tmp_path / "lander.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        page = open_url(app.server.participant_url("L1"), height=800)
        wait_page(page, "instructions")
        shot = False
        pattern = [("ArrowLeft", 0.4), (None, 0.3), ("ArrowRight", 0.4), (None, 0.3)]
        deadline = time.monotonic() + 120
        k = 0
        while time.monotonic() < deadline and not app.errors:
            now = current_page(page)
            if now == "closing":
                break
            if now != "task":
                play_step(page, 0)
                continue
            key, hold = pattern[k % len(pattern)]
            k += 1
            if key:
                page.keyboard.down(key)
                time.sleep(hold)
                if not shot:
                    page.screenshot(path=str(artifacts / "lander_task_view.png"))
                    docs_screenshot(page, "task_lander")
                    shot = True
                page.keyboard.up(key)
            else:
                time.sleep(hold)
        assert current_page(page) == "closing", app.errors
        row = app.store.read.participant(app.study.study_id, "L1")
        eps = app.store.read.episodes(row["id"])
        assert [e["status"] for e in eps] == ["finished"] * 3 and eps[2]["model_version_id"]
        for e in eps:
            steps = app.store.read.steps(e["id"])
            actions = [json.loads(s["action"]) for s in steps]
            assert len(steps) > 30 and {1, 2} <= set(actions) and 0 in actions  # both thrusters, and idle
            sent = np.array([s["frame_sent"] for s in steps])
            rate = (len(sent) - 1) / (sent[-1] - sent[0])
            # paced by the real-time clock: never faster than the domain's 15 steps/s (how close to
            # 15 it stays under load is a benchmark figure: benchmarks/bench_capacity.py)
            assert np.all(np.diff(sent) > 0) and rate < 15.5, rate
            lags = [s["lag_steps"] for s in steps if s["lag_steps"] is not None]
            assert lags and all(0 <= lag <= 10 for lag in lags)  # each key change: steps late it landed
            print(
                f"{e['condition']}: {len(steps)} steps at {rate:.2f} steps/s; key changes {len(lags)}, "
                f"lag in steps median {np.median(lags):.0f}, max {max(lags)}"
            )
            shown = np.asarray([json.loads(s["shown"]) for s in steps], dtype=float)
            true_angle = np.asarray([json.loads(s["ambient"])[4] for s in steps], dtype=float)
            if e["condition"] == "ase":  # the indicator is no longer at the true angle
                assert not np.allclose(shown, true_angle, atol=1e-3)
            else:
                np.testing.assert_allclose(shown, true_angle, atol=1e-6)
    finally:
        app.close()
