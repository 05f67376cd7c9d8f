"""`Preparation`: the domain's one-off work before anyone plays (e.g. MNIST trains its
networks on first use), in a thread of its own, with its progress in the experimenter view
and on the "please wait" page of every participant who arrives meanwhile."""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable

from study_app.participation.status import StatusRegistry
from study_app.serving.lifetime import Lifetime, log

WAIT_TEXT = "The study is being prepared and will start by itself."


class Preparation:
    def __init__(self, study, options, registry: StatusRegistry, lifetime: Lifetime, participants: Callable[[], list]):
        """``options``: the protocol's domain options; ``participants()``: the tabs to keep
        informed (their busy pages)."""
        self.study = study
        self.options = options
        self.registry = registry
        self.lifetime = lifetime
        self.participants = participants
        self.ready = threading.Event()
        self.progress: tuple[float | None, str] = (None, "")  # the latest (fraction, stage)
        self._thread = threading.Thread(target=self._prepare, name="ase-prepare", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def wait(self, timeout: float | None = None) -> bool:
        return self.ready.wait(timeout)

    def hold(self, participant) -> None:
        """Until the domain is prepared, ``participant`` sees the progress (no-op when ready)."""
        if self.ready.is_set():
            return
        self._show(participant, *self.progress)
        self.ready.wait()

    @staticmethod
    def _show(participant, fraction: float | None, stage: str) -> None:
        participant.show_busy(WAIT_TEXT, fraction=fraction, estimate=f"{stage}: {(fraction or 0.0) * 100:.0f}% done" if stage else "")

    def _prepare(self) -> None:
        name = self.study.protocol.domain
        self.registry.set_training(0.0, f"preparing {name}")
        t0, said = time.monotonic(), {"stage": None, "tenth": -1}

        def progress(fraction, stage) -> None:
            self.registry.set_training(fraction, f"preparing {name}: {stage}")
            tenth = int((fraction or 0.0) * 10)
            if stage != said["stage"] or tenth > said["tenth"]:
                said.update(stage=stage, tenth=tenth)
                log(f"preparing {name}: {stage} ({(fraction or 0.0) * 100:.0f}%, {time.monotonic() - t0:.0f} s)")
            self.progress = (fraction, stage)
            for p in self.participants():
                if p.page_id == "busy" and p.connected:
                    self._show(p, fraction, stage)

        try:
            self.study.plugin.prepare(self.study.options(self.options), progress)
            self.registry.set_training(None)
            if said["stage"] is not None:
                log(f"{name} is prepared ({time.monotonic() - t0:.0f} s)")
        except Exception as exc:  # the sessions will report it too; the server stays up
            self.lifetime.errors.append(exc)
            traceback.print_exc()
            self.registry.set_training(None, f"preparing {name} failed: {type(exc).__name__}: {exc}")
        finally:
            self.ready.set()
