"""viser's message buffers wake their sender safely from the stepping threads (study_app.web.viser_events)."""

from __future__ import annotations

import asyncio
import threading

from viser.infra._async_message_buffer import AsyncMessageBuffer

from study_app.web import viser_events


def test_a_set_from_another_thread_wakes_the_waiter_on_its_loop():
    viser_events.install()
    viser_events.install()  # idempotent
    loop = asyncio.new_event_loop()
    try:
        buf = AsyncMessageBuffer(loop, persistent_messages=False)
        assert isinstance(buf.message_event, viser_events.LoopSafeEvent)
        event = buf.message_event
        woke = []

        async def waiter():
            await event.wait()
            woke.append(threading.current_thread() is runner)

        def setter():
            event.set()
            # handed to the loop: the waiters were not touched from this thread
            woke.append(("set on the loop", event.is_set()))

        async def main():
            task = asyncio.ensure_future(waiter())
            await asyncio.sleep(0)  # the waiter is parked
            t = threading.Thread(target=setter)
            t.start()
            t.join()
            await asyncio.wait_for(task, 5)

        # the loop runs in a thread of its own: the test's thread may already run one (playwright's)
        runner = threading.Thread(target=lambda: loop.run_until_complete(main()))
        runner.start()
        runner.join(30)
        assert woke == [("set on the loop", False), True]
    finally:
        loop.close()


def test_a_set_after_the_loop_closed_is_dropped():
    loop = asyncio.new_event_loop()
    event = viser_events.LoopSafeEvent(loop)
    loop.close()
    event.set()  # nothing waits; no error
    assert not event.is_set()
