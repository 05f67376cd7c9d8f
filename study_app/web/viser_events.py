"""viser's message wake-up, made safe to call from the stepping threads.

viser 1.1.1's ``AsyncMessageBuffer.push`` (every write to a GUI handle: each frame) calls
``message_event.set()`` on an ``asyncio.Event`` directly from the calling thread, and
again through ``call_soon_threadsafe``. ``asyncio.Event`` is not thread-safe: the direct
call walks the event's waiters while the event loop adds or removes the one the client's
sender is parked on. With four Car Racing participants at 20 frames/s each this raised
``RuntimeError: deque mutated during iteration`` in a participant's ``act`` (measured with
``benchmarks/bench_carracing_browser.py``), and it can leave the event set with its
waiter never woken, after which every later ``set()`` is a no-op: that tab receives
nothing more and the session hangs.

`install` gives every message buffer created after it an event whose ``set()`` from any
thread but the buffer's event loop is handed to that loop (``call_soon_threadsafe``),
which viser does right after anyway, so nothing is lost and no message waits longer
(the sender reads the buffer, not the event). viser is pinned; ``tests/test_viser_events``
checks that a buffer gets the safe event.
"""

from __future__ import annotations

import asyncio
import threading

from viser.infra._async_message_buffer import AsyncMessageBuffer

_lock = threading.Lock()
_installed = False


class LoopSafeEvent(asyncio.Event):
    """An ``asyncio.Event`` bound to ``loop``; ``set()`` off that loop is scheduled on it."""

    def __init__(self, loop: asyncio.AbstractEventLoop):
        super().__init__()
        self._owner_loop = loop

    def set(self) -> None:
        try:
            running = asyncio.get_running_loop()
        except RuntimeError:
            running = None
        if running is self._owner_loop:
            super().set()
            return
        try:
            self._owner_loop.call_soon_threadsafe(super().set)
        except RuntimeError:  # the loop is closed (server stopped): nobody waits
            pass


def install() -> None:
    """Every `AsyncMessageBuffer` made from now on wakes its sender safely (idempotent)."""
    global _installed
    with _lock:
        if _installed:
            return
        original = AsyncMessageBuffer.__init__

        def __init__(self, *args, **kwargs):
            original(self, *args, **kwargs)
            self.message_event = LoopSafeEvent(self.event_loop)

        AsyncMessageBuffer.__init__ = __init__
        _installed = True
