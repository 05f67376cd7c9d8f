"""`Bot`: a scripted participant over the real websocket, like oTree's bots.

It joins a running ``ase-study serve`` as a browser does (`study_app.bot.wire`: viser's
handshake and first camera message; `study_app.bot.screen`: our pages read as
``static/study.js`` reads them) and speaks the channel of `study_app.web.keys`: one hidden
text input whose value is ``ase-chan:<nonce>:<JSON list of unacknowledged events>``, sent
at most once per 50 ms with the latest value (viser's client throttle), pruned by the
``ack`` of each page and frame. It says hello with the link's query and the window's size,
sends a heartbeat every second, and then acts as a willing person would:

- consent: agree; instructions, breaks, feedback: the page's main button, once the page's
  dwell time has passed; forms (task questions, questionnaires): the first option of each
  item, then confirm; screening: the space bar on the keyboard check, every probe frame
  answered (``pong``);
- the task: turn-based, one of the page's task keys pressed (down, up) as soon as each
  frame arrives; real-time, keys held (down, released after ``hold_s``, ``gap_s`` with
  none) for as long as the task page shows; a key the experimenter's pause dropped is
  pressed again when the banner says so. Which of the two a task is, the bot finds
  out as a person does: after its first answered key, a frame that comes with no key
  pressed (within ``probe_s``) is a real-time task;

until the closing page (or a refusal), ``steps`` steps or ``seconds`` seconds. What it
reports (`Bot.run`): ``steps`` (turn-based: keys pressed on a frame, each one step;
real-time: the frames the server drew, each one step: those received, ``frames``, and
those viser replaced by a later one before sending, ``frames_skipped``), ``latency_ms``
(a key's down event to the next new frame: median, p99, max, n), ``fps`` (real-time: new
frames per second while playing), ``max_gap_ms``, ``pages`` (the page ids it went
through) and ``end`` (why it stopped).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import json
import math
import random
import statistics
import time
from collections.abc import Sequence

import websockets
from websockets.asyncio.client import ClientConnection, connect
from websockets.typing import Origin

from study_app.bot.screen import Layer, read_layer
from study_app.bot.wire import SUBPROTOCOL, camera_message, decode_batch, gui_value, websocket_url
from study_app.web.keys import PREFIX

SEND_INTERVAL_S = 0.05
"""viser's client sends a text input's changes at most this often, the latest value winning."""

OUTBOX_MAX = 256
"""Unacknowledged events kept (``static/study.js`` keeps as many)."""

ENDED_OK = ("closing", "steps", "seconds", "stopped")
"""Ends of a run that went as asked; any other (a refusal page, a timeout, a closed connection) did not."""


REFUSALS = {
    403: "the link is not valid for this study, or the Origin is foreign",
    429: "too many connections from this address: run more bots from other machines",
    503: "the server holds as many connections as it allows",
}
"""What a refused websocket handshake means (the server's gate answers these)."""


class BotError(ConnectionError):
    """The bot could not join: the server is unreachable or refused the websocket."""


class Bot:
    """One scripted participant for ``link`` (an http(s) participant link).

    ``steps``/``seconds``: stop after that many steps or seconds (None: at the closing page);
    ``timeout``: stop when the server shows nothing new for that long; ``seed``: which task
    keys are pressed; ``window``: the (width, height) the hello reports."""

    def __init__(
        self,
        link: str,
        *,
        steps: int | None = None,
        seconds: float | None = None,
        timeout: float = 60.0,
        seed: int = 0,
        hold_s: float = 0.4,
        gap_s: float = 0.2,
        probe_s: float = 0.5,
        window: tuple[int, int] = (1280, 800),
        connect_timeout: float = 10.0,
    ):
        self.link = link
        self.target = websocket_url(link)  # ValueError for a bad link
        if steps is not None and steps < 1:
            raise ValueError(f"steps: expected a count >= 1, got {steps}")
        for name, v in (("seconds", seconds), ("timeout", timeout), ("hold_s", hold_s), ("gap_s", gap_s), ("probe_s", probe_s)):
            if v is not None and not (isinstance(v, int | float) and 0 < v < math.inf):
                raise ValueError(f"{name}: expected a number of seconds > 0, got {v!r}")
        self.max_steps = steps
        self.max_seconds = seconds
        self.timeout = float(timeout)
        self.hold_s, self.gap_s, self.probe_s = float(hold_s), float(gap_s), float(probe_s)
        self.window = window
        self.connect_timeout = float(connect_timeout)
        self._rng = random.Random(seed)
        # the channel
        self._ws: ClientConnection | None = None
        self._chan: str | None = None  # the channel input's uuid
        self._nonce: str | None = None
        self._helloed = False  # said hello once: a later hello is the same page on a new connection
        self._seq = 0
        self._outbox: list[dict] = []
        self._dirty = asyncio.Event()
        self._t0 = time.perf_counter()
        # what the tab shows
        self._layers: dict[str, str] = {}
        self._page: Layer | None = None
        self._page_key: tuple | None = None
        self._page_token = 0  # bumped on every new page: actions scheduled for an older one are dropped
        self._keys: list[str] = []  # the current page's task keys
        self._fid = -1  # the frame on screen
        self._act_due = False  # a new frame came before its task page
        self._answered = False  # the last new frame answered a key
        self._held: set[str] = set()
        self._tasks: set[asyncio.Task] = set()
        # measurements
        self.pages: list[str] = []
        self.mode: str | None = None  # "turn-based" or "real-time", once known
        self.taps = 0  # turn-based: keys pressed on a frame (each one step)
        self.frames = 0  # new frames received
        self.frame_ids: list[int] = []  # of the new frames, in order
        self.skipped = 0  # frames never received (their frame ids skipped: viser sends only the latest)
        self.latencies: list[float] = []
        self._pending: tuple[float, int] | None = None  # (when a key went down, the frame on screen then)
        self._probe_token = -1  # the page token of an open probe window (unknown mode)
        self._stints: list[list[float]] = []  # arrival times of new frames, one list per stretch of play
        self._waiting = False  # a banner is up on the task
        self._banner_text: str | None = None  # the task's banner now
        self._recent: list[float] = []  # frame times of the last second (the heartbeat's fps)
        self._activity = time.perf_counter()
        self.end: str | None = None
        self.end_text = ""
        self._ended = asyncio.Event()
        self._stop_asked = False

    # -- running -----------------------------------------------------------------------------
    def run(self) -> dict:
        """Join, play until the end, and return what was measured (`result`)."""
        return run_coroutine(self.arun())

    def stop(self) -> None:
        """End the run now (from any thread: a test that measures a bot while something else
        happens stops it when that is over); its ``end`` is "stopped"."""
        self._stop_asked = True  # read by the run's loop within 0.1 s

    async def arun(self) -> dict:
        self._dirty, self._ended = asyncio.Event(), asyncio.Event()  # bound to this loop
        try:
            ws = await asyncio.wait_for(
                connect(
                    self.target.url,
                    subprotocols=[SUBPROTOCOL],
                    origin=Origin(self.target.origin),
                    max_size=None,
                    open_timeout=None,
                    compression=None,
                ),
                self.connect_timeout,
            )
        except TimeoutError:
            raise BotError(f"{self.link}: no answer from the server within {self.connect_timeout:g} s") from None
        except websockets.exceptions.InvalidStatus as exc:
            status = exc.response.status_code
            why = REFUSALS.get(status, exc.response.reason_phrase or "")
            raise BotError(f"{self.link}: the server refused the connection (HTTP {status}{': ' + why if why else ''})") from None
        except (OSError, websockets.exceptions.WebSocketException) as exc:
            why = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
            raise BotError(f"{self.link}: cannot connect ({why})") from None
        self._ws = ws
        self._t0 = self._activity = time.perf_counter()
        workers = [asyncio.create_task(c) for c in (self._receive(ws), self._sender(ws), self._heartbeat())]
        try:
            await ws.send(camera_message(*self.window))
            while self.end is None:
                with contextlib.suppress(TimeoutError):
                    await asyncio.wait_for(self._ended.wait(), 0.1)
                for w in workers:  # a bug in the bot is raised, not taken for a quiet server
                    if w.done() and not w.cancelled() and w.exception() is not None:
                        raise w.exception()  # type: ignore[misc]
                now = time.perf_counter()
                if self._stop_asked:
                    self._finish("stopped")
                if self.end is None and self.max_seconds is not None and now - self._t0 >= self.max_seconds:
                    self._finish("seconds")
                if self.end is None and now - self._activity > self.timeout:
                    where = self._page.page_id if self._page else None
                    self._finish("timeout", f"nothing new from the server for {self.timeout:g} s (page {where!r})")
            self._release_all()
            await self._drain(ws)
        finally:
            for t in [*workers, *self._tasks]:
                t.cancel()
            await asyncio.gather(*workers, *self._tasks, return_exceptions=True)
            with contextlib.suppress(Exception):
                await ws.close()
        return self.result()

    async def _drain(self, ws: ClientConnection) -> None:
        """Send what is still unsent (released keys), within a moment."""
        if self._dirty.is_set() and self._chan is not None and self._nonce is not None:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(ws.send(gui_value(self._chan, self._value())), 1.0)

    def _finish(self, end: str, text: str = "") -> None:
        if self.end is None:
            self.end, self.end_text = end, text
            self._ended.set()

    def result(self) -> dict:
        """What was measured: steps, latency_ms, fps, pages, end (and mode, frames, seconds)."""
        lat = sorted(self.latencies)
        latency = None
        if lat:
            latency = {
                "median": round(statistics.median(lat) * 1000, 1),
                "p99": round(lat[max(0, math.ceil(0.99 * len(lat)) - 1)] * 1000, 1),
                "max": round(lat[-1] * 1000, 1),
                "n": len(lat),
            }
        realtime = self.mode == "real-time"
        gaps = [b - a for s in self._stints for a, b in zip(s, s[1:], strict=False)] if realtime else []
        fps = round(len(gaps) / sum(gaps), 2) if gaps and sum(gaps) > 0 else None
        return {
            "link": self.link,
            "end": self.end,
            "end_text": self.end_text,
            "mode": self.mode,
            "steps": self.frames + self.skipped if self.mode == "real-time" else self.taps,
            "frames": self.frames,
            "frames_skipped": self.skipped,
            "latency_ms": latency,
            "fps": fps,
            "max_gap_ms": round(max(gaps) * 1000, 1) if gaps else None,
            "pages": list(self.pages),
            "seconds": round(time.perf_counter() - self._t0, 2),
        }

    # -- the channel -------------------------------------------------------------------------
    def _value(self) -> str:
        return f"{PREFIX}{self._nonce}:{json.dumps(self._outbox, separators=(',', ':'))}"

    def _send(self, ev: dict) -> None:
        if self._nonce is None:
            return
        if ev.get("e") == "hb":
            self._outbox = [o for o in self._outbox if o.get("e") != "hb"]
        self._seq += 1
        ev["s"], ev["t"] = self._seq, round((time.perf_counter() - self._t0) * 1000)
        self._outbox.append(ev)
        del self._outbox[:-OUTBOX_MAX]
        self._dirty.set()

    def _ack(self, a: int) -> None:
        if a > 0:
            self._outbox = [o for o in self._outbox if o["s"] > a]

    async def _sender(self, ws: ClientConnection) -> None:
        last = 0.0
        while True:
            await self._dirty.wait()
            wait = last + SEND_INTERVAL_S - time.perf_counter()
            if wait > 0:
                await asyncio.sleep(wait)
            if self._chan is None or self._nonce is None:
                await asyncio.sleep(0.1)  # the input is not there yet (study.js retries as often)
                continue
            self._dirty.clear()
            last = time.perf_counter()
            await ws.send(gui_value(self._chan, self._value()))

    async def _heartbeat(self) -> None:
        while True:
            await asyncio.sleep(1.0)
            now = time.perf_counter()
            self._recent = [t for t in self._recent if now - t < 1.0]
            self._send({"e": "hb", "f": self._fid, "fps": len(self._recent)})

    async def _receive(self, ws: ClientConnection) -> None:
        try:
            async for raw in ws:
                if isinstance(raw, bytes):
                    try:
                        messages = decode_batch(raw)
                    except ValueError as exc:
                        self._finish("unreadable", f"a message from the server could not be read ({exc})")
                        return
                    self._batch(messages)
                if self.end is not None:
                    return
        except websockets.exceptions.ConnectionClosed:
            pass
        rcvd = ws.close_rcvd
        why = f" (code {rcvd.code}{': ' + rcvd.reason if rcvd.reason else ''})" if rcvd is not None else ""
        self._finish("closed", f"the server closed the connection{why}")

    # -- what the server draws -----------------------------------------------------------
    def _batch(self, messages: list[dict]) -> None:
        """One window of messages, in order (viser may put a task page's first frame
        before the page itself: the frame is then acted on when its page arrives)."""
        for m in messages:
            kind, uuid = m.get("type"), m.get("uuid")
            if not isinstance(uuid, str):
                continue
            if kind == "GuiTextMessage" and str(m.get("value", "")).startswith(PREFIX):
                self._chan = uuid
                self._dirty.set()
            elif kind == "GuiHtmlMessage":
                self._layer(uuid, str((m.get("props") or {}).get("content", "")))
            elif kind == "GuiUpdateMessage" and uuid in self._layers and "content" in (m.get("updates") or {}):
                self._layer(uuid, str(m["updates"]["content"]))
            elif kind == "GuiRemoveMessage":
                self._layers.pop(uuid, None)

    def _layer(self, uuid: str, html: str) -> None:
        if self._layers.get(uuid) == html:  # sent again unchanged: nothing new to see
            return
        self._activity = time.perf_counter()  # anything new (a busy page's progress too)
        self._layers[uuid] = html
        layer = read_layer(html)
        if layer.boot is not None:
            self._boot(layer.boot, page=layer.page_id is not None)
        if layer.page_id is not None:
            self._show(layer)
        if layer.frame is not None:
            self._frame(*layer.frame)
        if layer.probe is not None:
            self._send({"e": "pong", "i": layer.probe[0]})
            self._ack(layer.probe[1])

    def _boot(self, cfg: dict, page: bool) -> None:
        nonce = cfg.get("n")
        if isinstance(nonce, str) and nonce != self._nonce:  # a new connection: a fresh sequence, then hello
            self._nonce, self._seq, self._outbox = nonce, 0, []
            self._send(self.hello())
        if page:
            keys = cfg.get("keys")
            self._keys = [k for k in keys if isinstance(k, str)] if isinstance(keys, list) else []
        a = cfg.get("a")
        if isinstance(a, int):
            self._ack(a)

    def hello(self) -> dict:
        """What ``static/study.js`` says first on a connection: the page's query, visible and
        focused, its window, a keyboard and mouse, and how the page came (``nav``: opened
        afresh on its first hello, the same page on a later one)."""
        w, h = self.window
        nav = "same_page" if self._helloed else "navigate"
        self._helloed = True
        return {"e": "hello", "q": self.target.search, "vis": True, "foc": True, "w": w, "h": h, "touch": False, "fine": True, "nav": nav}

    def _show(self, layer: Layer) -> None:
        key = (layer.page_id, tuple((b.id, json.dumps(b.ui), b.form) for b in layer.buttons), layer.closing)
        if layer.page_id == "task":
            self._banner(layer.banner)
        if key == self._page_key:  # the same page drawn again (a banner, a reattached tab)
            self._page = layer
            return
        was_task = self._page is not None and self._page.page_id == "task"
        self._page, self._page_key = layer, key
        self._page_token += 1
        self._activity = time.perf_counter()
        page_id = layer.page_id or ""
        if page_id and (not self.pages or self.pages[-1] != page_id):
            self.pages.append(page_id)
        if was_task and page_id != "task":
            self._release_all()
            self._waiting = False
            self._act_due = False
            self._banner_text = None
            if self._pending is not None:  # the episode's last key: answered by this page, not a frame
                self._pending = None
                self._stop_after_steps()
        if layer.terminal:
            self._finish("closing" if page_id == "closing" else page_id, layer.text)
        elif page_id == "experimenter":  # a token the link checks cannot see (never click there)
            self._finish("experimenter", "the link opened the experimenter's page; the bot takes a participant's link")
        elif layer.asks_pid:
            self._finish("pid", "the link names no participant (the page asks for an id): give the bot a participant's link")
        elif page_id == "task":
            if not was_task:
                self._stints.append([])
            if self.mode == "real-time":
                self._spawn(self._hold_keys(self._page_token))
            if self._act_due:  # its first frame came just before it
                self._act()
        elif page_id == "screening_key":
            self._spawn(self._later(0.1, self._page_token, lambda: self._tap("space")))
        elif layer.main_button() is not None:
            dwell = cfg_ms(layer.boot or {}) / 1000.0
            self._spawn(self._later(dwell + 0.01, self._page_token, lambda: self._click(layer)))

    def _click(self, layer: Layer) -> None:
        button = layer.main_button()
        if button is None:
            return
        if button.form is not None:
            rid, n = button.form
            self._send({"e": "ui", "r": rid, "a": "submit", "v": [0] * n})
        elif button.ui is not None:
            self._send({**button.ui, "e": "ui"})

    def _banner(self, text: str | None) -> None:
        """A banner on the task (press to start or continue, paused): not playing. The frame it
        is drawn on and the frames until it goes are left out of the frame rate. Turn-based,
        a banner that comes or changes while a key waits for its frame (a press the
        experimenter's pause dropped: "press it again") gets the key pressed again."""
        if text != self._banner_text and self._pending is not None and self.mode != "real-time":
            self._spawn(self._later(0.2, self._page_token, self._press_again))
        self._banner_text = text
        up = text is not None
        if up and not self._waiting:
            self._waiting = True
            if self._stints and self._stints[-1]:
                self._stints[-1].pop()
        elif not up and self._waiting:
            self._waiting = False
            self._stints.append([])

    def _frame(self, fid: int, ack: int) -> None:
        """A frame: counted when new, the key it answers timed, then acted on (on the task page)."""
        self._ack(ack)
        if fid == self._fid:  # a redraw of the frame on screen (a banner, a reconnect): not counted
            return
        if fid > self._fid >= 0:
            self.skipped += fid - self._fid - 1  # frames the server drew that viser replaced by later ones
        self._fid = fid
        self.frame_ids.append(fid)
        now = time.perf_counter()
        if not self._stints:
            self._stints.append([])
        self.frames += 1
        self._recent.append(now)
        if not self._waiting:
            self._stints[-1].append(now)
        self._answered = self._pending is not None
        if self._answered:
            self.latencies.append(now - self._pending[0])
            self._pending = None
        if self._page is not None and self._page.page_id == "task":
            self._act()
        else:
            self._act_due = True

    def _press_again(self) -> None:
        if self._pending is not None and self.mode != "real-time":  # still no frame for it
            keys = self._task_keys()
            if keys:
                self._tap(self._rng.choice(keys))

    def _act(self) -> None:
        """What a player does on a new frame: turn-based, press a key; unknown yet, also
        watch whether the next frame comes by itself; real-time, nothing (keys are held)."""
        self._act_due = False
        if self.mode == "real-time":
            self._stop_after_steps()
        elif self._probe_token == self._page_token:  # a frame with no key pressed: real time
            self._probe_token = -1
            self.mode = "real-time"
            self._spawn(self._hold_keys(self._page_token))
            self._stop_after_steps()
        elif self._stop_after_steps():
            pass
        elif self.mode is None and self._answered and self.taps:  # does another frame come by itself?
            self._probe_token = self._page_token
            self._spawn(self._later(self.probe_s, self._page_token, self._probe_over))
        else:
            self._tap_frame()

    def _probe_over(self) -> None:
        if self._probe_token == self._page_token and self.mode is None:
            self._probe_token = -1
            self.mode = "turn-based"
            if not self._stop_after_steps():
                self._tap_frame()

    def _stop_after_steps(self) -> bool:
        """True (and the run ends) once ``steps`` steps are done and their answers arrived."""
        done = self.frames + self.skipped if self.mode == "real-time" else self.taps
        if self.max_steps is not None and done >= self.max_steps:
            if self._pending is None:
                self._finish("steps")
            return True
        return False

    # -- keys ----------------------------------------------------------------------------------
    def _task_keys(self) -> list[str]:
        keys = [k for k in self._keys if k != "space"]
        return keys or list(self._keys)

    def _key(self, key: str, down: bool) -> None:
        if down == (key in self._held):
            return
        (self._held.add if down else self._held.discard)(key)
        if down and self._page is not None and self._page.page_id == "task":
            self._pending = (time.perf_counter(), self._fid)
        self._send({"k": key, "d": int(down), "f": self._fid})

    def _tap(self, key: str) -> None:
        self._key(key, True)
        self._key(key, False)

    def _tap_frame(self) -> None:
        keys = self._task_keys()
        if keys:
            self.taps += 1
            self._tap(self._rng.choice(keys))

    def _release_all(self) -> None:
        for key in sorted(self._held):
            self._key(key, False)

    async def _hold_keys(self, token: int) -> None:
        """Real time: hold a task key, let go, pause, another, while this task page shows."""
        while token == self._page_token and self.end is None:
            keys = self._task_keys()
            if not keys:
                await asyncio.sleep(self.gap_s)
                continue
            key = self._rng.choice(keys)
            self._key(key, True)
            await asyncio.sleep(self.hold_s * self._rng.uniform(0.5, 1.5))
            if token != self._page_token:  # the page changed meanwhile: its keys were released then
                return
            self._key(key, False)
            await asyncio.sleep(self.gap_s * self._rng.uniform(0.5, 1.5))

    # -- timing --------------------------------------------------------------------------------
    def _spawn(self, coro) -> None:
        task = asyncio.get_running_loop().create_task(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def _later(self, delay: float, token: int, action) -> None:
        await asyncio.sleep(max(0.0, delay))
        if token == self._page_token and self.end is None:
            action()


def cfg_ms(cfg: dict) -> float:
    """A page's dwell (ms before its buttons can be clicked) from its boot config."""
    v = cfg.get("dwell", 0)
    return float(v) if isinstance(v, int | float) and v > 0 else 0.0


async def arun_bots(links: Sequence[str], **options) -> list[dict]:
    """Several bots at once in one event loop (one per link, the i-th with seed ``seed + i``);
    their results in link order. A bot that could not join (`BotError`: unreachable, or its
    handshake refused, e.g. past a per-address cap) gets a result with ``end``
    ``"unreachable"`` and the reason, so the others' measurements are not lost; when no bot
    could join, the first `BotError` is raised."""
    seed = options.pop("seed", 0)
    bots = [Bot(link, seed=seed + i, **options) for i, link in enumerate(links)]  # each presses its own keys
    outcomes = await asyncio.gather(*(b.arun() for b in bots), return_exceptions=True)
    for outcome in outcomes:
        if isinstance(outcome, BaseException) and not isinstance(outcome, BotError):
            raise outcome
    errors = [o for o in outcomes if isinstance(o, BotError)]
    if errors and len(errors) == len(outcomes):
        raise errors[0]
    results = []
    for bot, outcome in zip(bots, outcomes, strict=True):
        if isinstance(outcome, BotError):
            bot._finish("unreachable", str(outcome))
            results.append(bot.result())
        else:
            results.append(outcome)
    return results


def run_bots(links: Sequence[str], **options) -> list[dict]:
    """`arun_bots` from synchronous code (tests, the CLI)."""
    return run_coroutine(arun_bots(links, **options))


def run_coroutine(coro):
    """``asyncio.run(coro)``, also where this thread already runs an event loop (playwright's
    synchronous API keeps one running on the main thread): there, in a thread of its own."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return asyncio.run(coro)
    with concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="ase-bot") as pool:
        return pool.submit(asyncio.run, coro).result()
