"""Per-connection limits (`study_app.web.inbound`) and a channel that cannot be made to raise
(`study_app.web.keys`): budgets, malformed messages, oversized ones, with raw websocket clients."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import msgspec
import pytest
import raw_ws
import websockets
from viser import _messages

from study_app.bot import wire
from study_app.web import keys
from study_app.web.inbound import Inbound, Limits

HERE = Path(__file__).resolve().parent


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def _meter(inbound):
    class Conn:
        remote_address = ("10.0.0.1", 5555)

        class request:
            path = "/?pid=ATTACK1"

        async def recv(self):  # replaced by the guard
            raise AssertionError

    c = Conn()
    inbound.guard(c)
    return c, next(iter(inbound._live.values()))


HB = raw_ws.update("u", keys.PREFIX + 'n:[{"s":1,"e":"hb"}]')


def test_a_token_bucket_drops_what_is_over_budget_and_a_burst_is_not_a_flood():
    clock, lines = Clock(), []
    inbound = Inbound(Limits(rate=10, burst=20, flood_s=1.0), clock=clock, log=lines.append)
    _, m = _meter(inbound)
    assert [inbound._admit(m, HB) for _ in range(25)].count(True) == 20  # the burst, then dropped
    assert m.dropped == 5 and m.flood_since == clock.t
    clock.t += 1.5  # it went quiet: the bucket refills past half, the flood clock is reset
    assert inbound._admit(m, HB) and m.flood_since is None
    clock.t += 0.5  # a steady 10/s is within budget for ever
    for _ in range(100):
        clock.t += 0.1
        assert inbound._admit(m, HB)
    assert inbound.figures()["dropped"] == 5 and not lines


def test_malformed_messages_are_dropped_counted_and_logged_once():
    lines = []
    inbound = Inbound(log=lines.append)
    _, m = _meter(inbound)
    deep = b"\x91" * 5000 + b"\xc0"  # msgpack: a list in a list ... 5000 deep
    bad = [
        b"\xff\x00garbage",
        "a text frame",
        deep,
        msgspec.msgpack.encode({"type": "NoSuchMessage"}),
        msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": 3}),  # a missing field
        wire.encode(_messages.ShareUrlRequest().as_serializable_dict()),  # viser would call its share server
        wire.encode(_messages.GuiUpdateMessage(uuid="u", updates={"bogus": 1}).as_serializable_dict()),  # an assert in viser's task
        wire.encode(_messages.GuiUpdateMessage(uuid="u", updates={"value": [[1]]}).as_serializable_dict()),
    ]
    assert not any(inbound._admit(m, raw) for raw in bad)
    assert inbound._admit(m, HB) and inbound._admit(m, raw_ws.camera())
    assert m.malformed == len(bad) and m.accepted == 2
    assert len(lines) == 1 and "10.0.0.1:5555" in lines[0] and "ATTACK1" in lines[0] and "Traceback" not in lines[0]


def test_the_longest_message_a_participant_sends_is_far_below_the_cap():
    """A full outbox (256 unacknowledged key events, as study.js keeps at most) plus a hello
    carrying a link of the longest length the server reads, in the largest numbers."""
    from study_app.web.links import MAX_QUERY

    events = [
        {
            "e": "hello",
            "s": 10**9 - 1,
            "q": "?" + "x" * MAX_QUERY,
            "w": 3840,
            "h": 2160,
            "touch": False,
            "fine": True,
            "vis": True,
            "foc": True,
        }
    ]
    events += [{"k": "arrowright", "d": 1, "f": 10**9, "s": 10**9 + i, "t": 10**12} for i in range(256)]
    value = f"{keys.PREFIX}{'f' * 16}:{json.dumps(events, separators=(',', ':'))}"
    message = raw_ws.update("8c2d5e1a-0000-4000-8000-000000000000", value)
    assert len(message) < Limits().max_message / 2, len(message)
    assert len(value) < keys.MAX_VALUE and len(keys.parse_value(value, "f" * 16)) == 257


@pytest.mark.parametrize(
    "body, kept",
    [
        ("[" * 100_000, 0),  # RecursionError in json
        ("[" + ",".join(['{"s":1,"e":"hb"}'] * 5000) + "]", 0),  # longer than MAX_VALUE
        ("[" + ",".join(f'{{"s":{i}}}' for i in range(1, 600)) + "]", 0),  # more events than an outbox holds
        ('[{"s":' + "9" * 5000 + "}]", 0),  # an integer Python will not parse
        ('[{"s":true,"k":"a"}, {"s":-1}, {"s":1e3}]', 0),  # not sequence numbers
        ('[{"s":1,"e":"ui","v":[[[[[[1]]]]]]}]', 0),  # nested deeper than an event is
        ("NaN", 0),
        ('{"s":1}', 0),
        ('[{"s":1,"k":"a","t":"soon","f":[1]}, {"s":2,"k":"b","t":1e999,"f":1e999}]', 2),  # bad numbers: defaults
    ],
)
def test_the_channel_never_raises_on_what_a_client_writes(body, kept):
    events = keys.parse_value(f"{keys.PREFIX}n:{body}", "n")
    decoded = [keys.decode_event(e, 0.0) for e in events]
    assert len(decoded) == kept
    assert all(e.browser_ms == 0.0 and e.frame == -1 for e in decoded)


def test_one_tab_runs_one_callback_at_a_time_however_fast_it_sends():
    """viser submits one pool job per update; while one runs, the others return at once (no pool
    thread parks on the channel's lock) and the running one reads the newest value after."""
    inside, most, seen = [0], [0], []
    gate = threading.Event()

    class Handle:
        value = f"{keys.PREFIX}x:[]"

        def on_update(self, cb):
            self.cb = cb

    class Gui:
        def add_text(self, label, initial_value):
            self.handle = Handle()
            return self.handle

    def handler(events):
        inside[0] += 1
        most[0] = max(most[0], inside[0])
        seen.extend(e.data.get("n") for e in events)
        gate.wait(5)
        inside[0] -= 1

    gui = Gui()
    channel = keys.Channel(gui, handler)
    h = gui.handle

    class Ev:
        target = h

    h.value = f'{keys.PREFIX}{channel.nonce}:[{{"s":1,"e":"hb","n":1}}]'
    first = threading.Thread(target=h.cb, args=(Ev(),))
    first.start()
    time.sleep(0.2)
    t0 = time.monotonic()
    for i in range(2, 50):  # a burst while the first is inside the handler
        h.value = f'{keys.PREFIX}{channel.nonce}:[{{"s":{i},"e":"hb","n":{i}}}]'
        h.cb(Ev())  # returns at once: the running callback will read the newest value
    assert time.monotonic() - t0 < 0.5
    gate.set()
    first.join(5)
    assert most[0] == 1 and seen == [1, 49]


# -- with raw websocket clients against a real server ------------------------------------------
@pytest.fixture
def study_server():
    from study_app.serving.server import StudyServer

    s = StudyServer("127.0.0.1", 0)
    yield s
    s.stop()


def test_a_flooding_connection_is_closed_and_logged_once(study_server, capfd):
    result = raw_ws.flood(study_server.url, 2.5, reconnect=False)
    assert result["closed_by_server"] == 1 and result["sent"] > 1000, result
    err = capfd.readouterr().err
    assert err.count("closed the connection from") == 1 and "Traceback" not in err, err
    f = study_server.inbound.figures()
    # what reached viser: the budget (a burst, then its rate for about a second); what was read
    # at all: that and what websockets had already parsed (one socket read); the rest waited in
    # the attacker's own socket until it was closed
    lim = study_server.inbound.limits
    assert f["closed_flooding"] == 1 and f["dropped"] >= 1
    assert f["accepted"] <= lim.burst + lim.rate * 2.5, f
    assert f["accepted"] + f["dropped"] < result["sent"] / 2, (f, result)
    # the server still serves a new tab
    ws, uuid, nonce = raw_ws.connect(study_server.url, pid="P01")
    ws.close()


def test_malformed_messages_keep_the_connection_and_log_one_line(study_server, capfd):
    ws, uuid, nonce = raw_ws.connect(study_server.url)
    for i in range(50):
        ws.send(b"\xc1" * (i + 1))
        ws.send(b"\x91" * 3000)
    ws.send(raw_ws.update(uuid, f'{keys.PREFIX}{nonce}:[{{"s":1,"e":"hb"}}]'))
    ws.ping().wait(10)  # still open
    ws.close()
    time.sleep(0.3)
    err = capfd.readouterr().err
    assert err.count("malformed") == 1 and "Traceback" not in err, err
    assert study_server.inbound.figures()["malformed"] == 100


def _rss_kib(pid: int) -> dict[str, int]:
    lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    return {k: int(v.split()[0]) for k, v in (ln.split(":", 1) for ln in lines) if k in ("VmRSS", "VmHWM")}


SERVER = """
import sys
from study_app.serving.server import StudyServer
s = StudyServer("127.0.0.1", 0)
print(s.url, flush=True)
sys.stdin.read()
s.stop()
"""


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the server's memory from /proc")
def test_oversized_messages_are_refused_before_they_are_read(tmp_path):
    """20 messages of 40 MB from raw clients: each connection is closed (1009) at its frame's
    header, and the server's peak memory grows by far less than one such message."""
    proc = subprocess.Popen([sys.executable, "-c", SERVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=HERE.parent)
    try:
        url = proc.stdout.readline().strip()
        ws, *_ = raw_ws.connect(url)  # the server has served a tab: its memory as it runs
        ws.close()
        before = _rss_kib(proc.pid)
        payload = raw_ws.update("u", "x" * 40_000_000)
        codes = []
        for _ in range(20):
            ws, uuid, nonce = raw_ws.connect(url)
            try:
                ws.send(payload)
                ws.recv(timeout=10)
            except websockets.exceptions.ConnectionClosed as exc:
                codes.append(exc.rcvd.code if exc.rcvd else None)
            except OSError:  # the server closed while the client still wrote
                codes.append(None)
            finally:
                ws.close()
        after = _rss_kib(proc.pid)
        assert codes.count(1009) >= 18, codes  # a broken pipe may hide the code of one or two
        grew_mib = (after["VmHWM"] - before["VmHWM"]) / 1024
        print(f"server peak RSS {before['VmHWM'] / 1024:.0f} -> {after['VmHWM'] / 1024:.0f} MiB after 20 x 40 MB")
        assert grew_mib < 20, (before, after)
    finally:
        proc.stdin.close()
        proc.wait(10)
        if proc.poll() is None:
            proc.kill()


def test_study_server_door_has_the_limits(study_server):
    door = study_server._door()
    assert door.max_message == Limits().max_message < 50 * 1024 * 1024
    assert door.guard == study_server.inbound.guard and door.closed == study_server.inbound.closed


def test_a_participant_whose_connection_was_limited_has_a_note_for_the_experimenter(study_server):
    ws, uuid, nonce = raw_ws.connect(study_server.url, pid="P07")
    ws.send(raw_ws.update(uuid, f'{keys.PREFIX}{nonce}:[{{"s":1,"e":"hello","q":"?pid=P07"}}]'))
    study_server.wait_for_participant("P07", timeout=20)
    ws.send(b"\xc1")  # one malformed message
    ws.close()
    deadline = time.monotonic() + 10
    while "was limited" not in (study_server.registry.get("P07").note or ""):
        assert time.monotonic() < deadline, study_server.registry.get("P07")
        time.sleep(0.05)
    assert "1 malformed" in study_server.registry.get("P07").note
