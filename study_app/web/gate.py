"""The gate: who may open a websocket, what a browser is shown before viser runs, and the
headers every response carries (the ``check_request`` and ``on_response`` of `study_app.web.door`).

Before this, every tab got viser's page and a websocket with an input box before it said who it
was, so an anonymous connection could flood the server that every participant shares. Now:

- **The websocket carries the identity.** ``static/url_guard.js`` gives every same-origin
  websocket the page's (already filtered) query, so the handshake names the participant (a
  signed link, a typed ``?pid=``, Prolific's or MTurk's parameters, `study_app.web.links`) or
  the experimenter (``?token=``, compared in constant time). A handshake that names no one
  valid is answered ``403``: nothing of viser runs for it (no input box, no thread-pool work).
  The accepted identity is kept with the connection (`Gate.identity`), so the server can check
  that the tab's hello names the same one.
- **A browser without a valid link gets a small static page** from the HTTP GET itself (the
  typed-id form, "This link is not valid", "Cannot start", "Not found"), styled by
  ``static/study.css``; viser's page is served only for a link that would be let in.
- **Origin**: a websocket's ``Origin`` must be the served host (``Host``) or the configured
  public URL (behind a proxy). A missing Origin is not a browser; it still needs a valid link.
- **Caps**: concurrent websockets per client address (behind a proxy, every connection comes from
  the proxy's address unless ``trusted_proxy``: then the last ``X-Forwarded-For`` entry counts)
  and in all. A connection that passed the handshake but says no hello in ``hello_timeout_s``
  is closed (`Gate.greeted` marks the hello).
- **Headers on every response**: `HEADERS` (CSP with ``frame-ancestors 'none'``,
  ``X-Frame-Options``, ``nosniff``, ``Referrer-Policy``).
- **Logs**: a refused handshake and a malformed or oversized request (which websockets would log
  with a traceback each) are logged once per address and kind, then counted (`Tally`).
"""

from __future__ import annotations

import asyncio
import functools
import hmac
import http
import logging
import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any
from urllib.parse import quote, urlsplit

from markupsafe import Markup
from websockets.datastructures import Headers
from websockets.http11 import Response
from websockets.protocol import State

from sessions.protocol import valid_pid
from study_app.web import pages
from study_app.web.assets import render, static_text
from study_app.web.client import CSP as PAGE_CSP
from study_app.web.links import MAX_QUERY, Arrival, LinkSigner, arrival, query_of

CSP = PAGE_CSP + "; frame-ancestors 'none'"
"""The page's policy (also in its ``<meta>``) plus what only a header can say: no framing."""

HEADERS = {
    "Content-Security-Policy": CSP,
    "X-Frame-Options": "DENY",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",  # a link's secret never leaves in a Referer
}
"""Added to every HTTP response the server sends (viser's files, our pages, refusals)."""

PAGE_PATHS = ("/", "/index.html")
"""Where viser serves its page (what a link opens); every other path is a file or a 404."""

log = logging.getLogger("ase_study.gate")


@dataclass(frozen=True)
class Identity:
    """Who a connection said it was at its handshake."""

    role: str  # "participant" or "experimenter"
    pid: str | None = None


@dataclass
class Verdict:
    """What a query string says: an ``identity`` that may connect (with the participant's
    ``arrival``), or the ``page`` a browser is shown instead: (status, page id, title, text)."""

    identity: Identity | None = None
    arrival: Arrival | None = None
    page: tuple[int, str, str, str] | None = None
    form_error: str | None = None  # typed ids: show the id form (with this error, "" for none)


class Tally:
    """How often each (kind, address) happened: the first is logged, then the 10th, 100th, ...
    (a flood of bad requests is a few log lines, not a traceback each). At most ``limit``
    addresses are told apart; more are counted together as "other addresses"."""

    def __init__(self, limit: int = 4096):
        self._counts: dict[tuple[str, str], int] = {}
        self._limit = limit
        self._lock = threading.Lock()

    def add(self, kind: str, address: str, detail: str = "") -> int:
        with self._lock:
            key = (kind, address)
            if key not in self._counts and len(self._counts) >= self._limit:
                key = (kind, "other addresses")
            n = self._counts[key] = self._counts.get(key, 0) + 1
        if n == 1:
            log.warning("ase-study: %s from %s%s (logged once; more from there are counted)", kind, key[1], f": {detail}" if detail else "")
        elif _power_of_ten(n):
            log.warning("ase-study: %d times %s from %s", n, kind, key[1])
        return n

    def count(self, kind: str, address: str) -> int:
        with self._lock:
            return self._counts.get((kind, address), 0)


def _power_of_ten(n: int) -> bool:
    while n >= 10 and n % 10 == 0:
        n //= 10
    return n == 1


@dataclass
class _Connection:
    identity: Identity
    address: str
    greeted: bool = False


