"""The scripted participant (`study_app.bot`, ``ase-study bot``) against a real server in this
process: what it reports must be what the store holds."""

from __future__ import annotations

import json
import re
import socket
from pathlib import Path

import pytest

from study_app.bot import Bot, run_bots
from study_app.bot.screen import read_layer
from study_app.bot.wire import decode_batch, websocket_url
from study_app.cli import main
from study_app.web import pages
from study_app.web.keys import frame_html, probe_html

DATA = Path(__file__).resolve().parent / "data"
GRIDNAV = DATA / "gridnav_bot.yaml"  # consent, screening, 2 turn-based episodes of 25 steps, a questionnaire
LANDER = DATA / "lander_bot.yaml"  # 2 real-time episodes of 45 steps at 15 steps/s


@pytest.fixture
def app(tmp_path):
    from study_app.serving.app import StudyApp

    apps = []

    def make(protocol: Path):
        a = StudyApp(protocol, tmp_path / f"{protocol.stem}.sqlite", port=0, participant_options={"min_dwell_s": 0.0})
        apps.append(a)
        return a

    yield make
    for a in apps:
        a.close()


def _stored(app, pid: str) -> tuple[list[dict], list[list[dict]]]:
    row = app.store.read.participant(app.study.study_id, pid)
    episodes = app.store.read.episodes(row["id"])
    return episodes, [app.store.read.steps(e["id"]) for e in episodes]


# -- reading our pages ------------------------------------------------------------------------
def test_pages_and_frames_are_read_as_the_browser_reads_them():
    consent = read_layer(
        pages.page("abc", 3, pages.consent_body("consent1", "Consent", "Agree?", "Yes", "No"), page_id="consent", dwell_ms=400)
    )
    assert consent.page_id == "consent" and consent.boot == {"n": "abc", "keys": [], "a": 3, "dwell": 400}
    assert consent.main_button().ui == {"r": "consent1", "a": "agree"}  # agree, not the first button (decline)
    form = read_layer(pages.page("abc", 0, pages.form_body("f2", "Q", "", ["a", "b"], ["1", "2", "3"], [None, None], [], kind="likert")))
    assert form.main_button().form == ("f2", 2)
    frame = read_layer(frame_html("data:image/png;base64,AAAA", 17, 9, 'Step 3 of 25 "quoted" \u00b7 <b>', "say <this>"))
    assert frame.frame == (17, 9) and frame.page_id is None
    assert read_layer(probe_html("data:image/png;base64,AAAA", 4, 2)).probe == (4, 2)
    closing = read_layer(pages.page("abc", 0, pages.closing_body("Thank you", "Done."), page_id="closing"))
    assert closing.terminal and closing.text == "Thank you: Done."
    assert not read_layer(pages.page("abc", 0, pages.message_body("Please wait", "..."), page_id="busy")).terminal
    task = pages.task_body("Step 1 of 25", {"W": "forward"}, "data:image/png;base64,AAAA", banner="Press the space bar to start")
    assert read_layer(pages.page("abc", 0, task, keys=["w"], page_id="task")).banner == "Press the space bar to start"
    assert read_layer(pages.page("abc", 0, pages.task_body("Step 1", {}, "data:,"), page_id="task")).banner is None


def test_the_websocket_url_keeps_the_links_path_and_its_own_query():
    target = websocket_url("http://h:8080/study/?pid=P01&k=abc&utm_source=x")
    assert target == ("ws://h:8080/study/?pid=P01&k=abc", "?pid=P01&k=abc", "http://h:8080")
    assert websocket_url("https://study.example.org/?pid=P01").url == "wss://study.example.org/?pid=P01"
    for bad in ("ftp://h/?pid=1", "h:8080/?pid=1", "http:///?pid=1", "http://h:port/", "http://h/ x", "http://h/?token=secret"):
        with pytest.raises(ValueError, match="LINK"):
            websocket_url(bad)


def test_the_bot_says_hello_with_what_study_js_sends():
    js = (Path(__file__).resolve().parents[1] / "study_app" / "static" / "study.js").read_text()
    call = re.search(r"A\.send\(\{(e: 'hello',.*?)\}\);", js, re.S)
    assert call, "study.js no longer says hello with A.send({e: 'hello', ...})"
    fields = set(re.findall(r"(\w+):", call.group(1)))
    hello = Bot("http://h:1/?pid=P01&k=x").hello()
    assert set(hello) == fields and hello["q"] == "?pid=P01&k=x"


