"""The experimenter view behind its token; participants and wrong tokens see none of it."""

from __future__ import annotations

import time

import pytest
from browser_helpers import channel_barrier, wait_page

from study_app.participation.participant import ParticipantAborted


def _wait(cond, timeout=10.0):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.02)


def test_experimenter_view_lists_participants_and_sends_commands(server, open_tab, pool, artifacts):
    exp = open_tab(f"?token={server.token}")
    wait_page(exp, "experimenter")
    assert "No participants yet" in exp.locator("#ase-participants").inner_text()
    part = open_tab("?pid=e1")
    p = server.wait_for_participant("e1")
    reg = server.registry
    reg.update("e1", block="B2", condition="naive_ase", episode="3/12")
    reg.set_training(0.5, "Retraining the user model")
    reg.add_params(1, {"theta": 0.25}, note="after block 1")
    row = exp.locator('tr[data-pid="e1"]')
    row.filter(has_text="naive_ase").wait_for()
    assert "connected" in row.inner_text() and "3/12" in row.inner_text()
    heads = exp.locator("#ase-participants thead th").all_inner_texts()
    cells = row.locator("td").all_inner_texts()
    assert len(heads) == len(cells) and cells[heads.index("condition")] == "naive_ase"
    exp.locator("#ase-training").filter(has_text="50%").wait_for()
    assert "0.25" in exp.locator("#ase-params").inner_text()
    exp.screenshot(path=str(artifacts / "experimenter_view.png"))

    commands = []
    reg.on_command(lambda pid, cmd: commands.append((pid, cmd)))
    exp.click('button[data-cmd="pause"][data-pid="e1"]')
    _wait(lambda: reg.get("e1").paused)
    exp.locator('button[data-cmd="resume"][data-pid="e1"]').wait_for()
    exp.click('button[data-cmd="resume"][data-pid="e1"]')
    _wait(lambda: not reg.get("e1").paused)
    exp.click('button[data-cmd="start"][data-pid="e1"]')
    assert p.wait_for_start(timeout=5)

    reg.set_download(lambda: ("study.json", b'{"ok": true}'))
    exp.locator("button#ase-download").wait_for()
    with exp.expect_download() as dl:
        exp.click("#ase-download")
    assert dl.value.suggested_filename == "study.json"

    fut = pool.submit(p.show_instructions, "Waiting for you.")
    wait_page(part, "instructions")
    exp.on("dialog", lambda d: d.accept())  # abort asks "are you sure?"
    exp.click('button[data-cmd="abort"][data-pid="e1"]')
    with pytest.raises(ParticipantAborted):
        fut.result(timeout=10)
    wait_page(part, "aborted")
    assert commands == [("e1", "pause"), ("e1", "resume"), ("e1", "start"), ("e1", "abort")]


def test_participants_and_wrong_tokens_see_nothing_of_it(server, open_tab):
    a = open_tab("?pid=alice")
    server.wait_for_participant("alice")
    server.registry.update("alice", condition="ase")
    bad = open_tab("?token=not-the-token")
    wait_page(bad, "invalid")
    b = open_tab("?pid=bob")
    server.wait_for_participant("bob")
    for page in (bad, a, b):
        html = page.content()
        assert server.token not in html
        assert "ase-participants" not in html and "Parameter history" not in html
    assert "alice" not in bad.locator("body").inner_text()
    assert "alice" not in b.locator("body").inner_text()
    assert "not valid" in bad.locator("body").inner_text()
    # a participant tab's buttons cannot drive experimenter commands
    b.evaluate("window.__ase.ui({r:'exp', a:'abort', pid:'alice'})")
    channel_barrier(b, server.participant("bob"))  # the forged click has been handled (and ignored)
    assert server.registry.get("alice").note != "aborted"
    assert server.participant("alice").connected
