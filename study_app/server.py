"""`StudyServer`: the viser server, its tabs, participants by pid, and the experimenter view.

Each tab gets a private `ClientView` on connect. Its first channel message ("hello")
carries the page's query string and decides what the tab becomes:

- ``?token=<experimenter token>`` (compared in constant time): the experimenter view; any
  other token: a page that says only that the link is not valid;
- ``?pid=<id>``: that participant's view (the same `BrowserParticipant` on every
  reconnect, so a new tab with the same pid resumes what was waiting);
- nothing: a form asking for the participant id (the id is then written into the URL, so a
  reload resumes too).

Nothing is ever created on ``server.gui`` or ``server.scene`` (both are shared by every
tab), so participants see nothing of one another or of the experimenter.
"""

from __future__ import annotations

import contextlib
import hmac
import io
import secrets
import threading
import time
import traceback
from typing import Callable
from urllib.parse import parse_qs, quote

import viser

from sessions.protocol import valid_pid
from study_app import pages
from study_app.keys import BrowserEvent
from study_app.participant import BrowserParticipant
from study_app.status import StatusRegistry
from study_app.view import ClientView


ParticipantCallback = Callable[[BrowserParticipant, bool], None]


class StudyServer:
    """Serve the study app on ``host:port`` (port 0: a free port; see ``.port``).

    ``on_participant(participant, resumed)`` is called whenever a tab identifies itself with
    a pid (``resumed``: the pid was seen before on this server), each time in a new thread of
    its own, so it may run the whole session right there. A tab that comes back while that
    session still waits in a call (within ``reconnect_grace_s``) triggers it again: check
    whether a session for the pid is already running.
    ``participant_options`` are passed to every new `BrowserParticipant`.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, *, title: str = "ASE study",
                 token: str | None = None, registry: StatusRegistry | None = None,
                 on_participant: ParticipantCallback | None = None,
                 participant_options: dict | None = None, refresh_s: float = 0.5,
                 pid_allowed: Callable[[str], bool] | None = None):
        """``pid_allowed``: the ids this study accepts (default: any well-formed id)."""
        self.title = title
        self.pid_allowed = pid_allowed
        self.token = token or secrets.token_urlsafe(18)
        self.registry = registry or StatusRegistry()
        self.participant_options = dict(participant_options or {})
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._views: dict[int, ClientView] = {}
        self._participants: dict[str, BrowserParticipant] = {}
        self._callbacks: list[ParticipantCallback] = [on_participant] if on_participant else []
        self._exp_message: dict[int, str] = {}
        self._stop = threading.Event()
        self.registry.on_command(self._apply_command)
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints its own banner; we print ours
            self._server = viser.ViserServer(host=host, port=port, verbose=False)
        self._server.gui.configure_theme(show_logo=False, show_share_button=False, dark_mode=False)
        self._server.on_client_connect(self._on_connect)
        self._server.on_client_disconnect(self._on_disconnect)
        self._refresh_s = refresh_s
        self._refresher = threading.Thread(target=self._refresh_loop, name="ase-experimenter-refresh", daemon=True)
        self._refresher.start()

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

    def participant_url(self, pid: str | None = None) -> str:
        return self.url + (f"?pid={quote(pid)}" if pid else "")

    @property
    def experimenter_url(self) -> str:
        return self.url + f"?token={quote(self.token)}"

    def print_urls(self, file=None) -> None:
        print(f"participants: {self.participant_url()}  (or {self.participant_url('P01')})", file=file)
        print(f"experimenter: {self.experimenter_url}", file=file, flush=True)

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
        self._stop.set()
        with contextlib.redirect_stdout(io.StringIO()):
            self._server.stop()

    def __enter__(self) -> "StudyServer":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- tabs -------------------------------------------------------------------------------
    def _on_connect(self, client) -> None:
        view = ClientView(client, self.title, self._on_events)
        with self._lock:
            self._views[client.client_id] = view

    def _on_disconnect(self, client) -> None:
        with self._lock:
            view = self._views.pop(client.client_id, None)
            self._exp_message.pop(client.client_id, None)
        if view is None:
            return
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
            elif isinstance(ev, BrowserEvent) and ev.kind == "ui" and view.role in ("pending", "experimenter"):
                self._ui(view, ev)
            else:
                rest.append(ev)
        if rest and view.role == "participant" and view.pid is not None:
            p = self.participant(view.pid)
            if p is not None:
                p.handle_events(view, rest)

    def _hello(self, view: ClientView, ev: BrowserEvent) -> None:
        q = parse_qs(str(ev.data.get("q", "")).lstrip("?"))
        token = q.get("token", [None])[0]
        pid = q.get("pid", [None])[0]
        if token is not None:
            if hmac.compare_digest(token.encode("utf-8"), self.token.encode("utf-8")):
                view.role = "experimenter"
                view.set_header(title=f"{self.title}: experimenter")
                self._render_experimenter(view)
            else:
                view.role = "invalid"
                view.set_page(pages.message_body("Not found", "This link is not valid."), page_id="invalid")
            return
        problem = self._pid_problem(pid) if pid is not None else ""
        if pid is not None and not problem:
            self._attach(view, pid)
        else:
            view.role = "pending"
            view.set_page(pages.pid_body(problem), page_id="pid")

    def _pid_problem(self, pid: str) -> str:
        """Why ``pid`` cannot be used ("" when it can)."""
        if not valid_pid(pid):  # the whole string: "P01\n" is not "P01"
            return "That is not a valid participant ID (letters, digits, - _ . only)."
        if self.pid_allowed is not None and not self.pid_allowed(pid):
            return "That participant ID is not on this study's list. Please check it, or ask the experimenter."
        return ""

    def _ui(self, view: ClientView, ev: BrowserEvent) -> None:
        d = ev.data
        if view.role == "pending" and d.get("r") == "pid":
            pid = str(d.get("v", "")).strip()
            problem = self._pid_problem(pid)
            if not problem:
                self._attach(view, pid, url=f"?pid={quote(pid)}")
            else:
                view.set_page(pages.pid_body(problem), page_id="pid")
        elif view.role == "experimenter" and d.get("r") == "exp":
            action = d.get("a")
            if action in ("download", "report"):
                provider = self.registry.download if action == "download" else self.registry.report
                if provider is None:
                    self._exp_message[view.client_id] = "Nothing to download yet."
                else:
                    try:
                        name, content = provider()
                        view.send_file(name, content)
                        self._exp_message.pop(view.client_id, None)
                    except Exception as exc:  # e.g. no finished episode to analyse yet
                        self._exp_message[view.client_id] = f"Could not make the {action}: {exc}"
                self._render_experimenter(view)
            elif action == "watch":
                pid = d.get("pid")
                self.registry.set_watched(pid if isinstance(pid, str) and pid else None)
            elif action in ("start", "pause", "resume", "abort") and isinstance(d.get("pid"), str):
                self.registry.command(d["pid"], action)

    def _attach(self, view: ClientView, pid: str, url: str | None = None) -> None:
        with self._lock:
            p = self._participants.get(pid)
            resumed = p is not None
            if p is None:
                p = BrowserParticipant(pid, registry=self.registry, title=self.title, **self.participant_options)
                self._participants[pid] = p
            old = next((v for v in self._views.values()
                        if v is not view and v.role == "participant" and v.pid == pid), None)
            view.role, view.pid = "participant", pid
        if old is not None:
            p.detach(old, "replaced")
            old.role = "replaced"
            old.set_page(pages.message_body("Opened elsewhere", "This session continues in another window."),
                         page_id="replaced")
        if url:
            view.url = url
        if p.page_id is None:
            p.show_message("The study will start in a moment.", title="Welcome")
        p.attach(view)
        with self._cond:
            self._cond.notify_all()
        for cb in list(self._callbacks):
            threading.Thread(target=self._call, args=(cb, p, resumed), name=f"ase-on-participant-{pid}",
                             daemon=True).start()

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
        {"start": p.start, "pause": p.pause, "resume": p.resume, "abort": p.abort}[command]()

    def _render_experimenter(self, view: ClientView) -> None:
        body = pages.experimenter_body(self.registry.snapshot(), self.registry.training,
                                       self.registry.param_history, download=self.registry.download is not None,
                                       message=self._exp_message.get(view.client_id, ""), alert=self.registry.alert,
                                       summary=self.registry.summary, report=self.registry.report is not None,
                                       belief=self.registry.belief, watched=self.registry.watched)
        if body != getattr(view, "last_body", None):  # re-render only on change: clicks are not lost
            view.last_body = body
            view.set_page(body, page_id="experimenter")

    def _refresh_loop(self) -> None:
        seen = -1
        while not self._stop.is_set():
            version = self.registry.wait_for_change(seen, timeout=1.0)
            if version == seen:
                continue
            seen = version
            with self._lock:
                views = [v for v in self._views.values() if v.role == "experimenter"]
            for v in views:
                try:
                    self._render_experimenter(v)
                except Exception:  # a tab closing mid-render must not end the loop
                    pass
            time.sleep(self._refresh_s)
