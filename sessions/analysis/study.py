"""Reading a study back from its store: episodes with their dependent measures, user-model
versions, and the statistics that simulations and studies report.

`StudyAnalysis` is what a domain's `Simulation.report` gets. Episode measures come from
the domain plugin's ``episode_measures`` over each episode's stored step measures, so the
numbers are computed from exactly what the store holds.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from domains.registry import get_plugin
from sessions.protocol import Protocol, parse_protocol
from sessions.store import Reader


def finite_or_none(x: Any) -> Any:
    """JSON has no NaN: undefined figures (an SE from one episode) become None, recursively."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_or_none(v) for v in x]
    return x


def mean_se(values: Iterable[float]) -> tuple[float, float]:
    from scipy import stats  # half a second to import: not for commands that never analyse

    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(np.nanmean(v)) if np.isfinite(v).any() else float("nan"), float(stats.sem(v)) if v.size > 1 else float("nan")


@dataclass
class EpisodeRecord:
    """One finished episode as stored; steps load on first use."""

    row: dict
    pid: str
    participant_index: int
    analysis: StudyAnalysis = field(repr=False)

    @property
    def id(self) -> int:
        return int(self.row["id"])

    @property
    def block(self) -> str:
        return self.row["block"]

    @property
    def condition(self) -> str:
        return self.row["condition"]

    @property
    def task(self) -> Any:
        return json.loads(self.row["task"]) if self.row["task"] is not None else None

    @property
    def model_version_id(self) -> int | None:
        return self.row["model_version_id"]

    @cached_property
    def _steps(self) -> list[dict]:
        return self.analysis.store.steps(self.id)

    def steps(self) -> list[dict]:
        """Each step's stored measures."""
        return [json.loads(s["measures"]) for s in self._steps]

    def shown(self) -> list:
        decode = self.analysis.plugin.codec.decode
        return [decode(json.loads(s["shown"])) for s in self._steps]

    def actions(self) -> list:
        return [json.loads(s["action"]) for s in self._steps]

    @cached_property
    def measures(self) -> dict[str, float]:
        return self.analysis.plugin.episode_measures(self.steps())


