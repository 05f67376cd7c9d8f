"""The session bugs of issue 11, each in a real browser: an aborted participant who reloads
(kept aborted, resumed by the experimenter), an abort recorded as such, a key pressed during
a pause (a cue to press again), banner redraws not counted as frames; the experimenter's
controls (Start only with --require-start, none for finished participants, elapsed time and
schedule position)."""

from __future__ import annotations

import time

from browser_helpers import channel_barrier, current_page, frame_base, gridnav_setup, play_step, server_barrier, wait_frame, wait_page

from assistant.base import Unassisted
from assistant.loop import run_episode


def _wait(cond, timeout=15.0):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.05)


def _into_task(page):
    presses = 0
    while current_page(page) != "task":
        _, presses = play_step(page, presses)
    return presses


def test_an_aborted_participant_who_reloads_is_told_so_until_resumed(make_app, open_url):
    app = make_app()
    link = app.server.participant_url("A1")
    page = open_url(link)
    _into_task(page)
    exp = open_url(app.server.experimenter_url)
    wait_page(exp, "experimenter")
    exp.on("dialog", lambda d: d.accept())
    exp.click('button[data-cmd="abort"][data-pid="A1"]')
    wait_page(page, "aborted")
    sid = app.study.study_id
    _wait(lambda: app.store.read.participant(sid, "A1")["status"] == "aborted")
    _wait(lambda: app.registry.get("A1").state == "aborted")  # recorded as an abort, not a disconnect
    assert [e["status"] for e in app.store.read.episodes()] == ["aborted"]
    page.reload()
    page.wait_for_function("window.__ase && window.__ase.el !== null", timeout=20000)
    wait_page(page, "aborted")  # not the instructions with a Continue that does nothing
    channel_barrier(page, app.server.participant("A1"))  # the reload's hello is handled: nothing redraws it
    server_barrier(page, app.server.participant("A1"))
    assert current_page(page) == "aborted"
    exp.locator('button[data-cmd="unabort"][data-pid="A1"]').wait_for()
    exp.click('button[data-cmd="unabort"][data-pid="A1"]')
    page.wait_for_function(
        "['instructions', 'task'].includes(document.querySelector('[data-ase-page]').dataset.asePage)", timeout=20000
    )  # resumes at the aborted episode (nothing finished yet: instructions first)
    _wait(lambda: app.store.read.participant(sid, "A1")["status"] == "active")
    _into_task(page)
    play_step(page, 0)
    _wait(lambda: len(app.store.read.episodes()) == 2)
    assert [e["status"] for e in app.store.read.episodes()] == ["aborted", "running"]
    assert [e["kind"] for e in app.store.read.participant_events(sid, "A1")] == ["resumed"]


def test_a_key_pressed_during_a_pause_gets_a_cue_to_press_again(server, open_tab, pool):
    page = open_tab("?pid=k1")
    p = server.wait_for_participant("k1")
    env = gridnav_setup(p, max_steps=3)
    fut = pool.submit(run_episode, env, Unassisted(), p, seed=3, measure=p.timing_measure)
    base = frame_base(p)
    wait_frame(page, base + 1)
    page.keyboard.press("w")
    wait_frame(page, base + 2)
    p.tab.control("pause")
    page.wait_for_selector("#ase-banner")
    page.keyboard.press("w")  # dropped: the participant must be told
    page.wait_for_function(
        "document.getElementById('ase-banner') && document.getElementById('ase-banner').innerText.includes('press it again')"
    )
    p.tab.control("resume")
    page.wait_for_function(
        "document.getElementById('ase-banner') && document.getElementById('ase-banner').innerText.includes('please press again')"
    )
    assert len(p.timings) == 1  # the press in the pause was not an action
    page.keyboard.press("w")
    wait_frame(page, base + 3)
    page.wait_for_function("!document.getElementById('ase-banner')")
    page.keyboard.press("w")
    ep = fut.result(timeout=20)
    assert len(ep.steps) == 3


def test_banner_redraws_are_not_counted_as_frames(server, open_tab, pool):
    page = open_tab("?pid=f1")
    p = server.wait_for_participant("f1")
    env = gridnav_setup(p, max_steps=2)
    fut = pool.submit(run_episode, env, Unassisted(), p, seed=3, measure=p.timing_measure)
    base = frame_base(p)
    wait_frame(page, base + 1)
    n0 = page.evaluate("window.__ase.nf")
    for _ in range(3):
        p.tab.control("pause")
        page.wait_for_selector("#ase-banner")
        p.tab.control("resume")
        page.wait_for_function("!document.getElementById('ase-banner')")
    server_barrier(page, p)  # whatever the server sent has arrived
    assert page.evaluate("window.__ase.nf") == n0  # the same frame drawn again is no new frame
    page.keyboard.press("w")
    wait_frame(page, base + 2)
    assert page.evaluate("window.__ase.nf") == n0 + 1
    page.keyboard.press("w")
    fut.result(timeout=20)


def test_experimenter_controls_follow_the_participants_state(make_app, open_url, tmp_path):
    app = make_app()
    page = open_url(app.server.participant_url("C1"))
    _into_task(page)
    exp = open_url(app.server.experimenter_url)
    wait_page(exp, "experimenter")
    row = exp.locator('tr[data-pid="C1"]')
    row.filter(has_text="episode 1 of 7").wait_for()  # the schedule position
    assert exp.locator('button[data-cmd="start"]').count() == 0  # no --require-start: no Start
    elapsed = row.locator("td.ase-elapsed")
    first = elapsed.inner_text()
    exp.wait_for_function(
        f"document.querySelector('tr[data-pid=\"C1\"] td.ase-elapsed').innerText !== {first!r}", timeout=5000
    )  # ticks in the browser
    app.registry.update("C1", state="finished")
    exp.wait_for_function('document.querySelector(\'button[data-cmd="pause"][data-pid="C1"]\').disabled')
    assert exp.locator('button[data-cmd="abort"][data-pid="C1"]').is_disabled()
    exp.evaluate("window.__ase.ui({r:'exp', a:'abort', pid:'C1'})")  # a forged click does nothing either
    exp.evaluate("window.__ase.ui({r:'exp', a:'watch', pid:'C1'})")  # handled after it, in order
    _wait(lambda: app.registry.watched == "C1")
    assert not app.server.participant("C1").aborted


def test_start_is_shown_with_require_start_only(make_app, open_url):
    app = make_app(require_start=True)
    page = open_url(app.server.participant_url("R1"))
    wait_page(page, "message")
    exp = open_url(app.server.experimenter_url)
    wait_page(exp, "experimenter")
    exp.locator('button[data-cmd="start"][data-pid="R1"]').wait_for()
    exp.click('button[data-cmd="start"][data-pid="R1"]')
    wait_page(page, "instructions")