def test_a_viser_message_is_decoded_and_garbage_refused():
    import msgspec
    import zstandard

    inner = msgspec.msgpack.encode(
        {"messages": [{"type": "GuiRemoveMessage", "uuid": "u1"}], "timestampSec": 1.0, "binaryBufferLengths": []}
    )
    packed = zstandard.ZstdCompressor(level=1).compress(inner)
    raw = len(inner).to_bytes(8, "little") + len(packed).to_bytes(8, "little") + packed
    assert decode_batch(raw) == [{"type": "GuiRemoveMessage", "uuid": "u1"}]
    with pytest.raises(ValueError, match="not a viser message"):
        decode_batch(b"\x05" * 8 + b"\x05" * 8 + b"garbage!")


# -- playing sessions -------------------------------------------------------------------------
def test_a_bot_plays_a_turn_based_study_from_consent_to_the_closing_page(app):
    a = app(GRIDNAV)
    bot = Bot(a.server.participant_url("B1"), timeout=30)
    r = bot.run()
    assert r["end"] == "closing", r
    assert r["mode"] == "turn-based" and r["fps"] is None
    seen = iter(r["pages"])  # in this order, with the busy and saved pages between
    order = ("consent", "screening_key", "screening_connection", "instructions", "task", "answer_task", "task", "answer_task")
    for page in (*order, "answer_questionnaire", "answer_questionnaire_confirm", "closing"):
        assert page in seen, r["pages"]

    episodes, steps = _stored(a, "B1")
    assert [e["status"] for e in episodes] == ["finished", "finished"]
    assert r["steps"] == r["frames"] == sum(len(s) for s in steps) == 50
    assert bot.frame_ids == [s["frame"] for ep in steps for s in ep]  # every frame the server drew, each answered once
    assert r["frames_skipped"] == 0
    # each key but an episode's last is answered by the next frame
    assert r["latency_ms"]["n"] == r["steps"] - len(episodes)
    assert 0 < r["latency_ms"]["median"] <= r["latency_ms"]["p99"] <= r["latency_ms"]["max"]
    assert all(e["answer"] == "0" for e in episodes)  # the goal question: the first option
    row = a.store.read.participant(a.study.study_id, "B1")
    answers = a.store.read.query("SELECT answer FROM questionnaire_answers WHERE participant_id = ?", (row["id"],))
    assert [q["answer"] for q in answers] == [1, 1]  # the first point of the scale, for both items
    events = {e["kind"]: e["data"] for e in a.store.read.participant_events(a.study.study_id, "B1")}
    assert "consent" in events
    assert events["screening"]["keyboard"] and events["screening"]["frames_shown"] == events["screening"]["frames_sent"] > 0


def test_a_bot_stops_after_its_steps_once_the_last_is_stored(app):
    a = app(GRIDNAV)
    r = Bot(a.server.participant_url("B2"), steps=7, timeout=30).run()
    assert r["end"] == "steps" and r["steps"] == 7
    _, steps = _stored(a, "B2")
    assert sum(len(s) for s in steps) == 7


def test_a_bot_holds_keys_in_a_real_time_study(app):
    a = app(LANDER)
    bot = Bot(a.server.participant_url("R1"), timeout=30)
    r = bot.run()
    assert r["end"] == "closing" and r["mode"] == "real-time", r
    episodes, steps = _stored(a, "R1")
    assert [e["status"] for e in episodes] == ["finished", "finished"]
    stored = [s["frame"] for ep in steps for s in ep]
    # every stored step's frame was received, or replaced in viser's send buffer by a later one (counted)
    assert r["frames"] == len(bot.frame_ids) and set(bot.frame_ids) <= set(stored)
    assert r["steps"] == r["frames"] + r["frames_skipped"] == len(stored)
    actions = {json.loads(s["action"]) for ep in steps for s in ep}
    assert {0, 1, 2} <= actions  # both thrusters held at some steps, none at others
    # the frame rate the bot received against the rate the server stepped at (both slow down
    # together on a loaded machine), and never above the domain's 15 steps/s clock
    sent = [ep[-1]["frame_sent"] - ep[0]["frame_sent"] for ep in steps]
    server_rate = sum(len(ep) - 1 for ep in steps) / sum(sent)
    assert 0.75 * server_rate < r["fps"] < 1.25 * 15, (r["fps"], server_rate)
    assert r["max_gap_ms"] > 0 and r["latency_ms"]["n"] > 0