class StudyAnalysis:
    """The finished, non-practice episodes of one study in a store, and its model versions.

    Real and simulated participants are never pooled: ``simulated=None`` takes the real
    participants when the study has any and the simulated ones otherwise (a simulation);
    True or False picks one kind. ``include_practice`` and ``include_aborted`` add those
    episodes (an aborted one's measures cover the steps it has). `open` reads a database
    file read-only.
    """

    @classmethod
    def open(cls, path: str | Path, study: str | None = None, simulated: bool | None = None, **include: bool) -> StudyAnalysis:
        return cls(Reader.open(path), study, simulated, **include)

    def __init__(
        self,
        store: Reader,
        study: str | None = None,
        simulated: bool | None = None,
        *,
        include_practice: bool = False,
        include_aborted: bool = False,
    ):
        studies = store.query("SELECT * FROM studies ORDER BY id")
        if study is not None:
            studies = [s for s in studies if s["name"] == study]
        if len(studies) != 1:
            names = ", ".join(s["name"] for s in store.query("SELECT name FROM studies")) or "(none)"
            raise ValueError(
                f"{store.path}: name one study to analyse (--study NAME); studies here: {names}"
                if study is None
                else f"{store.path}: no study named {study!r}; studies here: {names}"
            )
        self.store = store
        self.study = studies[0]
        self.plugin = get_plugin(self.study["domain"])
        self._episodes: list[EpisodeRecord] = []
        people = store.participants(self.study["id"])
        if simulated is None:
            simulated = not any(not p["simulated"] for p in people)
        self.simulated = simulated
        self.participants = [p for p in people if bool(p["simulated"]) == simulated]
        self._participant_ids = {p["id"] for p in self.participants}
        statuses = {"finished", "aborted"} if include_aborted else {"finished"}
        for p in self.participants:
            for ep in store.episodes(p["id"]):
                if ep["status"] in statuses and (include_practice or not ep["practice"]):
                    self._episodes.append(EpisodeRecord(ep, p["pid"], int(p["idx"]), self))

    # -- episodes ---------------------------------------------------------------
    def episodes(self, condition: str | None = None, block: str | None = None) -> list[EpisodeRecord]:
        return [e for e in self._episodes if (condition is None or e.condition == condition) and (block is None or e.block == block)]

    def conditions(self) -> list[str]:
        return list(dict.fromkeys(e.condition for e in self._episodes))

    def values(self, measure: str, condition: str | None = None, block: str | None = None) -> np.ndarray:
        return np.asarray([e.measures[measure] for e in self.episodes(condition, block)], dtype=float)

    def last_block(self, condition: str) -> str | None:
        """The last block a condition ran in: its evaluation when it also ran earlier (e.g.
        the lander's ASE trains in one block and is evaluated in the next)."""
        eps = self.episodes(condition)
        return eps[-1].block if eps else None

    def condition_table(
        self, measures: Sequence[str], conditions: Sequence[str] | None = None, blocks: dict[str, str | None] | None = None
    ) -> dict[str, dict]:
        """Per condition: ``n`` and each measure's mean and standard error over episodes
        (``<m>_se``); ``blocks`` restricts a condition to one block."""
        out = {}
        for c in conditions if conditions is not None else self.conditions():
            block = (blocks or {}).get(c)
            row: dict[str, Any] = {"n": len(self.episodes(c, block))}
            for m in measures:
                row[m], row[f"{m}_se"] = mean_se(self.values(m, c, block))
            out[c] = finite_or_none(row)
        return out

    def paired(self, measure: str, a: str, b: str, block_a: str | None = None, block_b: str | None = None) -> dict:
        """``a`` minus ``b`` on paired episodes (the k-th episode of each condition of a
        participant, optionally within one block each; with shared ``tasks`` those are the
        same task): mean, SE, paired t-test (two-sided)."""
        da, db = [], []
        for pid in dict.fromkeys(e.pid for e in self._episodes):
            ea = [e.measures[measure] for e in self.episodes(a, block_a) if e.pid == pid]
            eb = [e.measures[measure] for e in self.episodes(b, block_b) if e.pid == pid]
            n = min(len(ea), len(eb))
            da += ea[:n]
            db += eb[:n]
        d = np.asarray(da, dtype=float) - np.asarray(db, dtype=float)
        if len(d) < 2 or np.allclose(d, d[0]):
            return finite_or_none(
                {
                    "diff": float(d.mean()) if len(d) else float("nan"),
                    "se": 0.0 if len(d) > 1 else float("nan"),
                    "t": float("nan"),
                    "p": float("nan"),
                    "n": len(d),
                }
            )
        from scipy import stats

        t, p = stats.ttest_rel(da, db)
        return finite_or_none({"diff": float(d.mean()), "se": float(stats.sem(d)), "t": float(t), "p": float(p), "n": len(d)})

    # -- user models ------------------------------------------------------------
    def model_versions(self) -> list[dict]:
        """The fits for the participants analysed (the kind chosen: real or simulated)."""
        out = []
        for v in self.store.model_versions(self.study["id"]):
            if v["for_participant"] is not None and v["for_participant"] not in self._participant_ids:
                continue
            out.append(
                {
                    "id": int(v["id"]),
                    "params": json.loads(v["params"]),
                    "trained_on": json.loads(v["trained_on"]),
                    "losses": json.loads(v["losses"]),
                    "fit_seconds": v.get("fit_seconds"),
                    "artifact_sha256": v.get("artifact_sha256"),
                }
            )
        return out

    def final_params(self) -> dict | None:
        versions = self.model_versions()
        return versions[-1]["params"] if versions else None

    def load_user_model(self, version_id: int | None, options: dict | None = None):
        """The family's loaded model of a stored version (None: the initial one)."""
        family = self.plugin.user_model
        opts = self.plugin.options(options if options is not None else self.protocol_options)
        version = family.initial(opts) if version_id is None else self.store.load_model_version(version_id)
        return family.load(version, opts)

    @cached_property
    def protocol(self) -> Protocol:
        """The protocol stored with the study (as it ran, flags applied)."""
        return parse_protocol(self.study["protocol_yaml"], f"{self.store.path}:{self.study['name']}")

    @property
    def protocol_options(self) -> dict:
        return dict(self.protocol.options)

    @property
    def simulated_user(self) -> str | None:
        """The name of the study's simulated user (the domain's default when unnamed)."""
        return self.protocol.simulated_user.name or self.plugin.default_user
