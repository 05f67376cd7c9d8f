"""Every participant page at 390, 1100, 1280 and 1920 px wide: nothing runs off the window, the
frame is drawn at a whole number of device pixels per pixel (crisp), Enter presses the
page's main button, Likert columns are equal. Screenshots go to artifacts/pages/."""

from __future__ import annotations

import pytest
from browser_helpers import docs_screenshot, gridnav_setup, wait_frame, wait_page

from domains.registry import get_plugin

WIDTHS = {390: 844, 1100: 760, 1280: 800, 1920: 1080}
DOCS_WIDTH = 1280  # the width whose pages the documentation shows

# every element of our layers must lie inside the window (a table that scrolls inside its
# own box, the experimenter's, is measured by that box)
OVERFLOW = """() => {
  const W = window.innerWidth, bad = [];
  for (const el of document.querySelectorAll('.ase-layer, .ase-layer *')) {
    if (el.closest('.ase-scroll') && !el.classList.contains('ase-scroll')) continue;
    const r = el.getBoundingClientRect();
    if (r.width === 0 || r.height === 0 || getComputedStyle(el).visibility === 'hidden') continue;
    if (r.left < -1 || r.right > W + 1)
      bad.push((el.id || el.className || el.tagName) + ' ' + Math.round(r.left) + '..' + Math.round(r.right));
  }
  const page = document.querySelector('.ase-page');
  if (page && page.scrollWidth > page.clientWidth + 1) bad.push('page scrolls sideways: ' + page.scrollWidth);
  return bad;
}"""


def _check(page, name, width, artifacts, docs: str | None = None):
    """``docs``: also save the page as the documentation's screenshot of that name (at DOCS_WIDTH)."""
    out = artifacts / "pages"
    out.mkdir(exist_ok=True)
    page.wait_for_timeout(0)  # let the page settle its layout
    bad = page.evaluate(OVERFLOW)
    page.screenshot(path=str(out / f"{name}_{width}.png"))
    if docs and width == DOCS_WIDTH:
        docs_screenshot(page, docs)
    assert not bad, f"{name} at {width} px: {bad[:5]}"


