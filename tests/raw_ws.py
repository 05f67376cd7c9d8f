"""A raw websocket client of a study server, as an attacker writes one (tests and benchmarks).

It speaks viser's wire format (`viser.infra`: zstd-compressed msgpack bundles from the server,
one msgpack message per frame to it), registers as a tab (a ``ViewerCameraMessage``), finds
its own hidden channel input (`study_app.web.keys`) and then sends what it likes.

Run as a script it floods, so the attacker's CPU is not the server's process (a thread here
would share the server's GIL and slow it whatever the server does):

    python tests/raw_ws.py flood URL SECONDS      # changing channel values at full speed
    python tests/raw_ws.py big URL COUNT MB       # COUNT channel values of MB megabytes each

and prints one JSON line of what it did (``flood`` prints "flooding" first, once it is).
"""

from __future__ import annotations

import json
import signal
import sys
import threading
import time

import websockets.sync.client

from study_app.bot import wire

SUBPROTOCOL = wire.SUBPROTOCOL
PREFIX = "ase-chan:"
STOP = threading.Event()  # set by SIGTERM: stop and report


def ws_url(url: str, pid: str = "ATTACK1") -> str:
    """``http://host:port/`` as the websocket address a tab with ``?pid=`` opens."""
    base = url.split("?", 1)[0].replace("http://", "ws://", 1).replace("https://", "wss://", 1)
    return f"{base}?pid={pid}"


def decode(frame: bytes) -> list[dict]:
    """The messages of one server frame (`study_app.bot.wire`: the bot reads them the same way)."""
    return wire.decode_batch(frame)


def camera() -> bytes:
    return wire.camera_message(1000, 760)


def update(uuid: str, value: str) -> bytes:
    return wire.gui_value(uuid, value)


def connect(url: str, pid: str = "ATTACK1", timeout: float = 20.0):
    """(connection, channel uuid, nonce) of a new tab on the server at ``url``."""
    ws = websockets.sync.client.connect(ws_url(url, pid), subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=timeout)
    ws.send(camera())
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        raw = ws.recv(timeout=max(0.01, deadline - time.monotonic()))
        if not isinstance(raw, bytes):
            continue
        for m in decode(raw):
            value = m.get("value")
            if m.get("type") == "GuiTextMessage" and isinstance(value, str) and value.startswith(PREFIX):
                return ws, m["uuid"], value[len(PREFIX) :].split(":", 1)[0]
    ws.close()
    raise TimeoutError(f"no channel input from {url} within {timeout} s")


def flood(url: str, seconds: float, reconnect: bool = True, announce: bool = False) -> dict:
    """Send changing channel values as fast as possible for ``seconds`` (each a valid heartbeat,
    so a server without limits does all its work for each); a closed connection is reopened.
    ``announce``: print "flooding" once the first connection is open."""
    sent = connections = closed = 0
    end = time.monotonic() + seconds
    while time.monotonic() < end and not STOP.is_set():
        try:
            ws, uuid, nonce = connect(url)
        except Exception:
            time.sleep(0.05)
            continue
        connections += 1
        if connections == 1 and announce:
            print("flooding", flush=True)
        try:
            while time.monotonic() < end and not STOP.is_set():
                sent += 1
                ws.send(update(uuid, f'{PREFIX}{nonce}:[{{"s":{sent},"e":"hb"}}]'))
        except Exception:  # closed by the server
            closed += 1
        finally:
            ws.close()
        if not reconnect:
            break
    return {"sent": sent, "connections": connections, "closed_by_server": closed, "seconds": seconds}


def backlog(url: str, count: int, size: int, pid: str = "F1") -> int:
    """A tab that says hello as ``pid`` and then sends ``count`` channel values of about ``size``
    bytes each as fast as the socket takes them, and stays open (a backlog, not a tab that
    left); the bytes sent before the server closed it, if it did."""
    ws, uuid, nonce = connect(url, pid)
    sent = 0
    ws.send(update(uuid, f'{PREFIX}{nonce}:[{{"s":1,"e":"hello","q":"?pid={pid}"}}]'))
    pad = "x" * size
    try:
        for i in range(count):
            message = update(uuid, f'{PREFIX}{nonce}:[{{"s":{i + 2},"e":"hb","f":{i},"pad":"{pad}"}}]')
            ws.send(message)
            sent += len(message)
    except websockets.exceptions.ConnectionClosed:
        pass
    return sent


def big(url: str, count: int, megabytes: float) -> dict:
    """Send ``count`` channel values of ``megabytes`` each (a JSON list of heartbeats, which a
    server without limits parses whole), one connection each when the server closes it."""
    item = '{"s":1,"e":"hb"},'
    n = int(megabytes * 1e6) // len(item)
    sent = refused = 0
    body = "[" + item * n + '{"s":1,"e":"hb"}]'
    for _ in range(count):
        if STOP.is_set():
            break
        try:
            ws, uuid, nonce = connect(url)
        except Exception:
            continue
        try:
            ws.send(update(uuid, f"{PREFIX}{nonce}:{body}"))
            sent += 1
            time.sleep(0.2)
            ws.ping().wait(30)  # the server read it (or closed: refused below)
        except Exception:
            refused += 1
        finally:
            ws.close()
    return {"count": count, "megabytes": megabytes, "sent": sent, "refused": refused}


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: STOP.set())
    what, url, *rest = sys.argv[1:]
    if what == "flood":
        print(json.dumps(flood(url, float(rest[0]), announce=True)), flush=True)
    elif what == "big":
        print(json.dumps(big(url, int(rest[0]), float(rest[1]))), flush=True)
    else:
        raise SystemExit(f"raw_ws.py: unknown command {what!r} (flood or big)")
