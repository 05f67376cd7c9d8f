"""`ase-study serve`: a protocol, its store and the browser server, wired together.

`StudyApp` only builds the pieces and starts and stops them; each owns its job and its
thread where it has one:

- `study_app.serving.server.StudyServer`: the viser server, its tabs and the experimenter's page;
- `study_app.serving.sessions_host.SessionsHost`: the participants' sessions, one thread per pid
  (admission, reattaching tabs, the grace period, the experimenter's commands);
- `study_app.serving.preparation.Preparation`: the domain's one-off preparation;
- `study_app.serving.fit_progress.FitProgress`: the retrainer's fits as people see them;
- `study_app.serving.status_feed.StatusFeed`: what the experimenter's page reads from the store;
- `study_app.serving.experimenter.ExperimenterDesk`: downloads, the report, the belief view;
- `study_app.serving.lifetime.Lifetime`: closing, the store's vanishing (``watch_s``), and a
  database away for a while (``db_outage_limit_s``).
"""

from __future__ import annotations

import errno
import json
import signal
import socket
import sys
import time
from pathlib import Path

from sessions.protocol import parse_protocol, read_protocol_text
from sessions.run.runner import Study
from sessions.store import Store, StoreError
from study_app.serving.capacity import Capacity, default_max_participants, step_cost, usable_cores
from study_app.serving.experimenter import ExperimenterDesk
from study_app.serving.fit_progress import FitProgress
from study_app.serving.life_events import LifeEvents
from study_app.serving.lifetime import Lifetime, log
from study_app.serving.preparation import Preparation
from study_app.serving.server import StudyServer
from study_app.serving.sessions_host import FINISHED_TEXT, FINISHED_TITLE, USED_TEXT, USED_TITLE, SessionsHost
from study_app.serving.status_feed import StatusFeed
from study_app.web.links import LinkSigner

__all__ = [
    "FINISHED_TEXT",
    "FINISHED_TITLE",
    "USED_TEXT",
    "USED_TITLE",
    "StudyApp",
    "check_can_listen",
    "is_loopback",
    "log",
    "serve_forever",
    "wait_prepared",
]


