"""Participant ids as a browser sends them: opened links take no slot, ids match whole,
a protocol's list of ids is obeyed, a stopped study says so on the experimenter's page."""

from __future__ import annotations

import shutil
import time
from pathlib import Path

from browser_helpers import wait_page

SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


def test_links_opened_and_closed_take_no_slot(make_app, browser):
    app = make_app()
    for k in range(5):  # five people open their link, read the instructions and close the tab
        ctx = browser.new_context()
        page = ctx.new_page()
        page.goto(app.server.participant_url(f"T{k}"))
        wait_page(page, "instructions")
        ctx.close()
    deadline = time.monotonic() + 15
    while any(app.server.participant(f"T{k}").connected for k in range(5)):  # the server saw them go
        assert time.monotonic() < deadline
        time.sleep(0.02)
    assert app.store.read.participants(app.study.study_id) == []
    ctx = browser.new_context()
    page = ctx.new_page()
    page.goto(app.server.participant_url("P01"))
    wait_page(page, "instructions")
    page.click("#ase-continue")
    wait_page(page, "task")
    rows = app.store.read.participants(app.study.study_id)
    assert [(r["pid"], r["idx"]) for r in rows] == [("P01", 0)]  # the first to play gets the first slot
    ctx.close()


def test_an_id_with_a_trailing_newline_is_not_a_second_participant(make_app, open_url):
    """``?pid=P01%0A`` with P01's signature is not P01's link: the gate refuses it (the id
    must match whole), with a page, before any websocket."""
    app = make_app()
    page = open_url(app.server.participant_url("P01"))
    wait_page(page, "instructions")
    again = open_url(app.server.participant_url("P01").replace("pid=P01", "pid=P01%0A"))  # the same signed link
    wait_page(again, "invalid")
    assert "not valid" in again.inner_text("body")
    assert sorted(p.pid for p in app.server.participants()) == ["P01"]
    assert "not a valid participant ID" in app.server._pid_problem("P01\n")


def test_a_protocol_list_of_ids_is_obeyed(make_app, open_url, tmp_path):
    listed = tmp_path / "listed.yaml"
    listed.write_text(SMALL.read_text() + "participants: [P01, P02]\nlinks: typed\n")
    app = make_app(protocol=listed)
    page = open_url(app.server.participant_url("X99"))
    wait_page(page, "pid")
    assert "not on this study's list" in page.inner_text("body")
    page.fill("#ase-pid", "P02")
    page.press("#ase-pid", "Enter")
    wait_page(page, "instructions")


def test_the_experimenter_page_says_the_study_stopped_when_the_database_vanished(make_app, open_url, tmp_path, artifacts):
    folder = tmp_path / "live"
    folder.mkdir()
    app = make_app(db=folder / "study.sqlite", watch_s=0.1)
    exp = open_url(app.server.experimenter_url)
    exp.wait_for_selector('[data-ase-page="experimenter"]')
    shutil.rmtree(folder)
    exp.wait_for_selector("#ase-alert", timeout=15000)
    text = exp.inner_text("#ase-alert")
    assert "The study has stopped" in text and "was removed while the study ran" in text
    exp.screenshot(path=str(artifacts / "experimenter_store_vanished.png"))
