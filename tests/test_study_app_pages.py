"""The participant's pages and drawings without a browser: what issue 17 fixed, item by item."""

from __future__ import annotations

import re
import threading
import time
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from recording_view import RecordingView

from domains.base import Controls
from study_app.participation.participant import BrowserParticipant, ParticipantDisconnected
from study_app.participation.step_timer import FakeClock
from study_app.web import pages
from study_app.web.assets import paragraphs
from study_app.web.keys import BrowserEvent, KeyEvent

ROOT = Path(__file__).resolve().parents[1]


def until(cond, timeout=5.0):
    """Poll a condition (threads hand over through the participant's lock)."""
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.002)


def click(p, view, action, **data):
    p.handle_events(view, [BrowserEvent("ui", {"r": p.tab.request, "a": action, **data}, time.monotonic() + 10)])


def key(p, view, name, frame, received=None, down=True):
    p.handle_events(view, [KeyEvent(name, down, frame, 0.0, time.monotonic() if received is None else received)])


# -- wording -------------------------------------------------------------------------------
def test_protocol_line_wraps_become_spaces_paragraphs_and_lists_stay_and_text_is_escaped():
    html = str(
        paragraphs("You are somewhere in a\nbuilding, facing north, east, south or west, but\non the map.\n\n- W moves\n- A <turns>")
    )
    assert "<br" not in html and "but on the map." in html
    assert html.count("<p>") == 1 and "<li>W moves</li>" in html and "&lt;turns&gt;" in html


def test_gridnav_instructions_say_what_the_circles_and_the_lit_border_mean():
    from sessions.protocol import load_protocol

    text = load_protocol(ROOT / "protocols" / "gridnav.yaml").instructions
    assert "where that thing could be" in text and "border of the map lights up" in text
    assert "rows numbered" in text  # the question names the goal by row and column


def test_a_pages_main_button_takes_the_focus_and_likert_columns_are_equal():
    body = pages.instructions_body("i1", "How it works", "Press Enter.", "Continue")
    assert "data-primary" in body
    form = pages.form_body(
        "f1",
        "Q",
        "",
        ["a", "b"],
        [str(i) for i in range(1, 8)],
        [None, None],
        [],
        kind="likert",
        anchors=("Strongly disagree", "Strongly agree"),
    )
    assert form.count("<col>") == 7 and 'class="item"' in form  # every option column alike: table-layout fixed
    from study_app.web.assets import static_text

    css = static_text("study.css")
    assert re.search(r"table\.ase-likert \{[^}]*table-layout: fixed", css)
    assert "Strongly disagree" in form.split("<tbody>")[0]  # anchors in a row of their own, not in the number cells


def test_busy_pages_have_a_spinner_an_estimate_and_progress():
    body = pages.message_body("Please wait", "The next part is being prepared.", busy=True, estimate="About 7 seconds.", fraction=0.4)
    assert "ase-spinner" in body and "About 7 seconds." in body and "width:40%" in body and 'aria-live="polite"' in body
    assert "ase-spinner" not in pages.message_body("Thank you", "Saved.")


def test_package_data_ships_the_browser_code_and_the_templates():
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = conf["tool"]["setuptools"]["package-data"]["study_app"]
    shipped = {f for g in globs for f in (ROOT / "study_app").glob(g)}
    files = {f for d in ("static", "templates") for f in (ROOT / "study_app" / d).iterdir() if f.is_file()}
    assert files and files <= shipped
    assert any(d.startswith("jinja2") for d in conf["project"]["dependencies"])
    assert conf["tool"]["pytest"]["ini_options"]["timeout"] > 0


# -- drawings ------------------------------------------------------------------------------
def test_gridnav_map_numbers_its_rows_and_columns():
    from domains.gridnav.env import GridNavEnv
    from domains.gridnav.render import CELL, LABELS, MARGIN, render_screen

    img = render_screen(GridNavEnv().world, 3, 0)
    ink = img.sum(axis=2) < 300
    for i in range(5):
        mid = LABELS + MARGIN + int((i + 0.5) * CELL)
        assert ink[2:LABELS, mid - 8 : mid + 8].any(), f"column {i + 1} has no number"
        assert ink[mid - 8 : mid + 8, 2:LABELS].any(), f"row {i + 1} has no number"
    assert not ink[2:LABELS, LABELS + MARGIN + 20 : LABELS + MARGIN + 30].any()  # between the numbers: nothing


