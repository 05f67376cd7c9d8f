"""viser's websocket, spoken from the client's side (viser 1.1.1 is pinned; see
``viser/infra/_infra.py``).

- The handshake names the subprotocol ``viser-v<viser version>``; any other is closed.
- Server -> client: one binary message per window of messages: two little-endian uint64
  (the msgpack's size, the zstd-compressed size), the zstd-compressed msgpack of
  ``{"messages": [...], "timestampSec", "binaryBufferLengths"}``, then raw binary buffers
  (numpy arrays, never used by our pages: they are left unread).
- Client -> server: each message is plain msgpack of its fields plus ``"type"`` (the class
  name); ``Message.deserialize`` reads it.
- viser registers a tab (and our server gives it its channel and pages) only after its
  first ``ViewerCameraMessage``, which a browser sends as soon as its canvas exists.
"""

from __future__ import annotations

from typing import NamedTuple
from urllib.parse import parse_qsl, urlencode, urlsplit, urlunsplit

import msgspec
import viser
import zstandard

from study_app.web.links import KEPT_PARAMS

SUBPROTOCOL = f"viser-v{viser.__version__}"

_zstd = zstandard.ZstdDecompressor()


def kept_query(query: str) -> str:
    """The query a browser keeps of a link (``static/url_guard.js``: our parameters only)."""
    pairs = [(k, v) for k, v in parse_qsl(query, keep_blank_values=True) if k in KEPT_PARAMS]
    return urlencode(pairs)


class Target(NamedTuple):
    """Where a link's page connects: the websocket URL (the link's path and kept query), the
    page's ``location.search`` (what hello sends) and its ``Origin`` (what the browser sends)."""

    url: str
    search: str
    origin: str


def websocket_url(link: str) -> Target:
    """The `Target` of an http(s) participant link; ValueError naming LINK for anything else."""
    expected = f"LINK: expected an http(s) link such as http://HOST:PORT/?pid=P01, got {link!r}"
    if not isinstance(link, str) or any(c.isspace() for c in link):
        raise ValueError(expected)
    parts = urlsplit(link)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise ValueError(expected)
    try:
        parts.port  # noqa: B018 (raises on a port that is not a number)
    except ValueError:
        raise ValueError(f"LINK: the port of {link!r} is not a number 0-65535") from None
    query = kept_query(parts.query)
    if "token" in dict(parse_qsl(query)):
        raise ValueError("LINK: this is the experimenter's link (?token=...); the bot takes a participant's link")
    scheme = "wss" if parts.scheme == "https" else "ws"
    url = urlunsplit((scheme, parts.netloc, parts.path or "/", query, ""))
    return Target(url, "?" + query if query else "", f"{parts.scheme}://{parts.netloc}")


def decode_batch(raw: bytes) -> list[dict]:
    """The messages of one server -> client websocket message (dicts with ``type``);
    ValueError for bytes that are not one."""
    if not isinstance(raw, bytes | bytearray) or len(raw) < 16:
        return []
    size = int.from_bytes(raw[:8], "little")
    compressed = int.from_bytes(raw[8:16], "little")
    try:
        inner = _zstd.decompress(bytes(raw[16 : 16 + compressed]), max_output_size=size)
        batch = msgspec.msgpack.decode(inner)
    except (zstandard.ZstdError, msgspec.DecodeError) as exc:
        raise ValueError(f"not a viser message: {exc}") from None
    messages = batch.get("messages", []) if isinstance(batch, dict) else []
    return [m for m in messages if isinstance(m, dict)]


def encode(message: dict) -> bytes:
    """One client -> server message (``message`` has its ``type`` and fields)."""
    return msgspec.msgpack.encode(message)


def camera_message(width: int, height: int) -> bytes:
    """The first message a browser's viewer sends (viser's default camera pose)."""
    return encode(
        {
            "type": "ViewerCameraMessage",
            "wxyz": [1.0, 0.0, 0.0, 0.0],
            "position": [3.0, 3.0, 3.0],
            "fov": 1.3,
            "near": 0.01,
            "far": 1000.0,
            "image_height": int(height),
            "image_width": int(width),
            "look_at": [0.0, 0.0, 0.0],
            "up_direction": [0.0, 0.0, 1.0],
        }
    )


def gui_value(uuid: str, value: str) -> bytes:
    """A text input's new value, as viser's client sends it on every change."""
    return encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
