"""`ase-study serve`: a protocol, its store and the browser server, wired together.

Every tab that says hello with a participant id gets a `SessionRunner` in a thread of its
own (one per pid). Closing the tab pauses the participant; coming back within
``reconnect_grace_s`` continues the very step that was waiting. After that the episode in
progress is kept, marked aborted, and the participant resumes on return at the first
unfinished episode of their schedule, as the protocol says (same seed or a fresh one).
"""

from __future__ import annotations

import io
import json
import signal
import sys
import tempfile
import threading
import time
import traceback
import zipfile
from pathlib import Path

from sessions.export import export_store
from sessions.protocol import load_protocol
from sessions.runner import SessionAborted, SessionControl, SessionRunner, Study
from sessions.store import ParticipantIdInUse, Store
from study_app.participant import ParticipantDisconnected
from study_app.server import StudyServer


class StudyApp:
    def __init__(self, protocol_path: str | Path, db: str | Path, *, host: str = "127.0.0.1", port: int = 0,
                 token: str | None = None, require_start: bool = False, reconnect_grace_s: float = 60.0,
                 participant_options: dict | None = None):
        path = Path(protocol_path)
        self.protocol = load_protocol(path)
        self.store = Store(db)
        self.study = Study(self.protocol, self.store, path.read_text(encoding="utf-8"))
        self.require_start = require_start
        options = {"reconnect_grace_s": reconnect_grace_s, **(participant_options or {})}
        self.server = StudyServer(host, port, title=self.protocol.description or self.protocol.name,
                                  token=token, participant_options=options)
        if port and self.server.port != port:  # viser moves to the next free port silently
            taken = self.server.port
            self.server.stop()
            self.store.close()
            raise OSError(f"port {port} is already in use (the next free one would be {taken}); choose another with --port")
        self.registry = self.server.registry
        self._lock = threading.Lock()
        self._sessions: dict[str, threading.Thread] = {}
        self._controls: dict[str, SessionControl] = {}
        self.errors: list[BaseException] = []
        self.registry.on_command(self._command)
        self.registry.set_download(self._download)
        self.study.retrainer.listeners.append(self._on_training)
        for v in self.store.model_versions(self.study.study_id):
            self.registry.add_params(v["id"], json.loads(v["params"]), note=f"{len(json.loads(v['trained_on']))} episodes")
        for p in self.store.participants(self.study.study_id):
            self.registry.update(p["pid"], state=p["status"], connection="offline")
        self._ready = threading.Event()
        threading.Thread(target=self._prepare, name="ase-prepare", daemon=True).start()
        self.server.on_participant(self._on_participant)

    def _prepare(self) -> None:
        """The domain's one-off work (e.g. MNIST trains its networks on first use), with its
        progress in the experimenter view; participants wait on a "please wait" page."""
        name = self.protocol.domain
        self.registry.set_training(0.0, f"preparing {name}")
        try:
            self.study.plugin.prepare(self.study.options(self.protocol.options),
                                      lambda fraction, stage: self.registry.set_training(fraction, f"preparing {name}: {stage}"))
            self.registry.set_training(None)
        except Exception as exc:  # the sessions will report it too; the server stays up
            self.errors.append(exc)
            traceback.print_exc()
            self.registry.set_training(None, f"preparing {name} failed: {type(exc).__name__}: {exc}")
        finally:
            self._ready.set()

    def wait_ready(self, timeout: float | None = None) -> bool:
        return self._ready.wait(timeout)

    # -- participants -------------------------------------------------------------
    def _on_participant(self, participant, resumed: bool) -> None:
        pid = participant.pid
        with self._lock:
            running = self._sessions.get(pid)
            if running is not None and running.is_alive():
                return  # the tab came back: the waiting call carries on
            control = SessionControl()
            self._controls[pid] = control
            thread = threading.Thread(target=self._run, args=(participant, control), name=f"ase-session-{pid}", daemon=True)
            self._sessions[pid] = thread
        thread.start()

    def _run(self, participant, control: SessionControl) -> None:
        pid = participant.pid
        try:
            runner = SessionRunner(self.study, pid, participant, realtime=True, control=control,
                                   on_status=self.registry.on_status)
        except ParticipantIdInUse as exc:
            participant.show_closing(f"{exc}. If you think this is a mistake, please tell the experimenter.",
                                     title="Already finished")
            return
        if runner.recovered:
            self.registry.update(pid, note=f"{runner.recovered} interrupted episode(s) kept as aborted")
        try:
            if not self._ready.is_set():
                participant.show_message("The study is being prepared and will start in a moment.", title="Please wait")
                self._ready.wait()
            if self.require_start:
                participant.show_message("Please wait: the experimenter will start the session.", title="Welcome")
                participant.wait_for_start()
            runner.run()
        except ParticipantDisconnected as exc:
            self.registry.update(pid, state="disconnected", note=str(exc))
        except SessionAborted:
            self.registry.update(pid, state="aborted")
            participant.show_closing("The experimenter has ended this session. Thank you.", title="Session ended")
        except Exception as exc:  # keep serving everyone else; the data up to here are stored
            self.errors.append(exc)
            traceback.print_exc()
            self.registry.update(pid, state="error", note=f"{type(exc).__name__}: {exc}")
            participant.show_message("Something went wrong. Please tell the experimenter.", title="Sorry")

    def _command(self, pid: str, command: str) -> None:
        control = self._controls.get(pid)
        if control is None:
            return
        {"pause": control.pause, "resume": control.resume, "abort": control.abort, "start": lambda: None}[command]()

    # -- experimenter -------------------------------------------------------------
    def _on_training(self, event: dict) -> None:
        if event["state"] == "started":
            self.registry.set_training(0.0, f"fitting the user model for {event['pid']} on {event['episodes']} episodes")
        elif event["state"] == "progress":
            self.registry.set_training(event["fraction"], f"fitting the user model for {event['pid']}: {event['stage']}")
        elif event["state"] == "finished":
            self.registry.set_training(None)
            self.registry.add_params(event["version"], event["params"], note=f"{event['pid']}, {event['seconds']:.1f} s")
        else:
            self.registry.set_training(None, f"fit for {event['pid']} failed (tried again on the next request): {event.get('error')}")

    def _download(self) -> tuple[str, bytes]:
        """Every table as CSV, zipped."""
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for f in export_store(self.store, d):
                zf.write(f, arcname=f.name)
        return f"{self.protocol.name}-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    # -- lifetime -----------------------------------------------------------------
    def print_urls(self, file=None) -> None:
        file = file or sys.stdout
        print(f"study {self.protocol.name!r} ({self.protocol.domain}), data in {self.store.path}", file=file)
        self.server.print_urls(file=file)

    def close(self) -> None:
        self.server.stop()
        for control in self._controls.values():
            control.abort()
        self.study.retrainer.shutdown()
        self.store.close()

    def __enter__(self) -> "StudyApp":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def serve_forever(app: StudyApp) -> None:
    """Serve until Ctrl-C or SIGTERM; every step is already stored, so stopping loses nothing."""

    def _terminate(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _terminate)
    app.print_urls()
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        print("stopping; every step so far is stored", file=sys.stderr)
    finally:
        app.close()
