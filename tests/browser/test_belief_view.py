"""The experimenter's live belief view: the assistant's belief and the predicted
participant's belief at the current step, with the KL between them over the episode."""

from __future__ import annotations

import base64
import io

import numpy as np
from browser_helpers import docs_screenshot, play_step, wait_page
from PIL import Image

PROTOCOL = """
name: belief-view
domain: indoor
seed: 5
options: {max_steps: 12}
instructions: Walk to the goal.
blocks:
  - name: main
    conditions: [ase]
    episodes: 1
"""


def test_the_experimenter_watches_a_participants_beliefs_step_by_step(tmp_path, open_url, artifacts):
    from study_app.serving.app import StudyApp

    path = tmp_path / "belief.yaml"
    path.write_text(PROTOCOL)
    app = StudyApp(path, tmp_path / "study.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        page = open_url(app.server.participant_url("B1"))
        wait_page(page, "instructions")
        exp = open_url(app.server.experimenter_url)
        exp.wait_for_selector('button[data-cmd="watch"][data-pid="B1"]', timeout=20000)
        exp.click('button[data-cmd="watch"][data-pid="B1"]')
        exp.wait_for_selector("#ase-belief-view")
        presses = 0
        play_step(page, presses)  # past the instructions
        for _ in range(4):
            _, presses = play_step(page, presses)
        exp.wait_for_function("(document.querySelector('#ase-belief-step') || {}).innerText?.includes('step 5')", timeout=20000)
        assert "ase, step 5: KL(assistant" in exp.inner_text("#ase-belief-step")
        view = app.registry.belief
        assert view["pid"] == "B1" and len(view["kl"]) == 5 and all(k is not None and k >= 0 for k in view["kl"])
        image = np.asarray(Image.open(io.BytesIO(base64.b64decode(view["png_b64"]))))
        assert image.ndim == 3 and image.shape[1] > 2 * image.shape[0]  # two maps side by side
        assert exp.locator("#ase-kl polyline").count() == 1
        exp.screenshot(path=str(artifacts / "experimenter_belief_view.png"), full_page=True)
        docs_screenshot(exp, "beliefs")
        docs_screenshot(page, "task_indoor")
        exp.click("#ase-unwatch")
        exp.wait_for_selector("#ase-belief-view", state="detached", timeout=15000)
        assert app.registry.watched is None
    finally:
        app.close()
