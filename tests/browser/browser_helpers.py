"""Small helpers shared by the browser tests."""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path

from domains.gridnav.env import GridNavEnv
from domains.gridnav.render import render_screen
from domains.registry import get_plugin

GRIDNAV = get_plugin("gridnav")


def wait_page(page, page_id: str, timeout: float = 15000) -> None:
    page.wait_for_selector(f'[data-ase-page="{page_id}"]', timeout=timeout)


def wait_frame(page, frame_id: int, timeout: float = 15000) -> None:
    """Until the frame with this id (or a later one) is on the tab's screen."""
    page.wait_for_function(f"window.__ase && window.__ase.f >= {int(frame_id)}", timeout=timeout)


def gridnav_setup(participant, max_steps: int = 25, label: str = "Episode 1 of 1") -> GridNavEnv:
    env = GridNavEnv(max_steps=max_steps)
    participant.configure(
        controls=GRIDNAV.controls, max_steps=max_steps, label=label, screen_for_task=lambda goal: partial(render_screen, env.world, goal)
    )
    return env


def frame_base(participant) -> int:
    """Id of the last frame this participant was sent (the next episode's first is this + 1)."""
    return participant.tab.fid


CURRENT = "(() => { const e = document.querySelector('[data-ase-page]'); return e && e.dataset.asePage; })()"


def current_page(page) -> str | None:
    return page.evaluate(CURRENT)


def play_step(page, presses: int, keys: str = "wasd") -> tuple[str | None, int]:
    """Do what a participant would on the page now showing (continue, one key press, answer
    a question with its first option, a questionnaire with 2s). Returns (page id, presses)."""
    now = current_page(page)
    if now == "instructions":
        page.click("#ase-continue")
        page.wait_for_function(f"{CURRENT} !== 'instructions'")
    elif now == "task":
        # A person presses on a frame they have not answered yet. Right after a new episode's
        # page appears, the screen can still hold the last frame of the one before (already
        # answered); a press then is stale and ignored by design, so wait for the new frame.
        f = page.evaluate("window.__ase.f")
        if f < 0 or page.evaluate("window.__asePressedOn") == f:
            page.wait_for_function(f"(window.__ase.f >= 0 && window.__ase.f !== window.__asePressedOn) || {CURRENT} !== 'task'")
            return now, presses
        page.keyboard.press(keys[presses % len(keys)])
        page.evaluate(f"window.__asePressedOn = {f}")
        presses += 1
        page.wait_for_function(f"window.__ase.f > {f} || {CURRENT} !== 'task'")
    elif now in ("answer_task", "answer_questionnaire"):
        if now == "answer_task":
            page.locator('input[name="ase-q0"]').first.check()
        else:
            for i in range(page.locator("table.ase-likert tbody tr").count()):
                page.locator(f'input[name="ase-q{i}"][value="2"]').check()
        page.click("#ase-submit")
        page.wait_for_function(f"{CURRENT} !== {now!r}")
        if current_page(page) == now + "_confirm":  # where the protocol asks for a confirm step
            page.click("#ase-confirm")
            page.wait_for_function(f"{CURRENT} !== {now + '_confirm'!r}")
    elif now in ("transition", "break", "feedback"):
        page.click("#ase-continue")
        page.wait_for_function(f"{CURRENT} !== {now!r}")
    elif now != "closing":  # a page with nothing to do (a busy page): until it changes
        page.wait_for_function(f"{CURRENT} !== {now!r}" if now else f"{CURRENT} !== null", timeout=60000)
    return now, presses


def play_session(page, errors=(), timeout: float = 120.0) -> int:
    """Act like a participant until the closing page; returns the number of key presses."""
    t0, presses = time.monotonic(), 0
    while time.monotonic() - t0 < timeout and not errors:
        now, presses = play_step(page, presses)
        if now == "closing":
            return presses
    raise AssertionError(f"session did not reach the closing page: {list(errors) or 'timeout'}")


def channel_barrier(page, participant) -> None:
    """Until the server has handled every event this tab sent before now (the tab's events
    are handled in order): a waited-for condition instead of a sleep "to let it arrive"."""
    import secrets

    w = 100000 + secrets.randbelow(800000)
    page.evaluate(f"window.__ase.send({{e: 'size', w: {w}, h: 1}})")
    deadline = time.monotonic() + 15
    while participant.tab.client.get("w") != w:
        assert time.monotonic() < deadline, "the tab's events did not reach the server"
        time.sleep(0.01)


def server_barrier(page, participant) -> None:
    """Until this tab has received everything the server sent it before now (one websocket,
    in order): the participant's header shows a marker the tab then displays."""
    import secrets

    mark = f"barrier {secrets.token_hex(4)}"
    participant.show_progress(0, 1, mark)
    page.wait_for_function(f"document.body.innerText.includes({mark!r})")


DOCS_SHOTS = Path(__file__).resolve().parents[2] / "artifacts" / "docs"


def docs_screenshot(page, name: str, **kwargs) -> None:
    """Save the page as ``artifacts/docs/NAME.png``: the documentation site's screenshots
    (docs/gen_pages.py copies them in at build time; a missing one shows a placeholder)."""
    DOCS_SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(DOCS_SHOTS / f"{name}.png"), **kwargs)


# study.js's own keydown listener stops the event (a task key moves nothing else): note the
# moment it hands a key-down to the channel instead
_KEYDOWN = (
    "(() => { const A = window.__ase, send = A.send; A.send = function (ev) {"
    " if (ev.k !== undefined && ev.d) window.__aseKeyDownAt = performance.now(); return send.apply(this, arguments); }; })()"
)


def _arrived_after(page, fid: int) -> float | None:
    """performance.now() at which the first frame after ``fid`` was shown (window.__ase.fl)."""
    return page.evaluate(
        f"(() => {{ const e = window.__ase.fl.find(x => x[0] > {fid}); return e ? e[1] - performance.timeOrigin : null; }})()"
    )


def task_turns(page, deadline_s: float, on_task=None):
    """Play the pages between tasks (`play_step`) until the closing page or ``deadline_s``,
    yielding whenever the task page is up (``on_task()`` once, before the first)."""
    started = False
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        now = current_page(page)
        if now == "closing":
            return
        if now != "task":
            play_step(page, 0)
            continue
        if not started:
            started = True
            if on_task is not None:
                on_task()
        yield


def step_latencies(page, steps: int, on_task=None, deadline_s: float = 240.0) -> list[float]:
    """Key-down to next-frame latencies (ms, measured in the page) of ``steps`` presses in a
    turn-based task; the pages between are played (`play_step`). ``on_task()``: called once,
    when the first task page is up."""
    page.evaluate(_KEYDOWN)
    lat: list[float] = []
    for _ in task_turns(page, deadline_s, on_task):
        if len(lat) >= steps:
            break
        f = page.evaluate("window.__ase.f")
        if f < 0 or page.evaluate("window.__asePressedOn") == f:
            page.wait_for_function(
                f"(window.__ase.f >= 0 && window.__ase.f !== window.__asePressedOn) || {CURRENT} !== 'task'", timeout=60000
            )
            continue
        page.evaluate(f"window.__asePressedOn = {f}")
        page.keyboard.press("wasd"[len(lat) % 4])
        page.wait_for_function(f"window.__ase.f > {f} || {CURRENT} !== 'task'", timeout=60000)
        t, kd = _arrived_after(page, f), page.evaluate("window.__aseKeyDownAt")
        if t is not None and kd is not None and current_page(page) == "task":
            lat.append(t - kd)
    return lat
