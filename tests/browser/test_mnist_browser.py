"""MNIST played in the browser: digit keys, 28 rows per digit, scores in the store."""

from __future__ import annotations

import json
import time
from pathlib import Path

import yaml
from browser_helpers import current_page, play_step, wait_page

SMALL = Path(__file__).resolve().parents[1] / "data" / "mnist_small.yaml"


def test_mnist_digits_answered_with_keys(open_url, tmp_path, artifacts):
    from domains.mnist.testing import tiny_weights
    from study_app.serving.app import StudyApp

    weights = tiny_weights(tmp_path, micro=True)
    proto = yaml.safe_load(SMALL.read_text())
    proto["options"] = {"weights": str(weights)}
    proto["blocks"][0]["episodes"] = 3
    path = tmp_path / "mnist.yaml"
    path.write_text(yaml.safe_dump(proto))
    app = StudyApp(path, tmp_path / "m.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        assert app.wait_ready(60)
        page = open_url(app.server.participant_url("M1"))
        wait_page(page, "instructions")
        presses, shot = 0, False
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and current_page(page) != "closing" and not app.errors:
            if current_page(page) == "task" and presses == 14 and not shot:
                page.screenshot(path=str(artifacts / "mnist_task_view.png"))
                shot = True
            _, presses = play_step(page, presses, keys="7777777n1")
        assert current_page(page) == "closing", app.errors
        assert presses == 3 * 28
        row = app.store.read.participant(app.study.study_id, "M1")
        eps = app.store.read.episodes(row["id"])
        assert sorted(e["condition"] for e in eps) == ["ase", "random", "unassisted"]
        for e in eps:
            steps = app.store.read.steps(e["id"])
            assert len(steps) == 28
            actions = [json.loads(s["action"]) for s in steps]
            assert set(actions) <= {1, 7, 10}  # the digits pressed, and "not sure"
            scores = [json.loads(s["measures"])["correct"] for s in steps]
            assert all(c in (0.0, 0.1, 1.0) for c in scores)
            assert all(s["frame_sent"] for s in steps)
    finally:
        app.close()
