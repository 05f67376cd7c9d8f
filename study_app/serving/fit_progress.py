"""`FitProgress`: the retrainer's fits as the experimenter and the waiting participant see them.

It listens to `sessions.run.retraining.Retrainer` (``listeners``): the fit's own progress
where the domain reports it; otherwise an estimate from the earlier fits' durations
(labelled so, advanced by a ticker thread of its own), or, for the first fit, how long it
has run. The participant whose model is being fitted and who waits on a busy page sees the
same estimate.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from study_app.participation.status import StatusRegistry
from study_app.serving.lifetime import Lifetime


class FitProgress:
    def __init__(self, store, study_id: int, registry: StatusRegistry, lifetime: Lifetime, participant: Callable, every_s: float = 0.5):
        """``participant(pid)``: that participant's `BrowserParticipant` on this server, or None."""
        self.store = store
        self.study_id = study_id
        self.registry = registry
        self.participant = participant
        self._lifetime = lifetime
        self._every_s = every_s
        self._fit: dict | None = None  # the fit in progress: started, expected seconds, whether it reports progress
        self._thread = threading.Thread(target=self._tick, name="ase-training-ticker", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def on_event(self, event: dict) -> None:
        """A `Retrainer` event: started, progress, finished or failed."""
        registry = self.registry
        if event["state"] == "started":
            label = f"fitting the user model for {event['pid']} on {event['episodes']} episodes"
            earlier = [v["fit_seconds"] for v in self.store.read.model_versions(self.study_id) if v.get("fit_seconds")]
            expected = float(np.median(earlier)) if earlier else None
            self._fit = {"started": time.time(), "expected": expected, "reported": False, "label": label, "pid": event["pid"]}
            if expected is None:
                registry.set_training(None, label, since=time.time())
                self.show_busy(event["pid"], "This usually takes less than a minute.")
            else:
                registry.set_training(0.0, f"{label} (estimated from {len(earlier)} earlier fits, about {expected:.1f} s)")
                self.show_busy(event["pid"], f"About {max(1.0, expected):.0f} seconds.", 0.0)
        elif event["state"] == "progress":
            if self._fit is not None:
                self._fit["reported"] = True
            registry.set_training(event["fraction"], f"fitting the user model for {event['pid']}: {event['stage']}")
            self.show_busy(event["pid"], f"{event['fraction'] * 100:.0f}% done", event["fraction"])
        elif event["state"] == "finished":
            self._fit = None
            registry.set_training(None)
            registry.add_params(event["version"], event["params"], note=f"{event['pid']}, {event['seconds']:.1f} s")
        else:
            self._fit = None
            registry.set_training(None, f"fit for {event['pid']} failed (tried again on the next request): {event.get('error')}")

    def show_busy(self, pid: str, estimate: str, fraction: float | None = None) -> None:
        """A participant waiting for their user model sees what is being waited for."""
        p = self.participant(pid)
        if p is not None and p.page_id in ("saved", "busy"):
            p.show_busy("The next part is being prepared for you.", estimate=estimate, fraction=fraction)

    def _tick(self) -> None:
        while not self._lifetime.closed.wait(self._every_s):
            fit = self._fit
            if fit is None or fit["reported"] or not fit["expected"]:
                continue
            elapsed = time.time() - fit["started"]
            self.registry.set_training(
                min(0.95, elapsed / fit["expected"]),
                f"{fit['label']} (estimated from earlier fits: {elapsed:.1f} of about {fit['expected']:.1f} s)",
            )
            left = max(1.0, fit["expected"] - elapsed)
            self.show_busy(fit["pid"], f"About {left:.0f} more seconds.", min(0.95, elapsed / fit["expected"]))
