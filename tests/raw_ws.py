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

import msgspec
import viser
import websockets.sync.client
import zstandard
from viser import _messages

SUBPROTOCOL = f"viser-v{viser.__version__}"
PREFIX = "ase-chan:"
STOP = threading.Event()  # set by SIGTERM: stop and report


def ws_url(url: str, pid: str = "ATTACK1") -> str:
    """``http://host:port/`` as the websocket address a tab with ``?pid=`` opens."""
    base = url.split("?", 1)[0].replace("http://", "ws://", 1).replace("https://", "wss://", 1)
    return f"{base}?pid={pid}"


def decode(frame: bytes) -> list[dict]:
    """The messages of one server frame (16-byte header, zstd msgpack, binary buffers)."""
    size = int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + size])
    return list(msgspec.msgpack.decode(inner)["messages"])


def encode(message) -> bytes:
    """One message as the browser sends it (msgpack of its fields and ``type``)."""
    return msgspec.msgpack.encode(message.as_serializable_dict())


def camera() -> bytes:
    message = _messages.ViewerCameraMessage(
        wxyz=(1.0, 0.0, 0.0, 0.0),
        position=(0.0, 0.0, 3.0),
        fov=1.0,
        near=0.01,
        far=100.0,
        image_height=760,
        image_width=1000,
        look_at=(0.0, 0.0, 0.0),
        up_direction=(0.0, 0.0, 1.0),
    )
    return encode(message)


def update(uuid: str, value: str) -> bytes:
    return encode(_messages.GuiUpdateMessage(uuid=uuid, updates={"value": value}))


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