def test_a_bot_presses_again_after_the_experimenters_pause_drops_its_key(app):
    """Turn-based, a key pressed during a pause is dropped and the banner says to press again."""
    import threading
    import time

    a = app(GRIDNAV)
    result = {}
    runner = threading.Thread(target=lambda: result.update(Bot(a.server.participant_url("P1"), timeout=30).run()))
    runner.start()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not (a.server.participant("P1") and a.server.participant("P1").page_id == "task"):
        time.sleep(0.05)
    tab = a.server.participant("P1").tab
    time.sleep(0.3)
    tab.control("pause")
    time.sleep(1.0)  # the bot's key on the frame shown now is dropped
    tab.control("resume")
    runner.join(60)
    assert result.get("end") == "closing", result
    _, steps = _stored(a, "P1")
    assert result["steps"] == sum(len(s) for s in steps) == 50
    assert sum(s["paused_s"] or 0 for ep in steps for s in ep) > 0.5  # the pause did hold a step


def test_a_bot_stopped_from_another_thread_reports_what_it_measured(app):
    import threading
    import time

    a = app(LANDER)
    bot = Bot(a.server.participant_url("S1"), timeout=30)
    result = {}
    runner = threading.Thread(target=lambda: result.update(bot.run()))
    runner.start()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and bot.frames < 10:
        time.sleep(0.05)
    bot.stop()
    runner.join(10)
    assert result["end"] == "stopped" and result["mode"] == "real-time" and result["steps"] >= 10
    assert result["fps"] > 0 and "task" in result["pages"]


def test_several_bots_at_once_each_play_their_own_session(app):
    a = app(GRIDNAV)
    nowhere = f"http://127.0.0.1:{_closed_port()}/?pid=M3"
    results = run_bots([a.server.participant_url("M1"), a.server.participant_url("M2"), nowhere], steps=10, timeout=30)
    assert [r["end"] for r in results] == ["steps", "steps", "unreachable"]
    assert "cannot connect" in results[2]["end_text"] and results[2]["steps"] == 0
    for pid in ("M1", "M2"):
        _, steps = _stored(a, pid)
        assert sum(len(s) for s in steps) == 10


# -- the command line -------------------------------------------------------------------------
def test_the_bot_verb_prints_its_measurements_as_json(app, capsys):
    a = app(GRIDNAV)
    assert main(["bot", a.server.participant_url("C1"), "--steps", "3", "--json", "--timeout", "30"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1
    r = json.loads(lines[0])
    assert {"steps", "latency_ms", "fps", "pages"} <= set(r) and r["steps"] == 3
    assert set(r["latency_ms"]) >= {"median", "p99"} and "task" in r["pages"]


def test_a_link_the_server_refuses_ends_the_bot_with_one_line(app, capsys):
    a = app(GRIDNAV)
    link = a.server.participant_url("C2").replace("k=", "k=forged")
    code = _exit_code(["bot", link, "--timeout", "30"])
    out = capsys.readouterr()
    assert len(out.err.splitlines()) == 1 and out.err.startswith("ase-study bot: ") and "not valid" in out.err
    if code == 1:  # the server let the websocket in and drew its "not valid" page
        assert "invalid" in out.out
    else:  # a server that refuses the handshake itself (HTTP 403)
        assert code == 2 and "HTTP 403" in out.err, out


def _exit_code(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse's own refusals
        return int(exc.code)


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["ftp://example.org/?pid=P01"], "LINK: expected an http(s) link"),
        (["http://127.0.0.1:{port}/?pid=P01"], "cannot connect"),
        (["http://127.0.0.1:8080/?pid=P01", "--steps", "0"], "--steps"),
    ],
)
def test_bad_links_and_unreachable_servers_are_one_line_errors(args, words, capsys):
    args = [a.format(port=_closed_port()) for a in args]
    assert _exit_code(["bot", *args]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and words in err and "Traceback" not in err
