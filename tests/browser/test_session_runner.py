"""A whole (small) gridnav session through the sessions runner, played in the browser.

Checks that `BrowserParticipant` fits ``sessions.run.runner.SessionRunner``'s hooks
(begin_episode, step_timing, answer_task returning the option index, questionnaires) and
that the store ends up holding every step with its browser timing.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

from browser_helpers import play_session

SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


def test_a_gridnav_session_through_the_runner_in_the_browser(server, open_tab, tmp_path):
    from sessions.protocol import load_protocol
    from sessions.run.runner import SessionRunner, Study
    from sessions.store import Store

    store = Store(tmp_path / "study.sqlite")
    study = Study(load_protocol(SMALL), store)
    errors = []

    def run(p):
        try:
            SessionRunner(study, p.pid, p, realtime=True, on_status=server.registry.on_status).run()
        except BaseException as exc:  # surfaced by the test thread
            errors.append(exc)

    server.on_participant(lambda p, resumed: threading.Thread(target=run, args=(p,), daemon=True).start())
    page = open_tab("?pid=runner-1")
    presses = play_session(page, errors)
    assert not errors
    assert presses == 7 * 25
    (row,) = store.read.participants(study.study_id)
    assert row["status"] == "finished"
    eps = store.read.episodes(row["id"])
    assert [e["status"] for e in eps] == ["finished"] * 7
    for e in eps:
        steps = store.read.steps(e["id"])
        assert [s["t"] for s in steps] == list(range(25))
        assert all(s["frame_sent"] and s["action_at"] >= s["frame_sent"] for s in steps)
        assert all(s["lag_steps"] == 0 for s in steps)  # each press answered the frame on screen
        assert json.loads(e["answer"]) == 0  # the first option's index, as sessions expects
    answers = store.read.query("SELECT answer FROM questionnaire_answers WHERE participant_id = ?", (row["id"],))
    assert [a["answer"] for a in answers] == [3] * 5  # 2 items after each baseline condition, 1 after ase
    assert server.registry.get("runner-1").state == "finished"
    store.close()
