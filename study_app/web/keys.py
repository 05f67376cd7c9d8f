"""Keyboard (and every other browser -> server signal) over one hidden viser text input.

Why this module exists
----------------------
viser 1.1.1 gives hotkeys that fire on key *down* only, with the browser's auto-repeat
unfiltered, and no key-up event (``../shared/notes/viser-findings.md``). Real-time domains
need held keys (press starts, release stops, auto-repeat ignored, everything released when
the window loses focus), and the study pages need answers back from plain HTML forms. So we
build a small channel of our own, from two things viser does render:

1. ``static/study.js`` is put into viser's ``index.html`` (`study_app.web.client`) and installs,
   once per page load, capture-phase ``keydown``/``keyup``/``blur``/``visibilitychange``
   listeners on ``window`` (capture on ``window`` runs before viser's camera listeners on
   ``document``; we stop propagation of task keys there, so they move nothing else on the
   page). ``gui.add_html`` sets its content with ``dangerouslySetInnerHTML``: ``<script>``
   never runs there, but inline event handlers do, so each page the server draws carries a
   hidden 1x1 ``<img onload="__ase.boot(cfg)">`` with that page's config.
2. ``gui.add_text`` renders a React-controlled ``<input>``. The JS writes into it with the
   native value setter and dispatches an ``input`` event, React's ``onChange`` sends a
   ``GuiUpdateMessage`` and viser calls our ``on_update`` on the server.

viser throttles those updates (one message per 50 ms, *the latest value wins*, and the
throttle is shared by every input of the panel). So the input never carries one event: it
carries the JSON list of every event the server has not acknowledged yet, each with a
sequence number. Coalescing then loses nothing, and callbacks that viser runs concurrently
and out of order on its thread pool are harmless: the server keeps, under a lock, only events
with a sequence number above the last one it processed. At most one callback per tab runs at a
time (`Channel._pull`: the others return at once), so a tab that sends fast cannot take the
pool that every tab shares; `study_app.web.inbound` limits how fast a connection may send.
The server acknowledges through the next page or frame it sends (``ack``), and the browser
prunes its outbox. The input's value
starts with ``ase-chan:<nonce>:`` so the JS finds it without relying on viser's DOM classes;
a new connection (viser reconnects the same page on its own) gets a new nonce and a fresh
sequence.

Each key event carries the id of the frame on screen when it happened; the participant
turns that into the lag in steps of every action (see ``study_app.participation.participant``).

This reaches below viser's public API (its DOM and React internals), so viser is pinned in
``pyproject.toml`` and ``tests/browser`` exercises every path in Debian Chromium.
"""

from __future__ import annotations

import html
import json
import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

PREFIX = "ase-chan:"

# A 1x1 transparent GIF: the carrier of inline handlers (its onload runs our JS).
GIF_1PX = "data:image/gif;base64,R0lGODlhAQABAIAAAAAAAP///yH5BAEAAAAALAAAAAABAAEAAAIBRAA7"

# viser's camera moves with these (event.code); we swallow them while a task view is up.
CAMERA_CODES = ("KeyW", "KeyA", "KeyS", "KeyD", "KeyQ", "KeyE", "ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", "Space")

_KEY_ALIASES = {
    " ": "space",
    "spacebar": "space",
    "up": "arrowup",
    "down": "arrowdown",
    "left": "arrowleft",
    "right": "arrowright",
    "esc": "escape",
    "return": "enter",
}


def normalize_key(name: str) -> str:
    """The channel's name for a key: ``KeyboardEvent.key`` lower-cased, space as "space".

    Domains may write "W", "w", "ArrowLeft", "left" or " "; all map to what the browser sends.
    """
    if name == " ":
        return "space"
    k = name.strip().lower()
    return _KEY_ALIASES.get(k, k)


def script_constants() -> dict:
    """What ``static/study.js`` is told when it is put into the page (``__CONST__``)."""
    return {"camera": list(CAMERA_CODES), "prefix": PREFIX}


def study_js() -> str:
    """The browser side of the channel (``static/study.js``), ready for a ``<script>``."""
    from study_app.web.assets import static_text

    return static_text("study.js").replace("__CONST__", json.dumps(script_constants()))