@pytest.mark.parametrize("width", list(WIDTHS))
def test_every_participant_page_fits_the_window(width, server, open_tab, pool, artifacts):
    from study_app.serving.app import FINISHED_TEXT, FINISHED_TITLE

    h = WIDTHS[width]
    pid_page = open_tab("", width=width, height=h)
    wait_page(pid_page, "pid")
    _check(pid_page, "pid", width, artifacts, docs="pid")

    page = open_tab(f"?pid=L{width}", width=width, height=h)
    p = server.wait_for_participant(f"L{width}")
    p.show_progress(7, 18, "Episode 8 of 18: a long label that must not push the bar off the screen")
    p.tab.client.update(w=width, h=h)

    def show(call, shows, *args, **kw):
        fut = pool.submit(call, *args, **kw)
        wait_page(page, shows)
        return fut

    fut = show(
        p.ask_consent,
        "consent",
        "You are invited to take part in a study of how people find their way "
        "with an assistant. It takes about 20 minutes.\n\nYou may stop at any time.",
    )
    _check(page, "consent", width, artifacts, docs="consent")
    page.click("#ase-decline")
    wait_page(page, "consent_confirm")
    _check(page, "consent_confirm", width, artifacts)
    page.click("#ase-back")
    wait_page(page, "consent")
    page.click("#ase-agree")
    assert fut.result(10) is True

    fut = show(p.check_device, "screening_key", keyboard=True)
    _check(page, "screening_key", width, artifacts, docs="screening_key")
    page.keyboard.press("Space")
    assert fut.result(10)["keyboard"] is True

    from pathlib import Path

    from sessions.protocol import load_protocol

    root = Path(__file__).resolve().parents[2]
    text = load_protocol(root / "protocols" / "gridnav.yaml").instructions
    fut = show(p.show_instructions, "instructions", text)
    _check(page, "instructions", width, artifacts, docs="instructions")
    page.wait_for_function("document.activeElement && document.activeElement.id === 'ase-continue'")
    page.keyboard.press("Enter")  # the main button has the focus: Enter continues
    assert fut.result(10) is None

    fut = show(
        p.show_instructions,
        "transition",
        "Practice is over. From now on the blue shading is gone: you find your way with the map and what you are told.",
        title="Next part",
        button="Start",
        page_id="transition",
    )
    _check(page, "transition", width, artifacts)
    page.keyboard.press("Enter")
    fut.result(10)

    # the gridnav task: a frame scaled by whole device pixels when scaled up
    from assistant.base import Unassisted
    from assistant.loop import run_episode

    env = gridnav_setup(p, max_steps=3, label="Episode 1 of 18")
    base = p.tab.fid
    fut = pool.submit(run_episode, env, Unassisted(), p, seed=3)
    wait_frame(page, base + 1)
    wait_page(page, "task")
    k = page.evaluate("window.__ase.scale * (window.devicePixelRatio || 1)")
    assert k < 1 or abs(k - round(k)) < 1e-6, k
    _check(page, "task_gridnav", width, artifacts)
    for i in range(3):
        wait_frame(page, base + i + 1)
        page.keyboard.press("w")
    fut.result(20)

    q = {
        "prompt": "Which goal were you sent to?",
        "options": [(0, "row 1, column 2, facing north"), (1, "row 5, column 4, facing west"), (2, "row 3, column 3, facing south")],
    }
    fut = show(p.answer_task, "answer_task", q)
    _check(page, "answer_task", width, artifacts, docs="answer_task")
    page.locator('input[name="ase-q0"]').nth(1).check()
    page.click("#ase-submit")
    assert fut.result(10) == 1  # no confirm page unless the protocol asks for one
    wait_page(page, "saved")
    _check(page, "saved", width, artifacts)

    p.show_busy("The next part is being prepared for you.", estimate="About 7 more seconds.", fraction=0.35)
    wait_page(page, "busy")
    _check(page, "busy", width, artifacts)

    items = [
        "I was often able to infer my current position and orientation",
        "I was often able to move toward the goal",
        "I often found the guidance helpful",
        "I often forgot which position and orientation I believed I was in",
    ]
    fut = show(p.answer_questionnaire, "answer_questionnaire", "About the last five episodes", items)
    if width == DOCS_WIDTH:
        docs_screenshot(page, "questionnaire")
    page.click("#ase-submit")
    page.wait_for_selector("#ase-error")
    _check(page, "questionnaire_missing", width, artifacts)
    if width >= 1280:  # equal columns, numbers centred over their radios
        cols = page.evaluate(
            "[...document.querySelectorAll('table.ase-likert thead tr:last-child th')].slice(1).map(th => th.getBoundingClientRect().width)"
        )
        assert max(cols) - min(cols) < 1.0, cols
        off = page.evaluate("""[...document.querySelectorAll('table.ase-likert thead tr:last-child th')].slice(1).map((th, j) => {
            const r = document.querySelector('input[name="ase-q0"][value="' + j + '"]').getBoundingClientRect();
            const t = th.getBoundingClientRect(); return Math.abs((t.left + t.right) / 2 - (r.left + r.right) / 2); })""")
        assert max(off) < 2.0, off
    for i in range(len(items)):
        page.locator(f'input[name="ase-q{i}"][value="{i + 2}"]').check()
    page.click("#ase-submit")
    wait_page(page, "answer_questionnaire_confirm")
    _check(page, "questionnaire_confirm", width, artifacts)
    page.click("#ase-confirm")
    assert fut.result(10) == [3, 4, 5, 6]

    fut = show(p.show_instructions, "feedback", "You landed safely.", title="How it went", button="Next", page_id="feedback")
    _check(page, "feedback", width, artifacts)
    page.keyboard.press("Enter")
    fut.result(10)
    fut = show(
        p.show_instructions,
        "break",
        "Time for a short break. Rest your eyes for a moment, then continue when you are ready.",
        title="Time for a break",
        page_id="break",
    )
    _check(page, "break", width, artifacts)
    page.keyboard.press("Enter")
    fut.result(10)

    # the lander: a real-time task waiting for the space bar, with its legend
    lander = get_plugin("lander")
    options = lander.options({})
    lenv = lander.make_env(options)
    screen = lander.make_screen(options, False)
    screen.bind(lenv)
    lenv.reset(seed=1)
    p.configure(controls=lander.controls, screen=screen, screen_for_task=None, max_steps=150, label="Episode 2 of 30")
    p.reset(None)
    fut = pool.submit(p.act, 0.0)
    page.wait_for_selector("#ase-banner:has-text('Press the space bar to start')")
    _check(page, "task_lander", width, artifacts)
    page.keyboard.press("Space")
    fut.result(10)

    p.interludes.completion_code = "C0DE7F"
    p.show_done("Thank you for taking part. You may close this window now.")
    wait_page(page, "closing")
    _check(page, "closing", width, artifacts, docs="closing")
    p.show_done(FINISHED_TEXT, title=FINISHED_TITLE)
    page.wait_for_selector(f"text={FINISHED_TITLE}")
    _check(page, "finished_already", width, artifacts)
    p.tab.control("abort")
    wait_page(page, "aborted")
    _check(page, "aborted", width, artifacts)

    bad = open_tab("?token=" + "x" * 20, width=width, height=h)
    wait_page(bad, "invalid")
    _check(bad, "invalid_link", width, artifacts)
    exp = open_tab("?token=" + server.token, width=width, height=h)
    wait_page(exp, "experimenter")
    _check(exp, "experimenter", width, artifacts)
