"""`StudyServer`: the viser server, its tabs, participants by pid, and the experimenter view
(drawn and redrawn by `study_app.serving.experimenter.ExperimenterPage`).

Before any of this, the gate (`study_app.web.gate`) has let the tab's websocket in only for a
valid link or the experimenter's token (every other handshake gets a 403, and a browser without
a valid link gets a small page of the gate's instead of viser's), and kept who it named.

Each tab gets a private `ClientView` on connect. Its first channel message ("hello")
carries the page's query string and decides what the tab becomes (a hello that names
another participant or role than the tab's handshake did makes the tab invalid):

- ``?token=<experimenter token>`` (compared in constant time): the experimenter view; any
  other token: a page that says only that the link is not valid;
- a participant's link (`study_app.web.links`: a signed ``?pid=&k=``, a typed ``?pid=``,
  Prolific's or MTurk's parameters, as the protocol's ``links`` says): that participant's
  view (the same `BrowserParticipant` on every reconnect, so a new tab with the same link
  resumes what was waiting). Taking over a session that is live in another tab needs the
  link's secret (the signature, the typed session's ``k``, Prolific's SESSION_ID, MTurk's
  assignmentId); without it the new tab is told the session is open elsewhere;
- nothing (typed ids only): the gate's form asking for the participant id, which reloads the
  page with ``?pid=`` (the server then writes the session's secret into the URL, so a reload
  resumes too).

A tab that says hello again for another participant leaves the first one first. The page
itself is viser's client with a guard (`study_app.web.client`): it connects only to this server.

Nothing is ever created on ``server.gui`` or ``server.scene`` (both are shared by every
tab), so participants see nothing of one another or of the experimenter.
"""

from __future__ import annotations

import hmac
import secrets
import threading
import traceback
from collections.abc import Callable
from urllib.parse import quote

from study_app.participation.participant import BrowserParticipant
from study_app.participation.status import StatusRegistry
from study_app.serving.experimenter import ExperimenterPage
from study_app.web import pages
from study_app.web.client import viser_server
from study_app.web.door import Door
from study_app.web.gate import Gate
from study_app.web.inbound import Inbound, Meter
from study_app.web.keys import BrowserEvent
from study_app.web.links import Arrival, LinkSigner, link_query
from study_app.web.view import ClientView

ParticipantCallback = Callable[[BrowserParticipant, bool], None]

MIN_TOKEN_LENGTH = 16
"""An experimenter token shorter than this is refused (the default is 24 random characters)."""


