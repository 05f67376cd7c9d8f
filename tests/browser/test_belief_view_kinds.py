"""The experimenter's live belief view for the indicator kind (the lander: the predicted
perceived tilt) and the latent kind (MNIST: the decoded beliefs beside the rows shown)."""

from __future__ import annotations

import base64
import io
import time

import numpy as np
from browser_helpers import current_page, play_step, wait_page
from PIL import Image

LANDER = """
name: lander-view
domain: lander
seed: 3
options: {max_steps: 150}
instructions: Keep the lander level.
blocks:
  - name: main
    conditions: [ase]
    episodes: 1
"""

MNIST = """
name: mnist-view
domain: mnist
seed: 2
options: {weights: WEIGHTS}
instructions: Say which digit it is.
blocks:
  - name: main
    conditions: [ase]
    episodes: 1
"""


def _watch(app, open_url, pid, keys, steps, artifacts, shot):
    page = open_url(app.server.participant_url(pid))
    wait_page(page, "instructions")
    exp = open_url(app.server.experimenter_url)
    exp.wait_for_selector(f'button[data-cmd="watch"][data-pid="{pid}"]', timeout=20000)
    exp.click(f'button[data-cmd="watch"][data-pid="{pid}"]')
    exp.wait_for_selector("#ase-belief-view")
    presses, deadline, seen, started = 0, time.monotonic() + 60, [], False
    while time.monotonic() < deadline and not app.errors:
        view = app.registry.belief or {}
        if view.get("png_b64") and view.get("t") not in [s["t"] for s in seen]:
            seen.append(view)
        if len(seen) >= steps:
            break
        if current_page(page) == "task" and keys is None:  # real time: started with the space bar, then it runs
            if not started:
                page.bring_to_front()
                page.keyboard.press(" ")
                started = True
            time.sleep(0.1)
        else:
            _, presses = play_step(page, presses, keys=keys or "wasd")
    assert len(seen) >= steps, (app.errors, seen[-1:] and seen[-1].get("note"))
    exp.wait_for_function("(document.querySelector('#ase-belief-step') || {}).innerText?.includes('KL(assistant')", timeout=20000)
    exp.screenshot(path=str(artifacts / shot), full_page=True)
    images = [np.asarray(Image.open(io.BytesIO(base64.b64decode(v["png_b64"])))) for v in seen]
    for image in images:
        assert image.ndim == 3 and image.shape[2] == 3 and len(np.unique(image.reshape(-1, 3), axis=0)) > 20
    assert any(np.any(a != b) for a, b in zip(images, images[1:]) if a.shape == b.shape)
    assert all(k is None or k >= 0 for k in seen[-1]["kl"])
    return images


def test_the_lander_belief_view_follows_the_predicted_perception(tmp_path, open_url, artifacts):
    from study_app.serving.app import StudyApp

    path = tmp_path / "lander.yaml"
    path.write_text(LANDER)
    app = StudyApp(path, tmp_path / "lander.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        _watch(app, open_url, "L1", None, 5, artifacts, "experimenter_lander_belief_view.png")
    finally:
        app.close()


def test_the_mnist_belief_view_decodes_the_beliefs(tmp_path, open_url, artifacts):
    from domains.mnist.testing import tiny_weights
    from study_app.serving.app import StudyApp

    path = tmp_path / "mnist.yaml"
    path.write_text(MNIST.replace("WEIGHTS", str(tiny_weights(tmp_path, micro=True))))
    app = StudyApp(path, tmp_path / "mnist.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        assert app.wait_ready(60)
        images = _watch(app, open_url, "M1", "7", 4, artifacts, "experimenter_mnist_belief_view.png")
        assert images[-1].shape[1] > 2 * images[-1].shape[0]  # three pictures side by side
    finally:
        app.close()
