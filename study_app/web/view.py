"""One browser tab: its channel and its four private layers (style, header, page, frame).

Everything is created on ``client.gui``, so no other tab ever receives it. A ``ClientView``
only draws; what is drawn is decided by the participant or experimenter it belongs to.
Writes after a disconnect are skipped (viser would only warn).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence

from study_app.web import pages
from study_app.web.keys import Channel, Event, frame_html, probe_html

BUILD_WAIT_S = 10.0
"""How long a tab's first events wait for its view's layers to be created."""


class ClientView:
    def __init__(self, client, title: str, handler: Callable[[ClientView, list[Event]], None], identity=None):
        """``identity``: who the tab's websocket named at its handshake (`study_app.web.gate.Identity`)."""
        self.client = client
        self.client_id = client.client_id
        self.title = title
        self.role = "unknown"  # unknown, participant, experimenter, invalid, refused, replaced
        self.pid: str | None = None
        self.identity = identity  # set before the first event can arrive: the hello is checked against it
        self.connected = True
        self.url: str | None = None  # replaceState'd into every page (a typed-in pid survives a reload)
        self.info: dict = {}  # what the tab said in its hello: window size, touch-only, pointer
        self._lock = threading.RLock()
        self._frame_count = 0
        # The tab says hello as soon as the page layer reaches it, which can be before
        # ``add_html`` has returned here: its events wait until every layer exists (else
        # the hello's first page is lost and no session starts for the tab).
        built = threading.Event()
        gui = client.gui
        self.channel = Channel(gui, lambda events: (built.wait(BUILD_WAIT_S), handler(self, events)))
        self.nonce = self.channel.nonce
        self._base = gui.add_html(pages.base_html(self.nonce, title))
        self._header = gui.add_html(pages.header_html(title))
        self._page = gui.add_html(pages.page(self.nonce, 0, pages.message_body("Connecting", "One moment, please.")))
        self._frame = gui.add_html("")
        built.set()

    @property
    def ack(self) -> int:
        return self.channel.last_seq

    def set_header(self, done: int | None = None, total: int | None = None, label: str = "", title: str | None = None) -> None:
        with self._lock:
            if self.connected:
                self._header.content = pages.header_html(title or self.title, done, total, label)

    def set_page(
        self,
        body: str,
        *,
        keys: Sequence[str] = (),
        url: str | None = None,
        page_id: str = "",
        dwell_ms: int = 0,
        go: tuple[str, float] | None = None,
    ) -> None:
        """``go``: (URL, seconds): the browser is sent to URL after that long (crowdsourcing)."""
        with self._lock:
            if self.connected:
                self._page.content = pages.page(
                    self.nonce, self.ack, body, keys=keys, url=url or self.url, page_id=page_id, dwell_ms=dwell_ms, go=go
                )
                self.client.flush()

    def push_probe(self, data_url: str, probe_id: int) -> None:
        """A screening frame: the browser answers it (``pong``) as soon as it is shown."""
        with self._lock:
            if self.connected:
                self._frame.content = probe_html(data_url, probe_id, self.ack)
                self.client.flush()

    def push_frame(self, data_url: str, frame_id: int, status: str | None, speech: str | None = None) -> None:
        with self._lock:
            if self.connected:
                self._frame.content = frame_html(data_url, frame_id, self.ack, status, speech)
                self.client.flush()

    def send_file(self, filename: str, content: bytes) -> None:
        with self._lock:
            if self.connected:
                self.client.send_file_download(filename, content, save_immediately=True)

    def close(self) -> None:
        with self._lock:
            self.connected = False