class StudyServer:
    """Serve the study app on ``host:port`` (port 0: a free port; see ``.port``).

    ``on_participant(participant, resumed)`` is called whenever a tab identifies itself with
    a pid (``resumed``: the pid was seen before on this server), each time in a new thread of
    its own, so it may run the whole session right there. A tab that comes back while that
    session still waits in a call (within ``reconnect_grace_s``) triggers it again: check
    whether a session for the pid is already running.
    ``participant_options`` are passed to every new `BrowserParticipant`.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 0,
        *,
        title: str = "ASE study",
        token: str | None = None,
        registry: StatusRegistry | None = None,
        on_participant: ParticipantCallback | None = None,
        participant_options: dict | None = None,
        refresh_s: float = 0.5,
        pid_allowed: Callable[[str], bool] | None = None,
        links: str = "typed",
        signer: LinkSigner | None = None,
        experimenter_title: str | None = None,
        show_start: bool = True,
        hello_timeout_s: float = 5.0,
        max_per_address: int = 8,
        max_connections: int = 512,
    ):
        """``pid_allowed``: the ids this study accepts (default: any well-formed id).
        ``links``: signed, typed, prolific or mturk (`study_app.web.links`); ``signer`` signs
        and checks signed links. ``title`` is what participants see; ``experimenter_title``
        heads the experimenter's page. ``show_start``: the experimenter's Start buttons
        (only useful when sessions wait for them, ``--require-start``).
        ``hello_timeout_s``: a connection let in that says no hello within this is closed;
        ``max_per_address``, ``max_connections``: concurrent websockets per client address
        (behind a proxy: the proxy's, unless ``trusted_proxy`` is set) and in all."""
        if links not in ("signed", "typed", "prolific", "mturk"):
            raise ValueError(f"links: expected signed, typed, prolific or mturk, got {links!r}")
        if links == "signed" and signer is None:
            raise ValueError("signed links need a LinkSigner (the study's key)")
        if token is not None and len(token) < MIN_TOKEN_LENGTH:
            raise ValueError(f"--token: at least {MIN_TOKEN_LENGTH} characters (got {len(token)}); leave it out for a random one")
        self.title = title
        self.public_url: str | None = None  # the address participants use (a TLS proxy's): printed links, Origin
        self.trusted_proxy = False  # whether X-Forwarded-For names the client (a proxy of the operator's)
        self.experimenter_title = experimenter_title or f"{title}: experimenter"
        self.links = links
        self.signer = signer
        self.show_start = show_start
        self.pid_allowed = pid_allowed
        self.token = token or secrets.token_urlsafe(18)
        self.registry = registry or StatusRegistry()
        self.participant_options = dict(participant_options or {})
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._views: dict[int, ClientView] = {}
        self._participants: dict[str, BrowserParticipant] = {}
        self._callbacks: list[ParticipantCallback] = [on_participant] if on_participant else []
        self.registry.on_command(self._apply_command)
        self._gate = Gate(
            token=self.token,
            links=links,
            signer=signer,
            pid_allowed=pid_allowed,
            title=title,
            public_url=lambda: self.public_url,
            trusted_proxy=lambda: self.trusted_proxy,
            max_per_address=max_per_address,
            max_connections=max_connections,
            hello_timeout_s=hello_timeout_s,
        )
        self.inbound = Inbound(on_close=self._noisy_connection)
        self._server = viser_server(host, port, door=self._door())
        self._gate.port = self.port
        self._server.gui.configure_theme(show_logo=False, show_share_button=False, dark_mode=False)
        self._server.on_client_connect(self._on_connect)
        self._server.on_client_disconnect(self._on_disconnect)
        self.experimenter = ExperimenterPage(
            self.registry, title=self.experimenter_title, show_start=show_start, views=self._experimenter_views, refresh_s=refresh_s
        )
        self.experimenter.start()

    def _door(self) -> Door:
        """What every request and connection passes before viser (`study_app.web.door`)."""
        return Door(
            check_request=self._gate.check_request,
            on_response=self._gate.on_response,
            guard=self.inbound.guard,
            closed=self.inbound.closed,
            max_message=self.inbound.max_message,
        )

    def _noisy_connection(self, meter: Meter) -> None:
        """A connection that sent over its budget or malformed messages: on its participant's row."""
        if meter.pid and self.participant(meter.pid) is not None:
            self.registry.update(
                meter.pid,
                note=f"a connection from {meter.address} was limited: {meter.dropped:,} over budget, {meter.malformed:,} malformed",
            )

    # -- addresses ----------------------------------------------------------------------------
    @property
    def host(self) -> str:
        return self._server.get_host()

    @property
    def port(self) -> int:
        return self._server.get_port()

    @property
    def url(self) -> str:
        host = self.host
        if host in ("0.0.0.0", "::", ""):
            host = "localhost"
        return f"http://{host}:{self.port}/"

    def participant_url(self, pid: str | None = None, base: str | None = None) -> str:
        """A participant's link (signed when the study's links are); no pid: the bare address."""
        base = base or self.url
        if not pid:
            return base
        if self.links == "signed":
            return self.signer.url(base, pid)
        if self.links == "prolific":
            return f"{base}?PROLIFIC_PID={quote(pid, safe='')}&STUDY_ID=study&SESSION_ID={secrets.token_hex(8)}"
        if self.links == "mturk":
            return f"{base}?workerId={quote(pid, safe='')}&assignmentId={secrets.token_hex(8)}&hitId=hit"
        return f"{base}?pid={quote(pid, safe='')}"

    @property
    def experimenter_url(self) -> str:
        return self.url + f"?token={quote(self.token)}"

    def print_urls(self, file=None) -> None:
        base = self.public_url or self.url
        if self.links == "signed":
            print(
                f"participants: {self.participant_url('P01', base)}  (P01's signed link; every participant's: "
                f"ase-study links PROTOCOL --participants N --db DB --base-url {base})",
                file=file,
            )
        elif self.links == "prolific":
            print(
                f"participants (Prolific study URL): {base}?PROLIFIC_PID={{{{%PROLIFIC_PID%}}}}"
                f"&STUDY_ID={{{{%STUDY_ID%}}}}&SESSION_ID={{{{%SESSION_ID%}}}}",
                file=file,
            )
        elif self.links == "mturk":
            print(f"participants (MTurk external URL): {base}", file=file)
        else:
            print(f"participants: {base}  (or {self.participant_url('P01', base)})", file=file)
        print(f"experimenter: {base}?token={quote(self.token)}", file=file, flush=True)

    # -- participants ---------------------------------------------------------------------
    def on_participant(self, callback: ParticipantCallback) -> ParticipantCallback:
        with self._lock:
            self._callbacks.append(callback)
        return callback

    def participant(self, pid: str) -> BrowserParticipant | None:
        with self._lock:
            return self._participants.get(pid)

    def participants(self) -> list[BrowserParticipant]:
        with self._lock:
            return list(self._participants.values())

    def wait_for_participant(self, pid: str | None = None, timeout: float | None = 30.0) -> BrowserParticipant:
        """Block until a tab is attached for ``pid`` (any pid when None); TimeoutError otherwise."""

        def ready():
            if pid is None:
                return next((p for p in self._participants.values() if p.connected), None)
            p = self._participants.get(pid)
            return p if p is not None and p.connected else None

        with self._cond:
            if not self._cond.wait_for(lambda: ready() is not None, timeout):
                raise TimeoutError(f"no tab attached for participant {pid!r} within {timeout} s")
            return ready()

    def stop(self) -> None:
        """Stop accepting, close every connection, and drop the messages they sent that still
        wait for viser's worker pool (a flood can queue minutes of them: the process would
        work through all of them before it could exit)."""
        import contextlib
        import io

        self.experimenter.stop()
        pool = getattr(self._server, "_thread_executor", None)
        _drop_queued(pool)
        with contextlib.redirect_stdout(io.StringIO()):
            self._server.stop()
        self._gate.close()
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)

    def __enter__(self) -> StudyServer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- tabs -------------------------------------------------------------------------------
    def _connection(self, client_id: int):
        """The websocket of a viser client (viser 1.1.1 keeps them by client id)."""
        return self._server._websock_server._live_connections.get(client_id)

    def _on_connect(self, client) -> None:
        view = ClientView(client, self.title, self._on_events, identity=self._gate.identity(self._connection(client.client_id)))
        with self._lock:
            self._views[client.client_id] = view

    def _on_disconnect(self, client) -> None:
        with self._lock:
            view = self._views.pop(client.client_id, None)
        if view is None:
            return
        self.experimenter.close(view)
        view.close()
        if view.role == "participant" and view.pid is not None:
            p = self.participant(view.pid)
            if p is not None:
                p.detach(view, "disconnected")
        with self._cond:
            self._cond.notify_all()

    def _on_events(self, view: ClientView, events: list) -> None:
        rest = []
        for ev in events:
            if isinstance(ev, BrowserEvent) and ev.kind == "hello":
                self._hello(view, ev)
            elif isinstance(ev, BrowserEvent) and ev.kind == "ui" and view.role == "experimenter":
                self._ui(view, ev)
            else:
                rest.append(ev)
        if rest and view.role == "participant" and view.pid is not None:
            p = self.participant(view.pid)
            if p is not None:
                p.handle_events(view, rest)

    def _hello(self, view: ClientView, ev: BrowserEvent) -> None:
        self._leave(view)  # a tab that says hello again (for another id) leaves the first one
        self._gate.greeted(self._connection(view.client_id))
        view.info = {k: ev.data.get(k) for k in ("w", "h", "touch", "fine", "vis", "foc", "nav")}
        verdict = self._gate.judge(str(ev.data.get("q", "")))
        if verdict.identity is None or verdict.identity != view.identity:
            # not who the handshake named (a crafted hello, or a tab the gate did not let in)
            view.role = "invalid"
            title, text = ("This link is not valid", "Please check that you opened the link you were given.")
            if verdict.page is not None:
                title, text = verdict.page[2], verdict.page[3]
            view.set_page(pages.message_body(title, text), page_id="invalid")
        elif verdict.identity.role == "experimenter":
            self.experimenter.open(view)
        else:
            self._attach(view, verdict.arrival)

    def _leave(self, view: ClientView) -> None:
        if view.role == "participant" and view.pid is not None:
            p = self.participant(view.pid)
            if p is not None:
                p.detach(view, "disconnected")
        view.role, view.pid = "unknown", None

    def _pid_problem(self, pid: str) -> str:
        """Why ``pid`` cannot be used ("" when it can)."""
        return self._gate.pid_problem(pid)

    def _ui(self, view: ClientView, ev: BrowserEvent) -> None:
        if ev.data.get("r") == "exp":
            self.experimenter.handle(view, ev.data)

    def _attach(self, view: ClientView, who: Arrival) -> None:
        pid = who.pid
        url = None
        with self._lock:
            p = self._participants.get(pid)
            resumed = p is not None
            live = p is not None and p.connected and p.tab.view is not view
            if live and p.secret is not None and not hmac.compare_digest((who.secret or "").encode(), p.secret.encode()):
                view.role = "refused"
                self.registry.update(pid, note="a second tab without this session's secret was refused")
                view.set_page(
                    pages.message_body(
                        "Already open",
                        "This session is open in another window right now. Please go back to that window. "
                        "If you opened the study from your own link or your platform, use that same link.",
                    ),
                    page_id="refused",
                )
                return
            if p is None:
                p = BrowserParticipant(pid, registry=self.registry, title=self.title, **self.participant_options)
                self._participants[pid] = p
            if self.links == "typed":
                if p.secret is None:
                    p.secret = secrets.token_urlsafe(16)  # the typed session's secret, kept in the tab's URL
                url = link_query(pid, p.secret)
            elif who.secret and (p.secret is None or not live):
                p.secret = who.secret
            if who.ids:
                p.ids = dict(who.ids)
            old = next((v for v in self._views.values() if v is not view and v.role == "participant" and v.pid == pid), None)
            view.role, view.pid = "participant", pid
        if old is not None:
            p.detach(old, "replaced")
            old.role = "replaced"
            old.set_page(pages.message_body("Opened elsewhere", "This session continues in another window."), page_id="replaced")
        if url:
            view.url = url
        if p.page_id is None:
            p.show_message("The study will start in a moment.", title="Welcome")
        p.attach(view)
        with self._cond:
            self._cond.notify_all()
        for cb in list(self._callbacks):
            threading.Thread(target=self._call, args=(cb, p, resumed), name=f"ase-on-participant-{pid}", daemon=True).start()

    @staticmethod
    def _call(cb: ParticipantCallback, p: BrowserParticipant, resumed: bool) -> None:
        try:
            cb(p, resumed)
        except Exception:  # a broken callback must not pass silently
            traceback.print_exc()

    # -- experimenter -----------------------------------------------------------------------
    def _apply_command(self, pid: str, command: str) -> None:
        p = self.participant(pid)
        if p is None:
            return
        p.tab.control(command)

    def _experimenter_views(self) -> list[ClientView]:
        with self._lock:
            return [v for v in self._views.values() if v.role == "experimenter"]


def _drop_queued(pool) -> None:
    """Cancel every task still queued in a `ThreadPoolExecutor` (the running ones finish),
    leaving it open: viser's teardown still submits its disconnect callbacks to it."""
    import queue

    work = getattr(pool, "_work_queue", None)
    if work is None:
        return
    while True:
        try:
            item = work.get_nowait()
        except queue.Empty:
            return
        if item is not None:
            item.future.cancel()
        else:
            work.put(None)  # a worker's wake-up to exit: keep it
            return
