"""`StatusFeed`: what the experimenter's page learns from the store, in a thread of its own.

Every few seconds: the participants that other servers on this database run (or ran), with
the server that holds them, and the live summary (`summary`). Each episode's measures are
computed once and kept.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from collections.abc import Callable

from study_app.participation.status import StatusRegistry
from study_app.serving.lifetime import Lifetime


class StatusFeed:
    def __init__(self, study, registry: StatusRegistry, lifetime: Lifetime, local_pids: Callable[[], set[str]], every_s: float = 3.0):
        """``local_pids()``: the participants this server runs (their status comes from their sessions)."""
        self.study = study
        self.store = study.store
        self.registry = registry
        self.local_pids = local_pids
        self._lifetime = lifetime
        self._every_s = every_s
        self._measured: dict[int, dict] = {}  # episode id -> its measures (the live summary computes each once)
        self._thread = threading.Thread(target=self._loop, name="ase-summary", daemon=True)

    def start(self) -> None:
        """List the participants stored so far (offline until their tab comes), then keep up."""
        for p in self.store.read.participants(self.study.study_id, simulated=False):
            self.registry.update(p["pid"], state=p["status"], connection="offline")
        self._thread.start()

    def _loop(self) -> None:
        while not self._lifetime.closed.wait(self._every_s):
            try:
                self.sync_others()
                self.registry.set_summary(self.summary())
            except Exception as exc:  # the summary is a convenience: never stop the study for it
                self.registry.set_summary(None)
                print(f"ase-study serve: live summary failed: {type(exc).__name__}: {exc}", file=sys.stderr)

    def sync_others(self) -> None:
        """Participants that other servers on this database run (or ran) are listed too,
        with the server that holds them."""
        holders = {r["pid"]: r["owner"] for r in self.store.read.leases(self.study.study_id) if r["expires"] > time.time()}
        local = self.local_pids()
        for p in self.store.read.participants(self.study.study_id, simulated=False):
            if p["pid"] in local:
                continue
            holder = holders.get(p["pid"])
            self.registry.update(p["pid"], state=p["status"], connection=f"on {holder}" if holder else "offline")

    def summary(self) -> dict | None:
        """Means per condition so far of the domain's first measures (each real participant's
        mean, averaged), and how many participants are done; None before any episode."""
        study_id, plugin, store = self.study.study_id, self.study.plugin, self.store
        people = {p["id"]: p for p in store.read.participants(study_id, simulated=False)}
        if not people:
            return None
        eps = [e for e in store.read.episodes(status="finished") if e["participant_id"] in people and not e["practice"]]
        for e in eps:
            if e["id"] not in self._measured:
                steps = [json.loads(s["measures"]) for s in store.read.steps(e["id"])]
                self._measured[e["id"]] = plugin.episode_measures(steps)
        conditions = [c for c in plugin.condition_names() if any(e["condition"] == c for e in eps)]
        names = list(plugin.analysis.measures or (self._measured[eps[0]["id"]] if eps else ()))[:4]
        measures = {}
        for name in names:
            per: dict[str, dict[int, list[float]]] = {}
            for e in eps:
                v = self._measured[e["id"]].get(name)
                if isinstance(v, (int, float)) and v == v:
                    per.setdefault(e["condition"], {}).setdefault(e["participant_id"], []).append(float(v))
            if per:  # a measure nobody has (a person's belief) gets no row
                measures[plugin.analysis.label(name)] = {
                    c: round(sum(sum(v) / len(v) for v in by.values()) / len(by), 4) for c, by in per.items()
                }
        return {
            "done": sum(p["status"] == "finished" for p in people.values()),
            "participants": len(people),
            "episodes": len(eps),
            "conditions": conditions,
            "measures": measures,
        }