def test_lander_flame_shows_the_held_thruster_and_not_the_tilt():
    from domains.lander.actions import LEFT, NOOP, RIGHT
    from domains.lander.env import TiltLanderEnv
    from domains.lander.render import FLAME, render_screen

    env = TiltLanderEnv()
    env.reset(seed=3)
    flame = lambda img: np.all(img == FLAME, axis=2)  # noqa: E731
    none, left, right = (render_screen(env, 0.0, thrust=a) for a in (NOOP, LEFT, RIGHT))
    assert not flame(none).any() and flame(left).any() and flame(right).any()
    cx = env.lander.position[0] * 30
    assert np.nonzero(flame(left))[1].mean() > cx > np.nonzero(flame(right))[1].mean()  # left key: exhaust on the right
    for _ in range(30):
        env.step(LEFT)  # the lander turns
    a = flame(render_screen(env, 0.0, thrust=LEFT))
    b = flame(render_screen(env, 0.0, thrust=LEFT))
    assert (a == b).all() and np.ptp(np.nonzero(a)[0]) < 20  # level: its height does not follow the tilt


def test_lander_episodes_end_at_touchdown_before_ten_seconds_and_the_instructions_say_so():
    """The episode that "ended after 7.9 s": touchdown ends it (as in the original), the
    150-step (10 s at 15 steps/s) limit only cuts off a lander still in the air."""
    from domains.lander.actions import NOOP
    from domains.lander.env import TiltLanderEnv
    from sessions.protocol import load_protocol

    env = TiltLanderEnv()
    steps = []
    for seed in range(5):
        env.reset(seed=seed)
        for t in range(1, 200):
            _, _, term, trunc, _ = env.step(NOOP)
            if term or trunc:
                steps.append((t, term))
                break
    assert all(term and 90 <= t < 150 for t, term in steps)
    text = load_protocol(ROOT / "protocols" / "lander.yaml").instructions
    assert "lasts 10 seconds" not in text and "touches the ground" in text and "at most 10" in text


# -- the participant against a recording tab -------------------------------------------------
def _gridnav_like(**kw):
    c = Controls(keys={"a": 0, "d": 1}, legend={"A": "left", "D": "right"}, realtime=False, idle_action=-1)
    p = BrowserParticipant("u", controls=c, screen=lambda s: np.zeros((4, 4, 3), np.uint8), min_dwell_s=0.0, **kw)
    v = RecordingView()
    p.attach(v)
    return p, v


def test_a_task_answer_needs_no_confirm_page_unless_the_protocol_asks():
    p, v = _gridnav_like()
    box = []
    th = threading.Thread(target=lambda: box.append(p.answer_task({"prompt": "Goal?", "options": [(3, "row 1"), (7, "row 2")]})))
    th.start()
    until(lambda: v.pages[-1:] == ["answer_task"])
    click(p, v, "submit", v=[1])
    th.join(5)
    assert box == [7] and "answer_task_confirm" not in v.pages and v.pages[-1] == "saved"
    assert "ase-spinner" in v.bodies[-1]  # "saved; the next part is being prepared", not a blank wait


def test_transitions_breaks_and_feedback_come_from_the_protocol_between_episodes():
    p, v = _gridnav_like()
    p.interludes.block_intros = {"baseline": "Practice is over."}
    p.interludes.break_every = 2
    p.interludes.feedback = lambda: "You landed safely."
    blocks = ["practice", "baseline", "baseline", "baseline", "baseline"]
    done = threading.Event()

    def run():
        for i, b in enumerate(blocks):
            item = SimpleNamespace(practice=b == "practice", block=b, condition="unassisted")
            p.begin_episode(SimpleNamespace(item=item, number=i + 1, total=5, screen=p.feed.screen, controls=p.controls, max_steps=3))
        done.set()

    threading.Thread(target=run, daemon=True).start()
    seen = []
    while not done.is_set():
        if p.page_id in ("feedback", "transition", "break") and p.tab.request not in [r for _, r in seen]:
            seen.append((p.page_id, p.tab.request))
            click(p, v, "continue")
        time.sleep(0.002)
    # before each episode after the first: the last one's feedback; before the new block's
    # first episode its intro (no break on top of it); a break after every 2 episodes of a block
    assert [s for s, _ in seen] == ["feedback", "transition", "feedback", "feedback", "break", "feedback"]
    assert "Practice is over." in v.bodies[v.pages.index("transition")]


