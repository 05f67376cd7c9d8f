"""The browser path without a browser (moved out of tests/browser: it needs none): channel
decoding, held keys, registry, participant logic."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from recording_view import RecordingView

from domains.base import Controls
from study_app.participation.participant import BrowserParticipant, ParticipantAborted, ParticipantDisconnected, _question_parts
from study_app.participation.status import StatusRegistry
from study_app.web.keys import PREFIX, BrowserEvent, Channel, HeldKeys, KeyEvent, capture_keys, keymap_of, normalize_key


class _Handle:
    def __init__(self, value):
        self.value = value

    def on_update(self, cb):
        self.cb = cb


class _Gui:
    def add_text(self, label, initial_value):
        self.handle = _Handle(initial_value)
        return self.handle


def _value(nonce, events):
    return f"{PREFIX}{nonce}:" + json.dumps(events)


def test_channel_keeps_order_drops_duplicates_and_ignores_junk():
    got = []
    ch = Channel(_Gui(), got.extend)
    n = ch.nonce
    e1 = {"s": 1, "e": "hello", "q": "?pid=x"}
    e2 = {"s": 2, "k": "w", "d": 1, "f": 3, "t": 10}
    e3 = {"s": 3, "k": "w", "d": 0, "f": 4, "t": 90}
    ch.feed(_value(n, [e1, e2]))
    ch.feed(_value(n, [e1]))  # an older value arriving late (viser's pool runs callbacks out of order)
    ch.feed(_value(n, [e3, e2, e1]))  # cumulative value, unsorted
    ch.feed(_value("othernonce", [{"s": 9, "e": "ui"}]))  # another connection's value
    ch.feed("garbage")
    ch.feed(f"{PREFIX}{n}:[not json")
    kinds = [(type(e).__name__, getattr(e, "kind", None) or (e.key, e.down)) for e in got]
    assert kinds == [("BrowserEvent", "hello"), ("KeyEvent", ("w", True)), ("KeyEvent", ("w", False))]
    assert got[1].frame == 3 and ch.last_seq == 3


def test_held_keys_ignore_repeats_and_prefer_the_latest_or_a_combo():
    h = HeldKeys()
    keymap = {"a": "L", "d": "R", "w": "T", "w+a": "TL"}
    assert h.action(keymap, "idle") == "idle"
    assert h.press("a", 1) and not h.press("a", 2)  # auto-repeat changes nothing
    assert h.action(keymap, "idle") == "L"
    h.press("d", 3)
    assert h.action(keymap, "idle") == "R"  # most recent wins
    h.release("d")
    assert h.action(keymap, "idle") == "L"
    h.press("w", 4)
    assert h.action(keymap, "idle") == "TL"  # combo beats single keys
    assert not h.release("x")
    assert h.release_all() and h.keys == () and h.action(keymap, "idle") == "idle"


def test_key_names_are_normalised_like_the_browser_sends_them():
    assert normalize_key("W") == "w" and normalize_key(" ") == "space" and normalize_key("Left") == "arrowleft"
    c = Controls(keys={"ArrowUp": 1, "W+A": 2, " ": 3}, legend={})
    km = keymap_of(c)
    assert km == {"arrowup": 1, "w+a": 2, "space": 3}
    assert capture_keys(km) == ["arrowup", "w", "a", "space"]


def test_registry_is_thread_safe_and_notifies():
    reg = StatusRegistry()
    v0 = reg.version
    threads = [threading.Thread(target=lambda i=i: [reg.update(f"p{i}", step=str(s)) for s in range(50)]) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [s.pid for s in reg.snapshot()] == [f"p{i}" for i in range(8)]
    assert all(s.step == "49" for s in reg.snapshot())
    assert reg.wait_for_change(v0, timeout=0.1) > v0
    with pytest.raises(TypeError):
        reg.update("p0", nonsense=1)
    seen = []
    reg.on_command(lambda pid, c: seen.append((pid, c)))
    reg.command("p1", "pause")
    with pytest.raises(ValueError):
        reg.command("p1", "explode")
    reg.set_training(1.7, "fit")
    reg.add_params(2, {"theta": 0.3})
    assert seen == [("p1", "pause")] and reg.training.fraction == 1.0 and reg.param_history[0].params == {"theta": 0.3}


def test_task_question_forms():
    assert _question_parts({"prompt": "Goal?", "options": [1, 2]})[2] == [(1, "1"), (2, "2")]
    assert _question_parts({"text": "Goal?", "options": {5: "five", 6: "six"}})[2] == [(5, "five"), (6, "six")]
    with pytest.raises(ValueError):
        _question_parts({"prompt": "?", "options": [1]})


# -- the participant against a fake tab -------------------------------------------------------


def _press(p, view, key, frame, down=True):
    p.handle_events(view, [KeyEvent(key, down, frame, 0.0, time.monotonic())])


def _participant(realtime=False, **kw):
    c = Controls(
        keys={"a": 0, "d": 1}, legend={"A": "left", "D": "right"}, realtime=realtime, rate_hz=20 if realtime else None, idle_action=-1
    )
    p = BrowserParticipant("u", controls=c, screen=lambda s: np.zeros((4, 4, 3), np.uint8), **kw)
    v = RecordingView()
    p.attach(v)
    p.reset(task=None)
    return p, v


def _until(cond, timeout=5.0):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout
        time.sleep(0.005)


def test_turn_based_press_on_an_older_frame_is_not_an_action():
    p, v = _participant()
    out = []
    th = threading.Thread(target=lambda: out.append(p.act("obs")))
    th.start()
    _until(lambda: v.frames)
    fid = v.frames[-1]
    _press(p, v, "a", fid - 1)  # pressed while the previous frame was up: ignored
    _press(p, v, "a", fid, down=False)
    _press(p, v, "d", fid)
    th.join(2)
    assert out == [1] and p.timings[0].stale_presses == 1 and p.timings[0].lag_steps == 0


def test_disconnect_raises_at_once_without_grace_and_resumes_within_grace():
    p, v = _participant()
    box = []

    def run():
        try:
            box.append(p.act("o"))
        except ParticipantDisconnected as e:
            box.append(e)

    th = threading.Thread(target=run)
    th.start()
    _until(lambda: v.frames)
    p.detach(v)
    th.join(2)
    assert isinstance(box[0], ParticipantDisconnected) and box[0].during == "act"

    p, v = _participant(reconnect_grace_s=5.0)
    box = []
    th = threading.Thread(target=run)
    th.start()
    _until(lambda: v.frames)
    p.detach(v)
    time.sleep(0.1)
    v2 = RecordingView()
    p.attach(v2)  # same pid back: the waiting call continues on the new tab
    assert v2.frames == [v.frames[-1]] and v2.pages[-1] == "task"
    _press(p, v2, "d", v2.frames[-1])
    th.join(2)
    assert box == [1]


def test_realtime_returns_the_held_action_and_abort_raises():
    p, v = _participant(realtime=True, start_on_key=False)
    assert p.act("o") == -1
    _press(p, v, "a", v.frames[-1])
    assert p.act("o") == 0
    assert p.timings[-1].lag_steps == 1 and p.timings[-1].key_events == 1
    p.handle_events(v, [BrowserEvent("blur", {}, time.monotonic())])
    assert p.act("o") == -1
    p.tab.control("abort")
    with pytest.raises(ParticipantAborted):
        p.act("o")


def test_sessions_hooks_screen_objects_task_questions_and_step_timing():
    from types import SimpleNamespace

    from domains.base import Screen, TaskQuestion

    class Recorder(Screen):
        def __init__(self):
            self.seen, self.acts = [], []

        def frame(self, shown):
            self.seen.append(shown)
            return np.zeros((4, 4, 3), np.uint8)

        def observe_action(self, action):
            self.acts.append(action)

    c = Controls(keys={"a": 0, "d": 1}, legend={}, realtime=True, rate_hz=20, idle_action=-1)
    p = BrowserParticipant("u", start_on_key=False, confirm_task=True)
    v = RecordingView()
    p.attach(v)
    scr = Recorder()
    item = SimpleNamespace(practice=True, block="practice", condition="unassisted")
    p.begin_episode(SimpleNamespace(item=item, number=1, total=7, screen=scr, controls=c, max_steps=10))
    p.reset(task=5)
    assert scr.task == 5 and p.feed.label == "Practice"
    assert p.act("o1") == -1 and p.act("o2") == -1
    assert scr.seen == ["o1", "o2"] and scr.acts == [-1, -1]
    timing = p.step_timing()
    assert {"frame_sent", "action_at", "lag_steps"} <= set(timing) and timing["action_at"] >= timing["frame_sent"]

    q = TaskQuestion(prompt="Which?", options=("left", "right"), values=(10, 20))
    box = []
    th = threading.Thread(target=lambda: box.append(p.answer_task(q)))
    th.start()
    _until(lambda: v.pages and v.pages[-1] == "answer_task")
    rid = p.tab.request
    p.handle_events(v, [BrowserEvent("ui", {"r": rid, "a": "submit", "v": [1]}, time.monotonic() + 1)])
    _until(lambda: v.pages[-1] == "answer_task_confirm")  # a confirm step only where asked for
    rid2 = p.tab.request
    p.handle_events(v, [BrowserEvent("ui", {"r": rid2, "a": "confirm"}, time.monotonic() + 1)])
    th.join(2)
    assert box == [1] and q.task_for(box[0]) == 20  # the index, as sessions expects


def test_registry_takes_runner_status_dicts():
    reg = StatusRegistry()
    reg.on_status({"pid": "p1", "index": 0, "block": "baseline", "episode": 3, "state": "playing"})
    s = reg.get("p1")
    assert (s.block, s.episode, s.state) == ("baseline", 3, "playing")


def test_a_hello_that_arrives_while_the_view_is_built_waits_for_its_layers():
    """The tab says hello as soon as the page layer reaches it, before ``add_html`` has
    returned on the server: the hello's first page must still be drawn (else no session starts)."""
    from study_app.web.view import ClientView

    drawn, errors = [], []

    class Html:
        def __init__(self, content):
            self.content = content

    class Gui(_Gui):
        def add_html(self, content):
            if "data-ase-page" in content and not hasattr(self, "hello"):  # the page layer: the tab answers at once
                self.hello = threading.Thread(target=self.handle.cb, args=(type("Ev", (), {"target": self.handle})(),))
                self.handle.value = _value(self.handle.nonce, [{"s": 1, "e": "hello", "q": "?pid=x"}])
                self.hello.start()
                self.hello.join(0.3)  # the hello is handled (or waits) before add_html returns
            return Html(content)

    def handler(view, events):
        try:
            view.set_page("<p>welcome</p>", page_id="welcome")
            drawn.append(view._page.content)
        except Exception as exc:
            errors.append(exc)

    gui = Gui()
    client = type("Client", (), {"client_id": 1, "gui": gui, "flush": lambda self: None})()
    orig = Channel.__init__

    def channel_init(self, g, h):
        orig(self, g, h)
        g.handle.nonce = self.nonce

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Channel, "__init__", channel_init)
        ClientView(client, "Study", handler)
    gui.hello.join(5)
    assert errors == [] and len(drawn) == 1 and 'data-ase-page="welcome"' in drawn[0]