class StudyApp:
    """``watch_s``: how often the store's file is checked (`Store.check_file`); a vanished
    or replaced database stops the study: every session ends, the experimenter's page says
    why, and `serve_forever` raises the error (``ase-study serve`` exits non-zero).

    ``db_outage_limit_s``: how long the study waits for a database that went away (a
    PostgreSQL server restarting): participants are paused meanwhile and go on when it is
    back; past the limit the study stops as for a vanished file. A full disk is waited out
    (nobody new is admitted) until space is freed.

    ``max_participants``: at most this many sessions at once (None: the default for the
    domain's measured cost and this machine's cores, `capacity.default_max_participants`)."""

    def __init__(
        self,
        protocol_path: str | Path,
        db: str | Path,
        *,
        host: str = "127.0.0.1",
        port: int = 0,
        token: str | None = None,
        require_start: bool = False,
        reconnect_grace_s: float = 60.0,
        participant_options: dict | None = None,
        watch_s: float = 2.0,
        public_url: str | None = None,
        trust_proxy: bool = False,
        connections_per_address: int = 8,
        db_outage_limit_s: float = 120.0,
        max_participants: int | None = None,
    ):
        path = Path(protocol_path)
        text = read_protocol_text(path)
        self.protocol = parse_protocol(text, path)
        check_can_listen(host, port)  # before the store: a failed start leaves no database behind
        self.host = host
        self._connections_per_address = connections_per_address  # study_app.web.gate's cap
        self.store = Store(db)
        self.store.wait_out(db_outage_limit_s)
        try:
            self.study = Study(self.protocol, self.store, text)
            self.life = LifeEvents(self.store, self.study.study_id)  # reloads, takeovers, hidden time, ...
            options = {"reconnect_grace_s": reconnect_grace_s, "on_event": self.life.record, **(participant_options or {})}
            self.server = self._server(host, port, token, require_start, options)
            self.server.public_url = public_url
            self.server.trusted_proxy = trust_proxy  # X-Forwarded-For names the client (study_app.web.gate)
        except BaseException:
            if hasattr(self, "life"):
                self.life.stop(0)
            self.store.close()
            self.store.discard()
            raise
        if port and self.server.port != port:  # viser moves to the next free port silently
            taken = self.server.port
            self.server.stop()
            self.life.stop(0)
            self.store.close()
            self.store.discard()
            raise OSError(f"--port {port} is already in use (the next free one would be {taken}); choose another with --port")
        self.registry = registry = self.server.registry
        self.lifetime = Lifetime(registry)
        self.desk = ExperimenterDesk(self.study, registry)
        self.preparation = Preparation(self.study, self.protocol.options, registry, self.lifetime, self.server.participants)
        self.fits = FitProgress(self.store, self.study.study_id, registry, self.lifetime, self.server.participant)
        self.capacity = self._capacity(max_participants)
        self.sessions = SessionsHost(
            self.study,
            registry,
            self.lifetime,
            self.preparation,
            self.desk,
            self.server.participant,
            require_start=require_start,
            capacity=self.capacity,
        )
        self.feed = StatusFeed(self.study, registry, self.lifetime, self.sessions.local_pids)
        registry.on_command(self.sessions.on_command)
        self.desk.attach()
        self.study.retrainer.listeners.append(self.fits.on_event)
        for v in self.store.read.model_versions(self.study.study_id):
            registry.add_params(v["id"], json.loads(v["params"]), note=f"{len(json.loads(v['trained_on']))} episodes")
        self.fits.start()
        self.preparation.start()
        self.lifetime.watch_store(self.store, watch_s)
        self.feed.start()
        self.capacity.watch(self.lifetime.closed)
        self.server.on_participant(self.sessions.on_participant)

    def _capacity(self, max_participants: int | None) -> Capacity:
        domain, controls = self.protocol.domain, self.study.plugin.controls
        rate = controls.rate_hz if controls.realtime else None
        if max_participants is None:
            cores = usable_cores()
            max_participants = default_max_participants(domain, rate, cores)
            cost = step_cost(domain)
            basis = f"the default for {domain} on {cores} cores: {cost.cpu_ms:g} ms of server CPU per step"
        else:
            basis = "--max-participants"
        return Capacity(max_participants, self.server.participants, self.registry, basis=basis)

    def _server(self, host: str, port: int, token: str | None, require_start: bool, options: dict) -> StudyServer:
        proto = self.protocol
        return StudyServer(
            host,
            port,
            title=proto.title,
            token=token,
            participant_options=options,
            pid_allowed=proto.allows,
            links=proto.links,
            signer=LinkSigner(self.store.link_key(self.study.study_id), proto.name),
            experimenter_title=f"{proto.name}: experimenter" + (f" ({proto.description})" if proto.description else ""),
            show_start=require_start,
            max_per_address=self._connections_per_address,
        )

    # -- what callers read ----------------------------------------------------------------
    @property
    def errors(self) -> list[BaseException]:
        """Errors the sessions or the preparation met (each also printed with its traceback)."""
        return self.lifetime.errors

    @property
    def fatal(self) -> StoreError | None:
        """The store's vanishing (or a database away past the limit), once it stopped the study."""
        return self.lifetime.fatal

    def wait_ready(self, timeout: float | None = None) -> bool:
        return self.preparation.wait(timeout)

    def summary(self) -> dict | None:
        return self.feed.summary()

    # -- lifetime -----------------------------------------------------------------
    def print_urls(self, file=None) -> None:
        file = file or sys.stdout
        print(f"study {self.protocol.name!r} ({self.protocol.domain}), data in {self.store.path}", file=file)
        self.server.print_urls(file=file)
        log(f"admitting at most {self.capacity.max_participants} participants at once ({self.capacity.basis})")
        if not is_loopback(self.host):
            print(
                f"ase-study serve: warning: --host {self.host} serves plain HTTP to other machines: links, the "
                "experimenter token and every answer cross the network unencrypted. Serve behind TLS (a reverse "
                'proxy such as Caddy or nginx on this machine, --host 127.0.0.1; see the README, "Serving beyond '
                'this machine").',
                file=sys.stderr,
                flush=True,
            )

    def close(self, timeout_s: float = 3.0) -> None:
        """Stop within seconds whatever the backlog: stop accepting and close every
        connection (what they sent that is still queued is dropped), end every session (up
        to ``timeout_s`` for their last writes; each episode in progress is kept as aborted),
        drop the queued fits, close the store."""
        self.lifetime.close()
        self.server.stop()
        self.sessions.stop(timeout_s)
        self.life.stop(timeout_s)
        self.study.retrainer.shutdown(wait=False)
        self.store.close()

    def __enter__(self) -> StudyApp:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def is_loopback(host: str) -> bool:
    """Whether ``host`` names only this machine (127.0.0.0/8, ::1, localhost)."""
    import ipaddress

    try:
        addrs = {info[4][0] for info in socket.getaddrinfo(host, None)}
        return bool(addrs) and all(ipaddress.ip_address(a.split("%")[0]).is_loopback for a in addrs)
    except (socket.gaierror, ValueError):
        return False


def check_can_listen(host: str, port: int) -> None:
    """Refuse, before anything starts, a host that is not an address of this machine or a
    port that is taken (viser would hang, or move to another port silently)."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise OSError(f"--host {host}: not a known host name or address ({exc.strerror})") from None
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise OSError(f"--port {port} is already in use on {host}; choose another with --port") from None
            raise OSError(
                f"--host {host}: cannot listen on {host}:{port} ({exc.strerror}); use an address of this machine, e.g. 127.0.0.1 or 0.0.0.0"
            ) from None


def wait_prepared(app: StudyApp, poll_s: float = 0.5) -> None:
    """Until the domain is prepared (its progress is logged meanwhile) or the study stopped."""
    if app.wait_ready(poll_s):
        return
    log(f"preparing {app.protocol.domain} before admitting participants; the links follow when it is done")
    while not app.wait_ready(poll_s) and app.fatal is None:
        pass


def serve_forever(app: StudyApp, *, prepare_first: bool = True) -> None:
    """Serve until Ctrl-C or SIGTERM; every step is already stored, so stopping loses nothing.
    ``prepare_first``: the participant links are printed only once the domain is prepared
    (e.g. MNIST's networks trained), so nobody is admitted to a long wait; progress goes to
    the terminal meanwhile."""

    def _terminate(signum, frame):
        raise KeyboardInterrupt

    # both set here: a process started in the background by a non-interactive shell (nohup,
    # `cmd &`, many CI runners) inherits SIGINT ignored, and Ctrl-C would not stop it
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, _terminate)
    try:
        if prepare_first:
            wait_prepared(app)
        app.print_urls()
        while app.fatal is None:
            time.sleep(0.5)
    except KeyboardInterrupt:
        log("stopping; every step so far is stored")
    finally:
        t0 = time.monotonic()
        app.close()
        log(f"stopped in {time.monotonic() - t0:.1f} s")
    if app.fatal is not None:
        raise app.fatal
