"""`ase-study serve` as participants and an experimenter use it, in headless Chromium.

The app (protocol + store + server + one runner per participant) is started in-process on
a free port; the last test starts the real command line.
"""

from __future__ import annotations

import io
import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

from browser_helpers import current_page, play_session, play_step, wait_page

SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


def stored(app, pid):
    row = app.store.read.participant(app.study.study_id, pid)
    return row, app.store.read.episodes(row["id"])


def test_a_whole_session_typed_id_to_closing_page(make_app, open_url, artifacts, tmp_path, capfd):
    typed = tmp_path / "typed.yaml"
    typed.write_text(SMALL.read_text() + "links: typed\n")  # typed ids (the default is signed links: no form)
    app = make_app(protocol=typed)
    page = open_url(app.server.participant_url())
    wait_page(page, "pid")
    page.fill("#ase-pid", "P01")
    page.press("#ase-pid", "Enter")
    wait_page(page, "instructions")
    assert "green goal" in page.inner_text("body")
    page.click("#ase-continue")
    wait_page(page, "task")
    page.wait_for_timeout(300)
    page.screenshot(path=str(artifacts / "serve_task_view.png"))
    assert re.search(r"step 1 of 25", page.inner_text("body"), re.I)
    presses = play_session(page, app.errors)
    assert presses == 7 * 25 and not app.errors
    assert "Thank you" in page.inner_text("body")
    row, eps = stored(app, "P01")
    assert row["status"] == "finished"
    assert [e["status"] for e in eps] == ["finished"] * 7
    assert all(len(app.store.read.steps(e["id"])) == 25 for e in eps)
    steps = [s for e in eps for s in app.store.read.steps(e["id"])]
    from sessions.store import STEP_TIMING_FIELDS

    assert all(s[k] is not None for s in steps for k in STEP_TIMING_FIELDS)  # every timing field is kept
    assert all(s["key_events"] == 1 and s["lag_steps"] == 0 and s["wait_ms"] > 0 and s["paused_s"] == 0 for s in steps)
    assert [e["condition"] for e in eps] == ["unassisted"] * 3 + ["naive_ase"] * 2 + ["ase"] * 2
    ase = [e for e in eps if e["condition"] == "ase"]
    assert all(e["model_version_id"] for e in ase)  # trained on the baseline before the ASE block
    answers = app.store.read.query("SELECT * FROM questionnaire_answers WHERE participant_id = ?", (row["id"],))
    assert len(answers) == 5 and {a["answer"] for a in answers} == {3}  # the third radio of 1..7
    # the operator's terminal said who came and went
    err = capfd.readouterr().err
    assert re.search(r"^\d\d:\d\d:\d\d participant P01 joined$", err, re.M) and "participant P01 finished" in err
    # coming back after the end: a friendly page, not a raw message inviting a new id
    again = open_url(page.url)
    wait_page(again, "closing")
    assert "You have finished" in again.inner_text("body") and "already finished" not in again.inner_text("body")


def test_two_participants_at_once_each_with_their_own_schedule(make_app, open_url):
    app = make_app()
    pages = {pid: open_url(app.server.participant_url(pid)) for pid in ("A1", "B2")}
    presses = {pid: 0 for pid in pages}
    finished = set()
    deadline = time.monotonic() + 150
    while len(finished) < 2 and time.monotonic() < deadline and not app.errors:
        for pid, page in pages.items():  # alternate: both sessions are live at the same time
            if pid in finished:
                continue
            now, presses[pid] = play_step(page, presses[pid])
            if now == "closing":
                finished.add(pid)
    assert finished == {"A1", "B2"}, app.errors
    orders = {}
    for pid in pages:
        row, eps = stored(app, pid)
        assert row["status"] == "finished" and len(eps) == 7
        orders[row["idx"]] = [e["condition"] for e in eps if e["block"] == "baseline"]
    assert orders[0] == ["unassisted"] * 2 + ["naive_ase"] * 2  # counterbalanced by arrival order
    assert orders[1] == ["naive_ase"] * 2 + ["unassisted"] * 2