def test_the_space_bar_starts_a_realtime_episode_and_any_task_key_does_too():
    clock = FakeClock()
    c = Controls(keys={"arrowleft": 1, "arrowright": 2}, legend={}, realtime=True, rate_hz=15, idle_action=0)
    p = BrowserParticipant("r", controls=c, screen=lambda s: np.zeros((4, 4, 3), np.uint8), clock=clock)
    v = RecordingView()
    p.attach(v)
    p.reset(task=None)
    assert "space" in p.tab.capture  # the task page captures the space bar
    box = []
    th = threading.Thread(target=lambda: box.append(p.act("o")))
    th.start()
    until(lambda: p.tab.banner == "Press the space bar to start")
    clock.advance(1.0)
    key(p, v, "space", v.frames[-1], received=clock.monotonic())
    th.join(5)
    assert box == [0] and p.tab.banner is None  # started; the space bar itself is no action
    assert p.timings[0].paused_s == 0.0  # waiting to start is not a pause
    assert v.keys and "space" in v.keys  # the browser is told to capture it on the task page


def test_step_timing_and_the_reconnect_grace_run_on_an_injected_clock():
    clock = FakeClock()
    p, v = _gridnav_like(clock=clock, reconnect_grace_s=30.0)
    p.reset(task=None)
    box = []
    th = threading.Thread(target=lambda: box.append(p.act("o")))
    th.start()
    until(lambda: v.frames)
    clock.advance(2.5)  # the participant looks at the frame for 2.5 s
    key(p, v, "d", v.frames[-1])
    th.join(5)
    t = p.timings[0]
    assert box == [1] and t.wait_ms == 2500.0 and t.action_at - t.frame_sent == 2.5

    def act():
        try:
            box.append(p.act("o"))
        except ParticipantDisconnected as exc:
            box.append(exc)

    th = threading.Thread(target=act)
    th.start()
    until(lambda: len(v.frames) == 2)
    p.detach(v)
    clock.advance(29.0)
    time.sleep(0.3)
    assert len(box) == 1  # within the grace: still waiting
    clock.advance(2.0)
    th.join(5)
    assert isinstance(box[-1], ParticipantDisconnected)


def test_pause_and_abort_take_one_path_to_the_session_control():
    p, v = _gridnav_like()
    got = []
    p.tab.on_control = got.append  # StudyApp: the session runner's SessionControl
    p.tab.control("pause")
    p.tab.control("resume")
    p.tab.control("abort")
    assert got == ["pause", "resume", "abort"] and p.aborted and v.pages[-1] == "aborted"


# -- the study app ---------------------------------------------------------------------------
def test_a_waiting_participant_sees_the_refit_and_the_operator_sees_who_joins(tmp_path, capsys):
    from study_app.serving.app import StudyApp, log

    app = StudyApp(ROOT / "tests" / "data" / "gridnav_small.yaml", tmp_path / "s.sqlite", port=0)
    try:
        p = BrowserParticipant("W1", min_dwell_s=0.0)
        v = RecordingView()
        p.attach(v)
        app.server._participants["W1"] = p
        p.tab.show("saved", lambda: "saved")
        app.fits.on_event({"state": "started", "pid": "W1", "episodes": 4})
        assert v.pages[-1] == "busy" and "ase-spinner" in v.bodies[-1] and "less than a minute" in v.bodies[-1]
        app.fits.on_event({"state": "progress", "pid": "W1", "fraction": 0.5, "stage": "fitting"})
        assert "50% done" in v.bodies[-1] and "width:50%" in v.bodies[-1]
        log("participant W1 joined")
        assert re.search(r"^\d\d:\d\d:\d\d participant W1 joined$", capsys.readouterr().err, re.M)
    finally:
        app.close()