class Gate:
    """The study's policy at the door (see the module doc).

    ``token``: the experimenter's; ``links``, ``signer``, ``pid_allowed``: who may take part
    (`study_app.web.links`); ``public_url()``: the address participants use behind a proxy
    (None: none), read at each handshake; ``trusted_proxy()``: whether ``X-Forwarded-For``
    names the client. ``max_per_address``/``max_connections``: concurrent websockets.
    """

    def __init__(
        self,
        *,
        token: str,
        links: str,
        signer: LinkSigner | None = None,
        pid_allowed: Callable[[str], bool] | None = None,
        title: str = "ASE study",
        public_url: Callable[[], str | None] = lambda: None,
        trusted_proxy: Callable[[], bool] = lambda: False,
        max_per_address: int = 8,
        max_connections: int = 512,
        hello_timeout_s: float = 5.0,
    ):
        self.token, self.links, self.signer, self.pid_allowed, self.title = token, links, signer, pid_allowed, title
        self.public_url, self.trusted_proxy = public_url, trusted_proxy
        self.max_per_address, self.max_connections, self.hello_timeout_s = max_per_address, max_connections, hello_timeout_s
        self.tally = Tally()
        self.port: int | None = None  # set once the server listens: which malformed requests are ours
        self._conns: weakref.WeakKeyDictionary[Any, _Connection] = weakref.WeakKeyDictionary()
        self._lock = threading.Lock()
        self._proxy_warned = False
        self._filter = _HandshakeLog(self)
        _install(self._filter)

    def close(self) -> None:
        logging.getLogger("websockets.server").removeFilter(self._filter)

    # -- who a query names -------------------------------------------------------------------
    def judge(self, raw_query: str) -> Verdict:
        """Who ``raw_query`` (``location.search``) names, or the page to show instead."""
        raw = str(raw_query)
        if len(raw) > MAX_QUERY:
            return Verdict(
                page=(
                    403,
                    "invalid",
                    "This link is not valid",
                    f"The link is {len(raw):,} characters long, far longer than a study link. "
                    "Please check that you opened the link you were given.",
                )
            )
        q = query_of(raw)
        token = q.get("token")
        if token is not None:
            if hmac.compare_digest(token.encode("utf-8"), self.token.encode("utf-8")):
                return Verdict(identity=Identity("experimenter"))
            return Verdict(page=(404, "invalid", "Not found", "This link is not valid."))
        who = arrival(q, self.links, self.signer)
        problem = who.problem or (self.pid_problem(who.pid) if who.pid is not None else "")
        if who.ask_id:
            return Verdict(form_error="")
        if problem and self.links == "typed":
            return Verdict(form_error=problem)
        if problem:
            return Verdict(page=(403, "invalid", "Cannot start", problem))
        return Verdict(identity=Identity("participant", who.pid), arrival=who)

    def pid_problem(self, pid: str) -> str:
        """Why ``pid`` cannot be used ("" when it can)."""
        if not valid_pid(pid):  # the whole string: "P01\n" is not "P01"
            return "That is not a valid participant ID (letters, digits, - _ . only)."
        if self.pid_allowed is not None and not self.pid_allowed(pid):
            return "That participant ID is not on this study's list. Please check it, or ask the experimenter."
        return ""

    # -- the door's policies -------------------------------------------------------------------
    def check_request(self, connection, request) -> Response | None:
        """A websocket handshake: let it in (None) only with a valid identity, else 403. The
        page itself (``/``): viser's page for a link that would be let in, else ours."""
        path, _, query = request.path.partition("?")
        if request.headers.get("Upgrade", "").lower() == "websocket":
            return self._handshake(connection, request, query)
        if path not in PAGE_PATHS:
            return None  # viser's files (its page is one inlined index.html) or its 404
        verdict = self.judge(query)
        if verdict.identity is not None:
            return None
        if verdict.form_error is not None:
            pid = query_of(query).get("pid")
            if pid is not None and pid != pid.strip() and not self.pid_problem(pid.strip()):
                # a typed id with a space around it: the same id (as the form in viser's page did)
                return Response(303, "See Other", Headers({"Location": "?pid=" + quote(pid.strip(), safe=""), "Content-Length": "0"}))
            return self._page(200, "pid", "", verdict.form_error)
        status, page_id, title, text = verdict.page or (403, "invalid", "Cannot start", "")
        return self._page(status, page_id, title, text)

    def on_response(self, connection, request, response):
        for k, v in HEADERS.items():
            response.headers[k] = v
        return response

    def _handshake(self, connection, request, query: str) -> Response | None:
        address = self._address(connection, request)
        if not self._origin_ok(request):
            origin = request.headers.get("Origin", "")
            hint = f"{origin} (if that is this study's address behind a proxy: serve --public-url {origin}/)"
            return self._refuse(address, 403, "a websocket from a foreign origin", hint)
        verdict = self.judge(query)
        if verdict.identity is None:
            return self._refuse(address, 403, "a websocket without a valid link")
        with self._lock:
            live = [c for conn, c in self._conns.items() if conn.state is not State.CLOSED]
            if len(live) >= self.max_connections:
                refusal = (503, "a websocket over the server's cap", f"{self.max_connections} connections")
            elif sum(c.address == address for c in live) >= self.max_per_address:
                refusal = (429, "a websocket over the per-address cap", f"{self.max_per_address} connections")
            else:
                refusal = None
                self._conns[connection] = _Connection(verdict.identity, address)
        if refusal is not None:
            return self._refuse(address, *refusal)
        loop = asyncio.get_running_loop()
        loop.call_later(self.hello_timeout_s, self._hello_deadline, weakref.ref(connection))
        return None

    # -- what the server asks -----------------------------------------------------------------
    def identity(self, connection) -> Identity | None:
        """The identity ``connection`` was let in with (None: not let in by this gate)."""
        with self._lock:
            c = self._conns.get(connection) if connection is not None else None
        return c.identity if c is not None else None

    def greeted(self, connection) -> None:
        """The connection's tab said hello: no longer closed for silence."""
        with self._lock:
            c = self._conns.get(connection) if connection is not None else None
            if c is not None:
                c.greeted = True

    def connections(self, address: str | None = None) -> int:
        """Live websocket connections let in (from ``address``; all when None)."""
        with self._lock:
            return sum(1 for conn, c in self._conns.items() if conn.state is not State.CLOSED and (address is None or c.address == address))

    def _hello_deadline(self, ref) -> None:
        connection = ref()
        if connection is None or connection.state is State.CLOSED:
            return
        with self._lock:
            c = self._conns.get(connection)
            silent = c is not None and not c.greeted
        if silent:
            self.tally.add("a connection closed for sending no hello", c.address, f"{self.hello_timeout_s:g} s")
            asyncio.get_running_loop().create_task(connection.close(1008, "no hello"))

    # -- helpers --------------------------------------------------------------------------------
    def _address(self, connection, request) -> str:
        try:
            peer = str(connection.remote_address[0])
        except (TypeError, IndexError, AttributeError):
            peer = "unknown"
        forwarded = request.headers.get("X-Forwarded-For")
        if forwarded:
            if self.trusted_proxy():
                return forwarded.split(",")[-1].strip() or peer  # what our proxy saw (the last entry)
            if not self._proxy_warned:
                self._proxy_warned = True
                log.warning(
                    "ase-study: connections arrive through a proxy (X-Forwarded-For) and all count as %s for the "
                    "per-address cap; pass --trust-proxy when that proxy is yours",
                    peer,
                )
        return peer

    def _origin_ok(self, request) -> bool:
        origin = request.headers.get("Origin")
        if origin is None:
            return True  # not a browser (a browser always sends one); it still needs a valid link
        allowed = set()
        host = request.headers.get("Host", "").strip().lower()
        if host:
            allowed |= {f"http://{host}", f"https://{host}"}
        public = self.public_url()
        if public:
            u = urlsplit(public)
            allowed.add(f"{u.scheme}://{u.netloc}".lower())
        return origin.strip().lower() in allowed

    def _refuse(self, address: str, status: int, kind: str, detail: str = "") -> Response:
        self.tally.add(f"refused {kind}", address, detail)
        phrase = http.HTTPStatus(status).phrase
        body = f"{phrase}\n".encode()
        return Response(status, phrase, Headers({"Content-Type": "text/plain; charset=utf-8", "Content-Length": str(len(body))}), body)

    def _page(self, status: int, page_id: str, heading: str, text: str) -> Response:
        html = _document(self.title, page_id, heading, text)
        headers = Headers({"Content-Type": "text/html; charset=utf-8", "Content-Length": str(len(html)), "Cache-Control": "no-store"})
        return Response(status, http.HTTPStatus(status).phrase, headers, html)


