"""The participant's task view in a real browser: key presses through the one step loop."""

from __future__ import annotations

import time

import pytest
from browser_helpers import frame_base, gridnav_setup, wait_frame, wait_page

from assistant.base import Unassisted
from assistant.loop import run_episode
from domains.registry import get_plugin
from study_app.participation.participant import ParticipantDisconnected

GRIDNAV = get_plugin("gridnav")

KEYS = "wadswwdaswwadwsdwwawdswaw"  # 25 presses, every action several times


def test_gridnav_episode_by_key_presses(server, open_tab, pool, artifacts):
    page = open_tab("?pid=p1")
    p = server.wait_for_participant("p1")
    env = gridnav_setup(p, max_steps=25, label="Episode 1 of 3")
    p.show_progress(0, 3, "Episode 1 of 3")
    seen = []
    fut = pool.submit(run_episode, env, Unassisted(), p, seed=7, measure=p.timing_measure, on_step=seen.append)
    base = frame_base(p)
    scroll0 = page.evaluate("[window.scrollX, window.scrollY]")
    for i, k in enumerate(KEYS):
        wait_frame(page, base + i + 1)
        if i == 0:
            # an auto-repeated key-down (held key) must not count as a second press
            page.keyboard.down("s")
            page.keyboard.down("s")
            page.keyboard.up("s")
            wait_frame(page, base + 2)
            continue
        if i == 5:  # a key that is not a task key does nothing but point at the legend
            page.keyboard.press("x")
            page.wait_for_selector("#ase-legend.ase-flash")
            assert page.locator("#ase-keyhint").is_visible()
        if i == 12:
            page.screenshot(path=str(artifacts / "task_view.png"))
        page.keyboard.press(k)
    ep = fut.result(timeout=30)
    keys = "s" + KEYS[1:]
    assert len(ep.steps) == 25
    assert ep.actions == [GRIDNAV.controls.keys[k] for k in keys]
    assert [s.t for s in seen] == list(range(25))
    assert all(s.measures["browser_lag_steps"] == 0 for s in ep.steps)
    assert all(s.measures["browser_frame_sent"] > 0 for s in ep.steps)
    # the task keys moved nothing on the page and viser's camera did not see them
    assert page.evaluate("[window.scrollX, window.scrollY]") == scroll0
    assert page.locator("#ase-legend kbd").all_inner_texts() == ["W", "A", "D", "S"]
    status = page.locator("#ase-status").inner_text()
    assert "Episode 1 of 3" in status and "25 of 25" in status
    assert server.registry.get("p1").page == "task"
    # a 536x612 frame in a 1000x760 window is scaled down: smooth, not pixelated
    assert page.evaluate("document.getElementById('ase-screen').style.imageRendering") == "auto"


def test_two_participants_each_get_their_own_frames(server, open_tab, pool):
    tabs = {pid: open_tab(f"?pid={pid}") for pid in ("alice", "bob")}
    ps = {pid: server.wait_for_participant(pid) for pid in tabs}
    envs = {pid: gridnav_setup(ps[pid], max_steps=5, label=f"Episode of {pid}") for pid in tabs}
    futs = {pid: pool.submit(run_episode, envs[pid], Unassisted(), ps[pid], seed=seed) for pid, seed in (("alice", 1), ("bob", 2))}
    presses = {"alice": "wwwww", "bob": "adsad"}
    for i in range(5):
        for pid, page in tabs.items():
            wait_frame(page, i + 1)
            assert page.locator("#ase-status").inner_text().startswith(f"Episode of {pid}")
            page.keyboard.press(presses[pid][i])
    eps = {pid: f.result(timeout=30) for pid, f in futs.items()}
    for pid, ep in eps.items():
        assert ep.actions == [GRIDNAV.controls.keys[k] for k in presses[pid]]
    # each tab shows its own participant's last frame, and the two differ
    srcs = {pid: tabs[pid].locator("#ase-screen").get_attribute("src") for pid in tabs}
    assert srcs["alice"] != srcs["bob"]
    for pid in tabs:
        assert srcs[pid] == ps[pid].tab.frame_url
    assert "bob" not in tabs["alice"].locator("body").inner_text()
    assert "alice" not in tabs["bob"].locator("body").inner_text()


def test_closing_the_tab_raises_participant_disconnected(server, open_tab, pool):
    page = open_tab("?pid=p-close")
    p = server.wait_for_participant("p-close")
    env = gridnav_setup(p, max_steps=25)
    seen = []
    fut = pool.submit(run_episode, env, Unassisted(), p, seed=3, on_step=seen.append)
    for i in range(3):
        wait_frame(page, i + 1)
        page.keyboard.press("w")
    wait_frame(page, 4)
    page.close()
    with pytest.raises(ParticipantDisconnected) as exc:
        fut.result(timeout=15)
    assert exc.value.pid == "p-close" and exc.value.during == "act"
    assert [s.t for s in seen] == [0, 1, 2]  # the partial episode is intact for the runner
    assert server.registry.get("p-close").connection == "disconnected"
    # later calls fail fast too (no hanging)
    with pytest.raises(ParticipantDisconnected):
        p.show_instructions("anyone there?")


def test_reopening_with_the_same_pid_resumes_the_episode(server, open_tab, pool):
    page = open_tab("?pid=p-back")
    p = server.wait_for_participant("p-back")
    p.tab.reconnect_grace_s = 20.0
    env = gridnav_setup(p, max_steps=6)
    fut = pool.submit(run_episode, env, Unassisted(), p, seed=4, measure=p.timing_measure)
    for i, k in enumerate("wad"):
        wait_frame(page, i + 1)
        page.keyboard.press(k)
    wait_frame(page, 4)
    page.context.close()
    t0 = time.monotonic()
    while p.connected and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert not p.connected
    page = open_tab("?pid=p-back")
    wait_page(page, "task")
    for i, k in enumerate("swd"):
        wait_frame(page, 4 + i)
        page.keyboard.press(k)
    ep = fut.result(timeout=30)
    assert ep.actions == [GRIDNAV.controls.keys[k] for k in "wadswd"]
    assert [s.t for s in ep.steps] == list(range(6))
    assert ep.steps[3].measures["browser_wait_ms"] > 0
