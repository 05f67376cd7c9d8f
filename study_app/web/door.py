"""The door: what every HTTP request and websocket connection passes before viser sees it.

viser 1.1.1 builds its websockets server inside a closure (``WebsockServer._background_worker``)
with fixed options: 50 MiB messages, its own ``process_request``, its own handler. `viser_server`
(`study_app.web.client`) builds viser's server while ``websockets.asyncio.server.serve`` is
swapped for `Door.serve`, which starts the same server with three things of ours in front:

- ``process_request``: `Door.check_request` runs first on every HTTP request and websocket
  handshake (headers, origin, who may connect); viser's own handler serves files after it;
- ``max_size``: `Door.max_message` instead of viser's 50 MiB (a frame longer than this closes
  the connection before its payload is read);
- the connection handler: `Door.guard` wraps each connection before viser's handler runs
  (per-connection limits on what arrives).

A `Door` with no policies passes everything through; `study_app.serving.server.StudyServer`
gives its server the policies of a study. The swap lasts only while viser's server starts (under
`study_app.web.client`'s construction lock), so nothing else in the process is affected.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any

import websockets.asyncio.server

Handler = Callable[[Any], Any]

VISER_MAX_MESSAGE = 50 * 1024 * 1024
"""viser's own limit on an incoming message (what a door without a policy keeps)."""


class Door:
    """Policies in front of one viser server; each left out passes everything through.

    ``check_request(connection, request)``: a ``websockets`` ``Response`` to answer instead of
    viser (a refusal, a static page), or None to let viser serve it.
    ``on_response(connection, request, response)``: every response (viser's or
    ``check_request``'s) passes here before it is sent, e.g. to add security headers.
    ``guard(connection)``: called when a websocket connection is accepted, before viser's
    handler runs; it may wrap ``connection.recv``. ``closed(connection)``: when it ends.
    ``max_message``: the longest message a client may send, in bytes.
    """

    def __init__(
        self,
        *,
        check_request: Callable[[Any, Any], Any] | None = None,
        on_response: Callable[[Any, Any, Any], Any] | None = None,
        guard: Callable[[Any], None] | None = None,
        closed: Callable[[Any], None] | None = None,
        max_message: int = VISER_MAX_MESSAGE,
    ):
        self.check_request = check_request or (lambda connection, request: None)
        self.on_response = on_response or (lambda connection, request, response: response)
        self.guard = guard or (lambda connection: None)
        self.closed = closed or (lambda connection: None)
        self.max_message = max_message

    # -- how viser's server is started with these in front --------------------------------
    def _process_request(self, viser_process_request):
        def process_request(connection, request):
            response = self.check_request(connection, request)
            if response is None and viser_process_request is not None:
                response = viser_process_request(connection, request)
            return response

        return process_request

    def _handler(self, viser_handler: Handler) -> Handler:
        async def handler(connection):
            self.guard(connection)
            try:
                await viser_handler(connection)
            finally:
                self.closed(connection)

        return handler

    def _process_response(self):
        def process_response(connection, request, response):
            return self.on_response(connection, request, response)

        return process_response

    def serve(self, original):
        """``websockets.asyncio.server.serve`` with this door in front (see the module doc)."""

        def serve(handler, *args, process_request=None, max_size=None, **kwargs):
            kwargs.pop("process_response", None)
            return original(
                self._handler(handler),
                *args,
                process_request=self._process_request(process_request),
                process_response=self._process_response(),
                max_size=self.max_message,
                **kwargs,
            )

        return serve


_swap_lock = threading.Lock()


@contextlib.contextmanager
def installed(door: Door) -> Iterator[None]:
    """While viser's server starts: its ``serve`` call goes through ``door``."""
    with _swap_lock:
        original = websockets.asyncio.server.serve
        websockets.asyncio.server.serve = door.serve(original)
        try:
            yield
        finally:
            websockets.asyncio.server.serve = original