def press_until(page, step_text, presses=0):
    while not re.search(step_text, page.inner_text("body"), re.I):
        _, presses = play_step(page, presses)
    return presses


def test_closing_the_tab_mid_episode_and_reopening_loses_no_step(make_app, open_url):
    app = make_app()
    first = open_url(app.server.participant_url("C3"))
    presses = 0
    while True:  # through the first practice episode, into the second
        now, presses = play_step(first, presses)
        if now == "task" and presses > 25 + 10:
            break
    first.context.close()
    deadline = time.monotonic() + 15
    while app.server.participant("C3").connected:  # the server saw the tab go
        assert time.monotonic() < deadline
        time.sleep(0.02)
    again = open_url(app.server.participant_url("C3"))  # same id, new tab
    presses = play_session(again, app.errors)
    row, eps = stored(app, "C3")
    assert row["status"] == "finished"
    assert [e["status"] for e in eps] == ["finished"] * 7  # the interrupted episode simply continued
    for e in eps:
        assert [s["t"] for s in app.store.read.steps(e["id"])] == list(range(25))


def test_a_reopened_tab_after_the_grace_period_replays_the_episode(make_app, open_url):
    app = make_app(reconnect_grace_s=0.0)
    first = open_url(app.server.participant_url("D4"))
    presses = 0
    while True:
        now, presses = play_step(first, presses)
        if now == "task" and presses >= 10:
            break
    first.context.close()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not app.store.read.episodes(status="aborted"):
        time.sleep(0.1)
    (aborted,) = app.store.read.episodes(status="aborted")
    kept = len(app.store.read.steps(aborted["id"]))
    assert kept >= 9  # every step answered before the tab closed is in the store
    again = open_url(app.server.participant_url("D4"))
    play_session(again, app.errors)
    row, eps = stored(app, "D4")
    redo = [e for e in eps if e["schedule_index"] == aborted["schedule_index"]]
    assert [e["status"] for e in redo] == ["aborted", "finished"] and redo[0]["env_seed"] == redo[1]["env_seed"]
    assert sum(e["status"] == "finished" for e in eps) == 7


def test_experimenter_sees_participants_downloads_data_and_a_wrong_token_sees_nothing(make_app, open_url):
    app = make_app()
    p = open_url(app.server.participant_url("E5"))
    play_step(p, 0)  # past the instructions
    play_step(p, 0)
    exp = open_url(app.server.experimenter_url)
    exp.wait_for_function("document.body.innerText.includes('E5')", timeout=15000)
    with exp.expect_download() as dl:
        exp.get_by_text(re.compile("download", re.I)).first.click()
    data = Path(dl.value.path()).read_bytes()
    names = set(zipfile.ZipFile(io.BytesIO(data)).namelist())
    assert {"steps.csv", "episodes.csv", "participants.csv"} <= names
    bad = open_url(app.server.url + "?token=wrong")
    bad.wait_for_function("document.body.innerText.includes('not valid')", timeout=15000)
    assert "E5" not in bad.inner_text("body")
    assert "E5" not in p.inner_text("body") or current_page(p) == "task"


def test_serve_command_prints_urls_and_stops_cleanly(tmp_path, open_url):
    db = tmp_path / "cli.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-m", "study_app.cli", "serve", str(SMALL), "--db", str(db), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        lines = [proc.stdout.readline() for _ in range(3)]
        url = re.search(r"participants: (\S+)", "".join(lines)).group(1)  # P01's signed link
        assert re.search(r"experimenter: \S+\?token=\S+", "".join(lines)) and "?pid=P01&k=" in url
        page = open_url(url)
        wait_page(page, "instructions")
    finally:
        proc.send_signal(signal.SIGINT)
        try:  # communicate drains both pipes: a server blocked writing to a full pipe cannot stop
            _, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
            raise AssertionError(f"serve did not stop within 30 s of Ctrl-C; its stderr:\n{err[-3000:]}") from None
    assert proc.returncode == 0, err[-3000:]
    assert db.exists()
