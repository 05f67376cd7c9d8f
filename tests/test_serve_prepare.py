"""A study server runs the domain's one-off preparation (MNIST: training on first use) in
the background and shows its progress to the experimenter; no browser needed."""

import threading
from pathlib import Path

from study_app.serving.app import StudyApp

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


def test_preparation_progress_reaches_the_experimenter_view(tmp_path, monkeypatch):
    from domains.gridnav.plugin import GridNavPlugin

    release, calls = threading.Event(), []

    def prepare(self, options, progress):
        calls.append(options.dyn_smoothing)
        progress(0.5, "training the encoder")
        release.wait(10)

    monkeypatch.setattr(GridNavPlugin, "prepare", prepare)
    app = StudyApp(SMALL, tmp_path / "s.sqlite", port=0)
    try:
        for _ in range(100):
            if app.registry.training.fraction == 0.5:
                break
            threading.Event().wait(0.02)
        assert app.registry.training.fraction == 0.5
        assert "training the encoder" in app.registry.training.label
        assert not app.wait_ready(0.1)  # participants would be waiting now
        release.set()
        assert app.wait_ready(5)
        assert app.registry.training.fraction is None
        assert calls == [0.1]
    finally:
        app.close()
