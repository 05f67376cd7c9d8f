"""The experimenter's page, and what it asks of the study.

`ExperimenterPage` (held by `StudyServer`): the tabs opened with the experimenter's
token, drawn from the `StatusRegistry` and redrawn on each change by a thread of its own
(only when the page changed, so clicks are not lost), and their buttons: download, report,
watch a participant, and start, pause, resume, abort or resume a session (handed to
``registry.command``).

`ExperimenterDesk` (held by `StudyApp`, no thread): its download (every table as CSV
from one snapshot), its report (``ase-study analyze`` of the real participants so far),
both zipped in memory, and the belief view of the watched participant (`on_show`, called
from that participant's session at every step).
"""

from __future__ import annotations

import base64
import io
import tempfile
import threading
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

from assistant.divergence import belief_kl
from sessions.store.export import MANIFEST, write_tables
from study_app.participation.status import StatusRegistry
from study_app.web import pages
from study_app.web.view import ClientView


class ExperimenterPage:
    def __init__(
        self, registry: StatusRegistry, *, title: str, show_start: bool, views: Callable[[], list[ClientView]], refresh_s: float = 0.5
    ):
        """``views()``: the experimenter's tabs open now; ``show_start``: the Start buttons
        (only useful when sessions wait for them, ``--require-start``)."""
        self.registry = registry
        self.title = title
        self.show_start = show_start
        self.views = views
        self._refresh_s = refresh_s
        self._message: dict[int, str] = {}  # per tab: what its last download or report said
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._refresh_loop, name="ase-experimenter-refresh", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()

    def open(self, view: ClientView) -> None:
        """A tab gave the experimenter's token: it becomes the experimenter's page."""
        view.role = "experimenter"
        view.set_header(title=self.title)
        self.render(view)

    def close(self, view: ClientView) -> None:
        self._message.pop(view.client_id, None)

    def handle(self, view: ClientView, d: dict) -> None:
        """A click on the experimenter's page (``d``: the ui event's data)."""
        registry = self.registry
        action = d.get("a")
        if action in ("download", "report"):
            provider = registry.download if action == "download" else registry.report
            if provider is None:
                self._message[view.client_id] = "Nothing to download yet."
            else:
                try:
                    name, content = provider()
                    view.send_file(name, content)
                    self._message.pop(view.client_id, None)
                except Exception as exc:  # e.g. no finished episode to analyse yet
                    self._message[view.client_id] = f"Could not make the {action}: {exc}"
            self.render(view)
        elif action == "watch":
            pid = d.get("pid")
            registry.set_watched(pid if isinstance(pid, str) and pid else None)
        elif action in ("start", "pause", "resume", "abort", "unabort") and isinstance(d.get("pid"), str):
            status = registry.get(d["pid"])
            if status is not None and status.state == "finished":
                return  # a finished participant has nothing left to control
            if action == "start" and not self.show_start:
                return
            registry.command(d["pid"], action)

    def render(self, view: ClientView) -> None:
        registry = self.registry
        body = pages.experimenter_body(
            registry.snapshot(),
            registry.training,
            registry.param_history,
            download=registry.download is not None,
            show_start=self.show_start,
            message=self._message.get(view.client_id, ""),
            alert=registry.alert,
            capacity=registry.capacity,
            summary=registry.summary,
            report=registry.report is not None,
            belief=registry.belief,
            watched=registry.watched,
        )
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
            for v in self.views():
                try:
                    self.render(v)
                except Exception:  # a tab closing mid-render must not end the loop
                    pass
            time.sleep(self._refresh_s)


class ExperimenterDesk:
    def __init__(self, study, registry: StatusRegistry):
        self.study = study
        self.store = study.store
        self.name = study.protocol.name
        self.registry = registry

    def attach(self) -> None:
        """Offer the download and the report on the experimenter's page."""
        self.registry.set_download(self.download)
        self.registry.set_report(self.report)

    def download(self) -> tuple[str, bytes]:
        """Every table as CSV from one snapshot, zipped in memory, its manifest last."""
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            write_tables(self.store.read, Path(d))
            files = sorted(Path(d).iterdir(), key=lambda f: f.name == MANIFEST)
            for f in files:
                zf.write(f, arcname=f.name)
        return f"{self.name}-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    def report(self) -> tuple[str, bytes]:
        """The analysis report of the real participants so far (``ase-study analyze``), zipped."""
        from sessions.analysis.report import build_report
        from sessions.analysis.report_html import write_report
        from sessions.analysis.study import StudyAnalysis

        analysis = StudyAnalysis(self.store.read, self.name, simulated=False)
        if not analysis.episodes():
            raise ValueError("no finished episode of a real participant yet")
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            write_report(build_report(analysis), Path(d), analysis.study["protocol_yaml"])
            for f in sorted(Path(d).iterdir()):
                zf.write(f, arcname=f"report/{f.name}")
        return f"{self.name}-report-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    def on_show(self, pid: str, assistant, t: int, info: dict, options) -> None:
        """A participant's step, for the experimenter's belief view (only while someone
        watches this participant)."""
        registry = self.registry
        if registry.watched != pid:
            return
        condition = getattr(assistant, "name", "")
        kl = [] if t == 0 else list((registry.belief or {}).get("kl", []))
        beliefs = assistant.beliefs()
        image = None if beliefs is None else self.study.plugin.draw_beliefs(options, *beliefs, info)
        if image is None:
            why = "this condition keeps no beliefs" if beliefs is None else "this domain has no belief picture"
            registry.set_belief({"pid": pid, "t": t, "condition": condition, "png_b64": None, "kl": [], "note": f"{condition}: {why}."})
            return
        value = belief_kl(*beliefs)
        buf = io.BytesIO()
        Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buf, format="PNG")
        registry.set_belief(
            {
                "pid": pid,
                "t": t,
                "condition": condition,
                "png_b64": base64.b64encode(buf.getvalue()).decode("ascii"),
                "kl": kl + [value if np.isfinite(value) else None],
            }
        )
