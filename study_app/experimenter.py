"""`ExperimenterDesk`: what the experimenter's page asks of the study (no thread of its own).

Its download (every table as CSV from one snapshot), its report (``ase-study analyze`` of
the real participants so far), both zipped in memory, and the belief view of the watched
participant (`on_show`, called from that participant's session at every step).
"""

from __future__ import annotations

import base64
import io
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
from PIL import Image

from assistant.divergence import belief_kl
from sessions.store.export import MANIFEST, write_tables
from study_app.status import StatusRegistry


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
            write_tables(self.store, Path(d))
            files = sorted(Path(d).iterdir(), key=lambda f: f.name == MANIFEST)
            for f in files:
                zf.write(f, arcname=f.name)
        return f"{self.name}-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    def report(self) -> tuple[str, bytes]:
        """The analysis report of the real participants so far (``ase-study analyze``), zipped."""
        from sessions.analysis.report import build_report
        from sessions.analysis.report_html import write_report
        from sessions.analysis.study import StudyAnalysis

        analysis = StudyAnalysis(self.store, self.name, simulated=False)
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
