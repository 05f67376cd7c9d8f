"""Real-time held keys in a real browser (synthetic 20 steps/s domain): down, up, auto-repeat
ignored, losing focus releases everything, a hidden tab pauses play."""

from __future__ import annotations

import itertools
import time

from assistant.base import Unassisted
from assistant.loop import RealTimeClock, run_episode
from study_app.serving import synthetic

RATE = 20.0


def _setup(p, max_steps):
    env = synthetic.DotEnv(max_steps=max_steps)
    p.configure(
        controls=synthetic.controls(RATE),
        screen=synthetic.make_screen(max_steps=max_steps, size=(120, 160)),
        max_steps=max_steps,
        label="Real time",
    )
    return env


def _runs(actions):
    return [k for k, _ in itertools.groupby(actions)]


def _wait(cond, timeout=10.0):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.02)


def _real_focus(page):
    """Playwright fakes focus for every page; turn that off so switching tabs really blurs."""
    page.context.new_cdp_session(page).send("Emulation.setFocusEmulationEnabled", {"enabled": False})
    page.bring_to_front()


def test_held_keys_down_up_repeat_and_blur(server, open_tab, pool, artifacts):
    page = open_tab("?pid=rt1")
    p = server.wait_for_participant("rt1")
    _real_focus(page)
    env = _setup(p, max_steps=70)
    fut = pool.submit(run_episode, env, Unassisted(), p, clock=RealTimeClock(RATE), measure=p.timing_measure)
    page.wait_for_selector("#ase-banner:has-text('Press the space bar to start')")
    page.keyboard.down("ArrowRight")
    _wait(lambda: p.tab.held_keys == ("arrowright",))
    time.sleep(0.4)
    page.screenshot(path=str(artifacts / "realtime_view.png"))
    # a 160x120 frame scaled up ~4x: drawn pixelated (crisp), and filling the window
    assert page.evaluate("document.getElementById('ase-screen').style.imageRendering") == "pixelated"
    page.keyboard.down("ArrowRight")  # auto-repeat: ignored
    time.sleep(0.2)
    page.keyboard.up("ArrowRight")
    _wait(lambda: p.tab.held_keys == ())
    time.sleep(0.4)
    page.keyboard.down("a")
    _wait(lambda: p.tab.held_keys == ("a",))
    time.sleep(0.4)
    other = page.context.new_page()  # focus goes to another tab: the held key must be released
    _real_focus(other)
    _wait(lambda: p.tab.held_keys == ())
    ep = fut.result(timeout=20)
    page.keyboard.up("a")
    acts = ep.actions
    assert len(acts) == 70
    assert _runs(acts) == [synthetic.RIGHT, synthetic.IDLE, synthetic.LEFT, synthetic.IDLE]
    assert acts[0] == synthetic.RIGHT  # the press that started the episode is held
    assert acts[-1] == synthetic.IDLE  # released by the blur although no key-up was sent
    timings = p.timings
    assert sum(t.key_events for t in timings) == 4  # right down/up, a down, a released on blur
    lags = [t.lag_steps for t in timings if t.lag_steps is not None]
    # the start press lands on step 0 (the frame it answered); a change made while frame t was
    # on screen lands on t + 1 at the earliest, since step t's action is read as frame t is sent
    assert len(lags) == 4 and lags[0] == 0 and all(lag >= 1 for lag in lags[1:])
    sent = [t.frame_sent for t in timings]
    assert all(b > a for a, b in zip(sent, sent[1:]))


def test_hidden_tab_pauses_and_resumes(server, open_tab, pool):
    page = open_tab("?pid=rt2")
    p = server.wait_for_participant("rt2")
    env = _setup(p, max_steps=30)
    fut = pool.submit(run_episode, env, Unassisted(), p, clock=RealTimeClock(RATE), measure=p.timing_measure)
    page.wait_for_selector("#ase-banner:has-text('Press the space bar to start')")
    page.keyboard.down("d")
    _wait(lambda: len(p.timings) >= 8)
    # Headless Chromium never hides a tab; fake the page's visibility the way a browser would report it.
    page.evaluate(
        "Object.defineProperty(document,'hidden',{configurable:true,get:()=>true});document.dispatchEvent(new Event('visibilitychange'))"
    )
    _wait(lambda: not p.tab.visible)
    assert p.tab.held_keys == ()
    n = len(p.timings)
    time.sleep(0.5)
    assert len(p.timings) <= n + 1  # play is held (at most the step in flight completes)
    assert server.registry.get("rt2").connection == "hidden"
    page.keyboard.up("d")
    page.evaluate(
        "Object.defineProperty(document,'hidden',{configurable:true,get:()=>false});document.dispatchEvent(new Event('visibilitychange'))"
    )
    page.wait_for_selector("#ase-banner:has-text('Press the space bar to continue')")
    page.keyboard.press("a")
    ep = fut.result(timeout=20)
    assert len(ep.steps) == 30
    assert max(t.paused_s for t in p.timings) >= 0.4
    assert server.registry.get("rt2").connection == "connected"
