"""viser's browser client, served so that a page connects only to its own server.

viser's client reads ``?websocket=`` (and connects there instead of to the server that
served the page) and ``?playbackPath=`` (and plays a recording fetched from there):
``http://HOST:PORT/?pid=P07&websocket=ws://elsewhere`` would run another server's page
on the study's address. Two guards, in a copy of viser's ``index.html`` served instead of
the installed one:

1. ``static/url_guard.js`` at the top of ``<head>``: every query parameter but ours
   (`study_app.web.links.KEPT_PARAMS`) is removed before the client boots;
2. a Content-Security-Policy ``connect-src 'self' data:``: the browser itself refuses any
   websocket or fetch to another origin, whatever the client was told.

The guard also gives the page's websocket the page's query (who the tab is), which
`study_app.web.gate` checks before viser accepts the connection.

The study's own browser side goes into the same ``<head>``: ``static/study.js`` (the
channel, keys, frames; `study_app.web.keys`) and ``static/study.css``.

viser 1.1.1 gives no option for its HTTP root, so `viser_server` builds the server with
`WebsockServer` swapped for a subclass that serves from the patched copy (under a lock,
for the few lines that construct it). viser is pinned; ``tests/browser/test_links_security``
checks that a second server sees no client.

Also raised here: websockets' request-line limit (8 KiB), past which it drops the
connection without a response (Chromium's error page for a long ``?pid=``); at 64 KiB
the page loads and says the link is not valid.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import tempfile
import threading
from pathlib import Path

import viser
import viser.infra
import websockets.http11

from study_app.web import viser_events
from study_app.web.assets import static_text
from study_app.web.door import Door, installed
from study_app.web.keys import study_js
from study_app.web.links import KEPT_PARAMS

CSP = "connect-src 'self' data:; base-uri 'none'; form-action 'self'; object-src 'none'"
"""The page's policy, in its ``<meta>`` (`study_app.web.gate` also sends it as a header, with
what a ``<meta>`` cannot say). ``data:`` in connect-src: viser's client fetches its own inlined
WebAssembly and images from ``data:`` URLs; nothing is fetched from another origin."""
MAX_REQUEST_LINE = 64 << 10

_build_lock = threading.Lock()
_build_dir: Path | None = None


def guarded_index(original: str) -> str:
    """viser's index.html with the CSP and the URL guard first in ``<head>``."""
    guard = static_text("url_guard.js").replace("__KEEP__", json.dumps(list(KEPT_PARAMS)))
    head = (
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">'
        f"<script>{guard}</script><script>{study_js()}</script><style>{static_text('study.css')}</style>"
    )
    if "<head>" not in original:
        raise RuntimeError("viser's index.html has no <head>; the URL guard cannot be installed (viser changed?)")
    return original.replace("<head>", "<head>" + head, 1)


def build_dir() -> Path:
    """A copy of viser's client build with the guarded index.html (made once per process)."""
    global _build_dir
    with _build_lock:
        if _build_dir is None or not (_build_dir / "index.html").is_file():
            src = Path(viser.__file__).resolve().parent / "client" / "build"
            out = Path(tempfile.mkdtemp(prefix="ase-viser-client-"))
            for f in src.iterdir():
                if f.name != "index.html":
                    (shutil.copytree if f.is_dir() else shutil.copy2)(f, out / f.name)
            (out / "index.html").write_text(guarded_index((src / "index.html").read_text(encoding="utf-8")), encoding="utf-8")
            _build_dir = out
        return _build_dir


class _GuardedWebsockServer(viser.infra.WebsockServer):
    def __init__(self, *args, http_server_root=None, **kwargs):
        super().__init__(*args, http_server_root=build_dir(), **kwargs)


_construct_lock = threading.Lock()


def viser_server(host: str, port: int, door: Door | None = None) -> viser.ViserServer:
    """A `viser.ViserServer` whose pages connect only to itself (see the module doc), with
    ``door``'s policies in front of every request and connection (`study_app.web.door`)."""
    if websockets.http11.MAX_LINE_LENGTH < MAX_REQUEST_LINE:
        websockets.http11.MAX_LINE_LENGTH = MAX_REQUEST_LINE
    build_dir()
    viser_events.install()  # frames are pushed from the stepping threads (see study_app.web.viser_events)
    with _construct_lock:
        original = viser.infra.WebsockServer
        viser.infra.WebsockServer = _GuardedWebsockServer
        try:
            with installed(door or Door()), contextlib.redirect_stdout(io.StringIO()):  # viser prints its banner; we print ours
                return viser.ViserServer(host=host, port=port, verbose=False)
        finally:
            viser.infra.WebsockServer = original
