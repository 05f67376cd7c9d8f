"""A raw viser websocket client for tests, no browser: connects as viser's client does
(subprotocol ``viser-v<version>``, a first camera message, after which the server builds the
tab's view), finds the tab's hidden channel input and sends values into it, as many and as
fast as a test asks (a flood, a backlog), or a page's events (``hello``, keys, clicks)."""

from __future__ import annotations

import asyncio
import json

import msgspec
import viser
import websockets
import zstandard

CAMERA = {
    "type": "ViewerCameraMessage",
    "wxyz": [1.0, 0.0, 0.0, 0.0],
    "position": [0.0, 0.0, 3.0],
    "fov": 1.0,
    "near": 0.01,
    "far": 100.0,
    "image_height": 760,
    "image_width": 1000,
    "look_at": [0.0, 0.0, 0.0],
    "up_direction": [0.0, 1.0, 0.0],
}


def messages(raw: bytes) -> list[dict]:
    """The messages of one server -> client window (zstd-compressed msgpack after two lengths)."""
    size, compressed = int.from_bytes(raw[:8], "little"), int.from_bytes(raw[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(raw[16 : 16 + compressed], max_output_size=size)
    return list(msgspec.msgpack.decode(inner).get("messages", ()))


def update(uuid: str, value: str) -> bytes:
    return msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})


async def connect(port: int, query: str = "", timeout: float = 20.0):
    """(websocket, channel input uuid, nonce) of a new tab; ``query`` identifies it (``?pid=P1``),
    as the page's own websocket does (`study_app.web.gate` refuses a handshake without one)."""
    ws = await websockets.connect(
        f"ws://127.0.0.1:{port}/{query}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None, open_timeout=timeout
    )
    await ws.send(msgspec.msgpack.encode(CAMERA))
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while loop.time() < end:
        raw = await asyncio.wait_for(ws.recv(), end - loop.time())
        for m in messages(raw) if isinstance(raw, bytes) else ():
            value = m.get("value")
            if m.get("type") == "GuiTextMessage" and isinstance(value, str) and value.startswith("ase-chan:"):
                return ws, m["uuid"], value.split(":")[1]
    raise TimeoutError("no channel input from the server")


def channel_value(nonce: str, events: list[dict]) -> str:
    return f"ase-chan:{nonce}:" + json.dumps(events)


async def flood(ws, uuid: str, nonce: str, n: int, size: int, hello: str | None = None) -> int:
    """On a tab from `connect`: (with ``hello``, a link's query) say hello, then send ``n``
    channel values of about ``size`` bytes each as fast as the socket takes them; the bytes
    sent. The connection stays open (a backlog, not a tab that left)."""
    sent, seq = 0, 1
    if hello is not None:
        await ws.send(update(uuid, channel_value(nonce, [{"s": seq, "e": "hello", "q": hello}])))
    pad = "x" * size
    try:
        for i in range(n):
            seq += 1
            msg = update(uuid, channel_value(nonce, [{"s": seq, "e": "hb", "f": i, "pad": pad}]))
            await ws.send(msg)
            sent += len(msg)
    except websockets.ConnectionClosed:
        pass
    return sent


class Player:
    """A participant's tab without a browser: says hello with ``query``, clicks every
    page's button, presses the space bar on a real-time task while no frames come (its
    start) and otherwise holds nothing; ``page`` is the page shown, ``frames`` the frame
    ids received, in order."""

    def __init__(self, port: int, query: str):
        self.port, self.query = port, query
        self.page: str | None = None
        self.frames: list[int] = []
        self.ws = None
        self._seq = 0

    async def _send(self, uuid: str, nonce: str, event: dict) -> None:
        self._seq += 1
        await self.ws.send(update(uuid, channel_value(nonce, [{"s": self._seq, **event}])))

    async def run(self, until: asyncio.Event) -> None:
        import html
        import re

        self.ws, uuid, nonce = await connect(self.port, self.query)
        await self._send(uuid, nonce, {"e": "hello", "q": self.query, "w": 1000, "h": 760, "vis": True, "foc": True})
        button, loop = None, asyncio.get_running_loop()
        space_at = last_frame = 0.0
        while not until.is_set():
            now = loop.time()
            if button is not None and now >= button[1]:  # a page's button, once it is enabled (its dwell)
                await self._send(uuid, nonce, {"e": "ui", "r": button[0], "a": "continue"})
                button = (button[0], now + 1.0)  # again if the page stays
            if self.page == "task" and now - max(last_frame, space_at) > 0.5:  # waiting for the start (or again)
                await self._send(uuid, nonce, {"k": "space", "d": 1, "f": self.frames[-1] if self.frames else -1, "t": 0})
                await self._send(uuid, nonce, {"k": "space", "d": 0, "f": self.frames[-1] if self.frames else -1, "t": 50})
                space_at = now
            try:
                raw = await asyncio.wait_for(self.ws.recv(), 0.1)
            except TimeoutError:
                continue
            except websockets.ConnectionClosed:
                return
            for m in messages(raw) if isinstance(raw, bytes) else ():
                content = (m.get("updates") or {}).get("content") if m.get("type") == "GuiUpdateMessage" else None
                if not isinstance(content, str):
                    continue
                frame = re.search(r"__ase\.frame\(this,(\d+),", html.unescape(content))
                if frame:
                    self.frames.append(int(frame.group(1)))
                    last_frame = loop.time()
                    continue
                page = re.search(r'data-ase-page="([^"]*)"', content)
                if not page:
                    continue
                self.page = page.group(1)
                rid = re.search(r'"r": "([A-Za-z0-9_]+)"', html.unescape(content))
                button = (rid.group(1), loop.time() + 0.6) if self.page != "task" and rid else None
