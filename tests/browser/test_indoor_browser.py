"""Indoor navigation in the browser: one ASE episode of a small protocol, with the reports
shown as text and said with the browser's speech synthesis (issue: indoor navigation)."""

from __future__ import annotations

import json
import time

from browser_helpers import current_page, play_step, wait_page

PROTOCOL = """
name: indoor-small
domain: indoor
seed: 5
options: {speak: true, max_steps: 8}
instructions: Walk to the green arrow.
blocks:
  - name: main
    conditions: [ase]
    episodes: 1
    questionnaire:
      items: [I often found the guidance helpful]
"""


def test_indoor_episode_is_shown_and_spoken(open_url, tmp_path, artifacts):
    from domains.indoor.render import speech_text
    from study_app.serving.app import StudyApp

    path = tmp_path / "indoor_small.yaml"
    path.write_text(PROTOCOL)
    app = StudyApp(path, tmp_path / "indoor.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        page = open_url(app.server.participant_url("I1"), width=1200, height=860)
        wait_page(page, "instructions")
        presses, shot = 0, False
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and not app.errors:
            now = current_page(page)
            if now == "closing":
                break
            if now == "task" and not shot and page.evaluate("window.__ase.f") >= 1:
                page.wait_for_function("(window.__ase.spoken || []).length > 0", timeout=10000)
                page.screenshot(path=str(artifacts / "indoor_task_view.png"))
                shot = True
            _, presses = play_step(page, presses, keys="wwdwawsw")
        assert current_page(page) == "closing", app.errors
        assert shot
        row = app.store.read.participant(app.study.study_id, "I1")
        (ep,) = app.store.read.episodes(row["id"])
        assert ep["status"] == "finished" and ep["condition"] == "ase"
        steps = app.store.read.steps(ep["id"])
        assert 1 <= len(steps) <= 8 and len(steps) == presses
        shown = [json.loads(s["shown"]) for s in steps]
        # every report on screen was said aloud, in order, once (reports every step by default)
        spoken = page.evaluate("window.__ase.spoken")
        assert spoken == [speech_text(o) for o in shown if speech_text(o)], (spoken, shown)
        assert page.evaluate("typeof window.speechSynthesis") == "object"
    finally:
        app.close()