def boot_html(
    nonce: str,
    keys: list[str] | tuple[str, ...] = (),
    ack: int = 0,
    *,
    url: str | None = None,
    title: str | None = None,
    dwell_ms: int = 0,
    go: tuple[str, float] | None = None,
) -> str:
    """Hidden ``<img>`` whose onload (re)boots the channel with this page's config
    (``__ase.boot``). ``go``: (URL, seconds) to send the browser on (an http(s) URL from the protocol)."""
    from study_app.web.assets import render

    cfg: dict[str, Any] = {"n": nonce, "keys": [normalize_key(k) for k in keys], "a": int(ack), "dwell": int(dwell_ms)}
    if go and go[0]:
        if not go[0].startswith(("http://", "https://")):
            raise ValueError(f"a redirect must be an http(s) URL, got {go[0]!r}")
        cfg["go"], cfg["goMs"] = go[0], int(max(0.0, float(go[1])) * 1000)
    if url:
        cfg["url"] = url
    if title:
        cfg["title"] = title
    return render("boot.html", gif=GIF_1PX, cfg=cfg)


def frame_html(data_url: str, frame_id: int, ack: int, status: str | None, speech: str | None = None) -> str:
    """Hidden ``<img>`` carrying one frame; its onload swaps it onto ``#ase-screen`` (no flicker)
    and, with ``speech``, says it with the browser's speech synthesis (once per frame id;
    ``window.__ase.spoken`` keeps what was said)."""
    call = f"window.__ase&&__ase.frame(this,{int(frame_id)},{int(ack)},{json.dumps(status)},{json.dumps(speech)})"
    return f'<img src="{data_url}" alt="" style="display:none" onload="{html.escape(call, quote=True)}">'


def probe_html(data_url: str, probe_id: int, ack: int) -> str:
    """Hidden ``<img>`` carrying one screening frame; its onload answers it (``pong``)."""
    call = f"window.__ase&&__ase.probe(this,{int(probe_id)},{int(ack)})"
    return f'<img src="{data_url}" alt="" style="display:none" onload="{html.escape(call, quote=True)}">'


@dataclass(frozen=True)
class KeyEvent:
    """A key went down or up in the browser.

    ``frame``: id of the frame on screen when it happened (-1: none yet). ``browser_ms``: the
    page's ``performance.now()``; ``received``: server ``time.monotonic()``.
    """

    key: str
    down: bool
    frame: int
    browser_ms: float
    received: float


@dataclass(frozen=True)
class BrowserEvent:
    """Anything else: hello, blur, focus, hidden, visible, hb (heartbeat), ui (a click)."""

    kind: str
    data: dict
    received: float


Event = KeyEvent | BrowserEvent


class Channel:
    """The server end of one tab's channel: a hidden text input, decoded into events in order.

    ``handler(events)`` is called with the new events of each update, in sequence order, while
    this channel's lock is held (so one tab's events are never handled concurrently).
    """

    def __init__(self, gui, handler: Callable[[list[Event]], None]):
        self.nonce = secrets.token_hex(8)
        self.last_seq = 0
        self._lock = threading.Lock()
        self._handler = handler
        self._pending = threading.Lock()  # guards the two flags below
        self._busy = self._again = False
        self._handle = gui.add_text("ase", initial_value=f"{PREFIX}{self.nonce}:[]")
        self._handle.on_update(lambda ev: self._pull(ev.target))

    def _pull(self, target) -> None:
        """viser's callback (on its thread pool, one per update): at most one per tab runs.

        An update that arrives while one is being handled only marks that another value is
        there; the running callback then reads the input's newest value (which carries every
        event not yet acknowledged), so a tab that sends fast parks no pool thread on ``_lock``.
        """
        with self._pending:
            if self._busy:
                self._again = True
                return
            self._busy = True
        try:
            while True:
                self.feed(target.value)
                with self._pending:
                    if not self._again:
                        self._busy = False
                        return
                    self._again = False
        except BaseException:
            with self._pending:
                self._busy = self._again = False
            raise

    def feed(self, value: str) -> list[Event]:
        """Decode one value of the input and hand the new events on (also used by unit tests)."""
        now = time.monotonic()
        events = parse_value(value, self.nonce)
        with self._lock:
            fresh = [e for e in events if e["s"] > self.last_seq]
            if not fresh:
                return []
            self.last_seq = fresh[-1]["s"]
            decoded = [decode_event(e, now) for e in fresh]
            self._handler(decoded)
            return decoded