@functools.lru_cache(maxsize=64)
def _document(title: str, page_id: str, heading: str, text: str) -> bytes:
    """A page of the gate's (the id form with ``text`` as its error, or a message), rendered once
    (a flood of requests for the same page renders nothing)."""
    body = pages.pid_body(text) if page_id == "pid" else pages.message_body(heading, text)
    return render(
        "gate.html",
        title=title,
        page_id=page_id,
        css=Markup(static_text("study.css")),
        header=Markup(pages.header_html(title)),
        body=Markup(body),
    ).encode("utf-8")


class _HandshakeLog(logging.Filter):
    """websockets logs every malformed, oversized or dropped request with a traceback ("opening
    handshake failed"); for our server's connections this counts it per address instead."""

    def __init__(self, gate: Gate):
        super().__init__()
        self._gate = weakref.ref(gate)

    def filter(self, record: logging.LogRecord) -> bool:
        gate = self._gate()
        connection = getattr(record, "websocket", None)
        if gate is None or connection is None or record.msg != "opening handshake failed":
            return True
        try:
            ours = connection.local_address[1] == gate.port
            address = str(connection.remote_address[0])
        except (TypeError, IndexError, AttributeError, OSError):
            return True
        if not ours:
            return True
        exc = record.exc_info[1] if record.exc_info else None
        cause = exc.__cause__ if exc is not None and exc.__cause__ is not None else exc
        detail = f"{type(cause).__name__}: {cause}"[:200] if cause is not None else ""
        gate.tally.add("a malformed or dropped request", address, detail)
        return False


def _install(f: logging.Filter) -> None:
    """First among websockets.server's filters (viser adds one that drops these records)."""
    logger = logging.getLogger("websockets.server")
    logger.filters.insert(0, f)
