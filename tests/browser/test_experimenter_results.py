"""The experimenter's live results: means per condition so far, and the analysis report."""

from __future__ import annotations

import io
import time
import zipfile
from pathlib import Path

from browser_helpers import current_page, docs_screenshot, play_step

SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


def test_the_experimenter_sees_results_so_far_and_downloads_the_report(tmp_path, open_url, artifacts):
    from study_app.serving.app import StudyApp

    app = StudyApp(SMALL, tmp_path / "study.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
    try:
        page = open_url(app.server.participant_url("R1"))
        presses, deadline = 0, time.monotonic() + 120
        # practice, then the baseline's four episodes (two per condition)
        while time.monotonic() < deadline and len(app.store.read.episodes(status="finished")) < 5:
            now, presses = play_step(page, presses)
            if now == "task" and presses == 4:  # a practice step: the shading of every pose still possible
                docs_screenshot(page, "task_gridnav")
        exp = open_url(app.server.experimenter_url)
        # the summary refreshes every 3 s: wait until it has all four episodes
        exp.wait_for_function("(document.querySelector('#ase-done') || {}).innerText?.includes('4 episodes analysed')", timeout=20000)
        text = exp.inner_text("#ase-summary")
        assert "time to goal (steps)" in text and "unassisted" in text
        assert "belief true" not in text  # a person's belief is not known: no empty row
        assert "0 of 1 participants done; 4 episodes analysed" in exp.inner_text("#ase-done")
        summary = app.summary()
        assert summary["episodes"] == 4 and set(summary["measures"]["time to goal (steps)"]) == {"unassisted", "naive_ase"}
        exp.screenshot(path=str(artifacts / "experimenter_results.png"), full_page=True)
        docs_screenshot(exp, "experimenter", full_page=True)
        with exp.expect_download(timeout=60000) as dl:
            exp.click("#ase-report")
        names = set(zipfile.ZipFile(io.BytesIO(Path(dl.value.path()).read_bytes())).namelist())
        assert {"report/report.html", "report/report.json", "report/measure_time_to_goal.png"} <= names
        assert current_page(page) in ("task", "answer_task", "answer_questionnaire", "instructions")
    finally:
        app.close()
