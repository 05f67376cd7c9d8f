"""Car Racing with observation delay in the browser: held steering keys at 20 steps/s, the
frames the page received counted against that rate, and the episodes logged with per-step
lag (the tiny world model; paper section 4.1.2)."""

from __future__ import annotations

import json
import time

import numpy as np
import yaml
from browser_helpers import current_page, play_step, wait_page

RATE = 20.0


def _protocol(tmp_path) -> str:
    from domains.carracing.testing import tiny_weights

    proto = {
        "name": "carracing-small",
        "domain": "carracing",
        "seed": 5,
        "instructions": "Hold the arrow keys to steer.",
        "options": {"weights": tiny_weights(), "delay": 5, "max_steps": 100, "scale": 5},
        "blocks": [{"name": "main", "conditions": ["unassisted", "ase"], "episodes": 2}],
    }
    path = tmp_path / "carracing_small.yaml"
    path.write_text(yaml.safe_dump(proto))
    return str(path)


def test_carracing_held_keys_frames_at_rate_and_lag(open_url, tmp_path, artifacts):
    from study_app.serving.app import StudyApp

    app = StudyApp(_protocol(tmp_path), tmp_path / "cr.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        app.wait_ready(300)  # the world model loads (a test's tiny one) before participants play
        page = open_url(app.server.participant_url("C1"), height=800)
        wait_page(page, "instructions")
        shot = False
        pattern = [("ArrowLeft", 0.5), (None, 0.3), ("ArrowRight", 0.5), (None, 0.3)]
        deadline = time.monotonic() + 150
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
                    page.screenshot(path=str(artifacts / "carracing_task_view.png"))
                    shot = True
                page.keyboard.up(key)
            else:
                time.sleep(hold)
        assert current_page(page) == "closing", app.errors
        received = np.asarray(page.evaluate("window.__ase.fl"), dtype=float)  # [frame id, ms since the epoch]
        row = app.store.read.participant(app.study.study_id, "C1")
        eps = app.store.read.episodes(row["id"])
        assert [e["status"] for e in eps] == ["finished"] * 2
        for e in eps:
            steps = app.store.read.steps(e["id"])
            assert len(steps) == 100
            actions = [json.loads(s["action"]) for s in steps]
            assert {1, 2} <= set(actions) and 0 in actions  # both keys held, and released
            sent = np.array([s["frame_sent"] for s in steps])
            rate = (len(sent) - 1) / (sent[-1] - sent[0])
            got = received[(received[:, 1] >= 1000 * sent[0] - 1) & (received[:, 1] <= 1000 * sent[-1] + 200)]
            browser_rate = (len(got) - 1) / ((got[-1, 1] - got[0, 1]) / 1000) if len(got) > 1 else 0.0
            share = len(got) / len(steps)
            print(
                f"{e['condition']}: {len(steps)} steps, sent at {rate:.2f} steps/s; page received {len(got)} frames "
                f"({share:.3f} of the steps) at {browser_rate:.2f} frames/s"
            )
            # generous bounds on a loaded 2-core test machine; the measured figures are printed
            assert rate > 0.8 * RATE and share >= 0.8, (rate, share)
            lags = [s["lag_steps"] for s in steps if s["lag_steps"] is not None]
            assert lags and all(0 <= lag <= 20 for lag in lags)
            print(f"  key changes {len(lags)}, lag in steps median {np.median(lags):.0f}, max {max(lags)}")
            shown = [json.loads(s["shown"]) for s in steps]
            delayed = [(t // 5) % 2 == 1 for t in range(100)]
            if e["condition"] == "ase":  # during a delay: the world model's predicted frame
                assert all(("z" in v) == d for v, d in zip(shown, delayed))
            else:  # the stale frame, flagged
                assert all("z" not in v and v["delayed"] == int(d) for v, d in zip(shown, delayed))
    finally:
        app.close()
