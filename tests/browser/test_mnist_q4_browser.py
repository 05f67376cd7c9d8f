"""Paper Q4 as a live study in the browser (`protocols/mnist_q4.yaml`): a person answers
digits with keys while f_theta, an RNN model of their answers, is refit between episodes;
the store keeps every version's state dict with its hash, and replay reproduces every row
shown from those stored artifacts."""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import yaml
from browser_helpers import current_page, play_step, wait_page

Q4 = Path(__file__).resolve().parents[2] / "protocols" / "mnist_q4.yaml"


def test_f_theta_is_retrained_between_episodes_of_a_person(open_url, tmp_path, artifacts):
    from domains.mnist.testing import tiny_weights
    from sessions.run.replay import replay
    from study_app.serving.app import StudyApp

    proto = yaml.safe_load(Q4.read_text())
    proto["options"].update(weights=tiny_weights(tmp_path, micro=True), fit={"iterations": 40, "batch_size": 8})
    proto["blocks"][0]["episodes"] = 2
    proto["blocks"][1]["episodes"] = 2
    path = tmp_path / "q4.yaml"
    path.write_text(yaml.safe_dump(proto))
    app = StudyApp(path, tmp_path / "q4.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        assert app.wait_ready(60)
        page = open_url(app.server.participant_url("Q1"))
        wait_page(page, "instructions")
        presses, shot = 0, False
        deadline = time.monotonic() + 150
        while time.monotonic() < deadline and current_page(page) != "closing" and not app.errors:
            if current_page(page) == "task" and presses == 3 * 28 + 10 and not shot:
                page.screenshot(path=str(artifacts / "mnist_q4_task_view.png"))
                shot = True
            _, presses = play_step(page, presses, keys="3388n8833")
        assert current_page(page) == "closing", app.errors
        assert presses == 4 * 28
        app.study.retrainer.wait_idle()
        store = app.store.read
        row = store.participant(app.study.study_id, "Q1")
        eps = store.episodes(row["id"])
        assert [e["condition"] for e in eps][2:] == ["ase", "ase"]
        versions = store.model_versions(app.study.study_id)
        # one fit before the ASE block, one after each ASE episode
        assert len(versions) == 3, [json.loads(v["trained_on"]) for v in versions]
        assert [len(json.loads(v["trained_on"])) for v in versions] == [2, 3, 4]
        for v in versions:
            assert v["artifact"] and hashlib.sha256(v["artifact"]).hexdigest() == v["artifact_sha256"]
            assert json.loads(v["params"])["kind"] == "rnn" and v["fit_seconds"] > 0
        assert len({v["artifact_sha256"] for v in versions}) == 3  # each refit changed f_theta
        used = [e["model_version_id"] for e in eps if e["condition"] == "ase"]
        assert used[0] == versions[0]["id"] and used[1] in (versions[0]["id"], versions[1]["id"])
        results = replay(store)
        assert len(results) == 4 and all(r.ok for r in results), [(r.mismatches, r.error) for r in results]
    finally:
        app.close()
