"""A tab for in-process tests: it records what a participant's tab is sent (the page ids, their
bodies and task keys, the frame ids), where a `study_app.web.view.ClientView` would draw them.
``info`` is what the tab said in its hello (``nav``: how the page was reached)."""

from __future__ import annotations


class RecordingView:
    def __init__(self, nav: str | None = None):
        self.info: dict = {"nav": nav} if nav else {}
        self.pages: list[str] = []
        self.bodies: list[str] = []
        self.frames: list[int] = []
        self.keys: tuple = ()

    def set_header(self, *args, **kwargs) -> None:
        pass

    def set_page(self, body, *, keys=(), url=None, page_id="", dwell_ms=0, go=None) -> None:
        self.pages.append(page_id)
        self.bodies.append(body)
        self.keys = keys

    def push_frame(self, url, fid, status=None, speech=None) -> None:
        self.frames.append(fid)

    def push_probe(self, url, probe_id) -> None:
        pass