MAX_VALUE = 60_000
"""Characters of an input value we decode at most (the door's cap is 64 KiB a message; a full
outbox of 256 events is about 25 KB)."""
MAX_EVENTS = 512
"""Events in one value at most (the browser's outbox keeps 256)."""
MAX_DEPTH = 4
"""Nesting of one event at most (an event is a flat object; a form's answer is a list in it)."""


def parse_value(value: str, nonce: str) -> list[dict]:
    """Events of an input value, sorted by sequence number; [] for anything malformed (never raises:
    a value longer than `MAX_VALUE`, nested deeper than the recursion limit or `MAX_DEPTH`, with
    more than `MAX_EVENTS` events, numbers JSON cannot hold)."""
    head = f"{PREFIX}{nonce}:"
    if not isinstance(value, str) or not value.startswith(head) or len(value) > MAX_VALUE:
        return []
    try:
        raw = json.loads(value[len(head) :])
    except (ValueError, RecursionError, TypeError):
        return []
    if not isinstance(raw, list) or len(raw) > MAX_EVENTS:
        return []
    out = [e for e in raw if isinstance(e, dict) and _is_seq(e.get("s")) and _depth(e, MAX_DEPTH)]
    out.sort(key=lambda e: e["s"])
    return out


def _is_seq(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and 0 < v < 2**53


def _depth(v, room: int) -> bool:
    """Whether ``v`` nests at most ``room`` levels of lists and objects."""
    if isinstance(v, dict):
        return room > 0 and all(_depth(x, room - 1) for x in v.values())
    if isinstance(v, list):
        return room > 0 and all(_depth(x, room - 1) for x in v)
    return True


def decode_event(e: dict, received: float) -> Event:
    if "k" in e:
        return KeyEvent(
            key=str(e["k"]), down=bool(e.get("d")), frame=_int(e.get("f"), -1), browser_ms=_float(e.get("t")), received=received
        )
    data = {k: v for k, v in e.items() if k not in ("e", "s")}
    return BrowserEvent(kind=str(e.get("e", "")), data=data, received=received)


def _float(v) -> float:
    try:
        x = float(v or 0.0)
    except (TypeError, ValueError, OverflowError):
        return 0.0
    return x if x == x and abs(x) != float("inf") else 0.0


def _int(v, default: int) -> int:
    try:
        return int(v)
    except (TypeError, ValueError, OverflowError):
        return default


@dataclass
class HeldKeys:
    """Which task keys are down, in the order they went down.

    Down on a key already down (auto-repeat that slipped through) changes nothing; up on a
    key not down changes nothing; ``release_all`` is for blur, hidden tab and disconnect.
    """

    _down: dict[str, int] = field(default_factory=dict)  # key -> frame id when pressed
    _order: list[str] = field(default_factory=list)

    def press(self, key: str, frame: int) -> bool:
        if key in self._down:
            return False
        self._down[key] = frame
        self._order.append(key)
        return True

    def release(self, key: str) -> bool:
        if key not in self._down:
            return False
        del self._down[key]
        self._order.remove(key)
        return True

    def release_all(self) -> bool:
        had = bool(self._down)
        self._down.clear()
        self._order.clear()
        return had

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(self._order)

    def action(self, keymap: dict[str, Any], idle: Any) -> Any:
        """The action of the held keys: a held "+"-combo (e.g. "w+a") beats single keys, the
        largest combo first; otherwise the most recently pressed mapped key; else ``idle``."""
        held = set(self._order)
        combos = [(k, k.split("+")) for k in keymap if "+" in k]
        combos = [(k, parts) for k, parts in combos if all(p in held for p in parts)]
        if combos:
            return keymap[max(combos, key=lambda c: len(c[1]))[0]]
        for k in reversed(self._order):
            if k in keymap:
                return keymap[k]
        return idle


def keymap_of(controls) -> dict[str, Any]:
    """``Controls.keys`` with names normalised the way the browser sends them."""
    return {"+".join(normalize_key(p) for p in k.split("+")) if k != "+" else "+": v for k, v in controls.keys.items()}


def capture_keys(keymap: dict[str, Any]) -> list[str]:
    """Single keys the browser must capture for this keymap (combos contribute their parts)."""
    out: list[str] = []
    for k in keymap:
        for p in k.split("+") if len(k) > 1 else [k]:
            if p and p not in out:
                out.append(p)
    return out