def test_links_are_printed_only_once_the_domain_is_prepared(tmp_path, monkeypatch, capsys):
    from domains.gridnav.plugin import GridNavPlugin
    from study_app.serving.app import StudyApp, wait_prepared

    release = threading.Event()

    def prepare(self, options, progress):
        progress(0.5, "training the encoder")
        release.wait(10)

    monkeypatch.setattr(GridNavPlugin, "prepare", prepare)
    app = StudyApp(ROOT / "tests" / "data" / "gridnav_small.yaml", tmp_path / "s.sqlite", port=0)
    try:
        waiter = threading.Thread(target=wait_prepared, args=(app, 0.05))
        waiter.start()
        waiter.join(0.5)
        assert waiter.is_alive()  # still preparing: no links yet
        release.set()
        waiter.join(5)
        assert not waiter.is_alive()
        err = capsys.readouterr().err
        assert "preparing gridnav: training the encoder (50%" in err and "before admitting participants" in err
    finally:
        app.close()


def test_feedback_says_how_the_episode_went():
    from study_app.participation.feedback import episode_feedback

    assert episode_feedback({"question": None}, {"landed": True, "touchdown": True}) == "You landed safely."
    assert episode_feedback({"question": None}, {"crashed": True, "touchdown": True}) == "The lander crashed."
    assert episode_feedback({}, {"label": 7, "correct": 1.0}) == "It was a 7. Your last answer was right."
    row = {"question": '["row 1", "row 2"]', "answer": "1", "task": "5", "answer_task": "5"}
    assert episode_feedback(row, {}).startswith("Right")
    assert episode_feedback({}, {}) is None


# -- set-up and CI -------------------------------------------------------------------------
def test_setup_installs_only_when_pyproject_changed(tmp_path):
    import shutil
    import subprocess

    (tmp_path / "scripts").mkdir()
    shutil.copy(ROOT / "scripts" / "setup.sh", tmp_path / "scripts" / "setup.sh")
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "x"\n')
    (tmp_path / "requirements").mkdir()
    (tmp_path / "requirements" / "dev.lock").write_text("x==1\n")
    bin_ = tmp_path / ".venv" / "bin"
    bin_.mkdir(parents=True)
    (bin_ / "python").write_text('#!/bin/sh\necho "$@" >> "$(dirname "$0")/calls"\n')
    (bin_ / "python").chmod(0o755)

    def setup():
        r = subprocess.run(["bash", "scripts/setup.sh"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        calls = (bin_ / "calls").read_text() if (bin_ / "calls").exists() else ""
        (bin_ / "calls").unlink(missing_ok=True)
        return calls, r.stderr

    calls, err = setup()
    assert "pip install" in calls and "setup: installing" in err and "setup: done" in err
    assert "install --progress-bar off -r requirements/dev.lock" in calls and "--no-deps --no-build-isolation -e ." in calls
    assert setup() == ("", "")  # unchanged: no pip, nothing printed
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "x"\nversion = "2"\n')
    assert "pip install" in setup()[0]
    assert setup() == ("", "")
    (tmp_path / "requirements" / "dev.lock").write_text("x==2\n")  # a new lock installs too
    assert "-r requirements/dev.lock" in setup()[0]


@pytest.mark.parametrize("required", [False, True])
def test_a_missing_browser_fails_in_ci_instead_of_skipping(required, tmp_path):
    import os
    import subprocess
    import sys

    env = {**os.environ, "ASE_CHROMIUM": str(tmp_path / "no-chromium")}
    env.pop("ASE_STUDY_REQUIRE_BROWSER", None)
    if required:
        env["ASE_STUDY_REQUIRE_BROWSER"] = "1"
    r = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/browser/test_reconnect.py"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    if required:
        assert r.returncode == 1 and "may not be skipped" in r.stdout
    else:
        assert r.returncode == 0 and "skipped" in r.stdout
