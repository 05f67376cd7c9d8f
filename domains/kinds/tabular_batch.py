"""Simulated episodes of a tabular domain stepped together: the kind's ``run_batch``.

Each job is one episode of `assistant.loop.run_episode`, and here it is played by the very
objects the one-at-a-time path makes from the job's seeds: the domain's env, the
condition's assistant and the simulated user. The envs step one by one (their draws are
their own; for these domains a step is cheap). What the kind knows is stepped as rows of
one array per step, for dense (`domains.kinds.tabular`) and sparse
(`domains.kinds.sparse_tabular`) backends alike:

- ASE (`assistant.tabular.TabularASE`, `assistant.sparse.SparseASE`): the assistant's
  filter, its prediction of the user's, and the candidate search of Eq. 3 (every
  candidate of every episode scored in one array operation);
- the Bayes-filter users (`BayesFilterUser`, `SparseFilterUser`): their filters and the
  soft-optimal policy of Eq. 4.

Any other assistant or user (a domain's own, e.g. indoor's random) steps through its own
methods, row by row. Every random draw still comes from the episode's own generator, in
the order the one-at-a-time path makes them, and the array operations are the ones a
single episode makes, row by row (reductions along the same axes, the same
max-shift), so a batched episode is the same episode: the comparison tests
(`tests/test_batched_simulation.py`) check the stores row for row and replay them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from assistant.divergence import categorical_kl
from assistant.loop import Episode, Step
from domains.base import AssistantContext, BatchedEpisode, DomainPlugin, EpisodeJob

CHUNK = 256  # episodes in memory at once (their envs and [rows, candidates, states] arrays)


def run_batch(
    plugin: DomainPlugin, jobs: list[EpisodeJob], *, dense_users: tuple = (), sparse_users: tuple = (), chunk: int = CHUNK
) -> list[BatchedEpisode]:
    """Every job's episode, as `run_episode` would have run it alone (see the module doc).
    ``dense_users``/``sparse_users``: the kind's Bayes-filter user classes (`BayesFilterUser`,
    `SparseFilterUser`; the kinds pass them: this module imports neither), whose exact
    instances are stepped as arrays."""
    groups: dict[str, list[int]] = {}
    for i, job in enumerate(jobs):  # one spec (state space) per group
        groups.setdefault(job.options.model_dump_json(), []).append(i)
    out: list[Any] = [None] * len(jobs)
    for rows in groups.values():
        for start in range(0, len(rows), chunk):
            part = rows[start : start + chunk]
            for i, result in zip(part, _run_group(plugin, [jobs[i] for i in part], dense_users, sparse_users)):
                out[i] = result
    return out


def _run_group(plugin: DomainPlugin, jobs: list[EpisodeJob], dense_users: tuple, sparse_users: tuple) -> list[BatchedEpisode]:
    conditions = plugin.conditions()
    n = len(jobs)
    assistants = [
        conditions[j.condition].make(AssistantContext(j.options, np.random.default_rng(j.seeds["assistant"]), j.user_model)) for j in jobs
    ]
    users = [j.user.make(j.options, j.user_options, np.random.default_rng(j.seeds["user"])) for j in jobs]
    envs = [plugin.make_env(j.options) for j in jobs]
    try:
        obs, infos = [None] * n, [{}] * n
        for i, (env, job) in enumerate(zip(envs, jobs)):
            obs[i], infos[i] = env.reset(seed=job.seeds["env"], options=job.reset_options)
        episodes = [Episode(task=info.get("task"), seed=job.seeds["env"]) for info, job in zip(infos, jobs)]
        for user, info in zip(users, infos):
            user.reset(info.get("task"))
        filters = _UserFilters(users, dense_users, sparse_users)
        searches = _Searches(assistants)
        measure = plugin.measures
        shown = searches.reset(list(range(n)), obs, infos)
        active = list(range(n))
        t = 0
        while active:
            actions = filters.act(active, shown)
            still = []
            for i in active:
                action = actions[i]
                next_obs, reward, terminated, truncated, next_info = envs[i].step(action)
                m = measure(infos[i], action, next_info) if measure else {}
                m.update(filters.internal_measures(i, infos[i]))
                episodes[i].steps.append(Step(t=t, ambient=obs[i], shown=shown[i], action=action, reward=float(reward), measures=m))
                if not (terminated or truncated):
                    obs[i], infos[i] = next_obs, next_info
                    still.append(i)
            active = still
            if active:
                shown = searches.step(active, actions, obs, infos)
            t += 1
    finally:
        for env in envs:
            env.close()
    return [BatchedEpisode(ep, user.answer_task) for ep, user in zip(episodes, users)]


class _Table:
    """Distinct likelihood rows log p(o | s) [S] as one array, appended as they are first
    asked for, so that every episode's candidates are gathered by one index array."""

    def __init__(self):
        self._index: dict[tuple[int, Any], int] = {}
        self._rows: list[np.ndarray] = []
        self._keep: list[Any] = []  # the owners of the ids in the keys, alive while the table is
        self._array: np.ndarray | None = None

    def index(self, owner: Any, obs: Any, row: Callable[[Any, Any], np.ndarray]) -> int:
        """The row of ``row(owner, obs)``: a likelihood function's value, or an [S, O] table's column."""
        key = (id(owner), obs)
        k = self._index.get(key)
        if k is None:
            k = self._index[key] = len(self._rows)
            self._rows.append(np.asarray(row(owner, obs), dtype=float))
            self._keep.append(owner)
            self._array = None
        return k

    def array(self) -> np.ndarray:
        if self._array is None:
            self._array = np.stack(self._rows)
        return self._array


def _call(log_likelihood, obs) -> np.ndarray:
    return log_likelihood(obs)


def _column(log_obs: np.ndarray, obs: int) -> np.ndarray:
    return log_obs[:, obs]


def _normalize(log_b: np.ndarray) -> np.ndarray:
    """`assistant.sparse.normalize` (= `assistant.bayes.normalize`) along the last axis."""
    from assistant.sparse import normalize

    return normalize(log_b, axis=-1)


class _Searches:
    """The assistants: ASE rows (sparse or dense) stepped as arrays, the others one by one."""

    def __init__(self, assistants: list):
        from assistant.sparse import SparseASE
        from assistant.tabular import TabularASE

        self.assistants = assistants
        self.sparse = {i for i, a in enumerate(assistants) if type(a) is SparseASE}
        self.dense = {i for i, a in enumerate(assistants) if type(a) is TabularASE}
        self.table = _Table()
        self.belief: dict[int, np.ndarray] = {}
        self.user_belief: dict[int, np.ndarray] = {}
        self._exp_trans: dict[tuple[int, int], np.ndarray] = {}

    # -- the assistant's own filter and the predicted user's prior ------------------------
    def _own_prior(self, i: int, action) -> np.ndarray:
        a = self.assistants[i]
        if i in self.sparse:
            return a.problem.model.predict(self.belief[i], action)
        return self._dense_predict(self.belief[i], a.problem.log_trans, action)

    def _user_prior(self, i: int, action) -> np.ndarray:
        a = self.assistants[i]
        if i in self.sparse:
            return a.user.predict(self.user_belief[i], action)
        return self._dense_predict(self.user_belief[i], a._u_trans, action)

    def _dense_predict(self, log_b: np.ndarray, log_trans: np.ndarray, action) -> np.ndarray:
        """`assistant.bayes.predict`, with exp(log_trans[a]) made once per batch."""
        key = (id(log_trans), int(action))
        trans = self._exp_trans.get(key)
        if trans is None:
            trans = self._exp_trans[key] = np.exp(log_trans[action])
        m = np.max(log_b, axis=-1, keepdims=True)
        with np.errstate(divide="ignore"):
            return np.log(np.exp(log_b - m) @ trans) + m

    def reset(self, rows: list[int], obs: list, infos: list) -> list:
        shown: list = [None] * len(self.assistants)
        search, priors, beliefs = [], [], []
        for i in rows:
            a = self.assistants[i]
            if i in self.sparse:
                own, user_init = a.problem.model.log_init, a.user.log_init
            elif i in self.dense:
                own, user_init = a.problem.log_init, a._u_init
            else:
                shown[i] = a.reset(obs[i], infos[i])
                continue
            search.append(i)
            beliefs.append(own + a.problem.evidence(obs[i], infos[i]))
            priors.append(user_init)
        self._search(search, beliefs, priors, infos, shown)
        return shown

    def step(self, rows: list[int], actions: list, obs: list, infos: list) -> list:
        shown: list = [None] * len(self.assistants)
        search, priors, beliefs = [], [], []
        for i in rows:
            a = self.assistants[i]
            if i not in self.sparse and i not in self.dense:
                shown[i] = a.step(actions[i], obs[i], infos[i])
                continue
            search.append(i)
            beliefs.append(self._own_prior(i, actions[i]) + a.problem.evidence(obs[i], infos[i]))
            priors.append(self._user_prior(i, actions[i]))
        self._search(search, beliefs, priors, infos, shown)
        return shown

    # -- Eq. 3 for every searching row at once -----------------------------------------------
    def _candidates(self, i: int, info: dict) -> tuple[list, list[int]]:
        """Row i's candidates (as the assistant returns them) and their rows in the table."""
        a = self.assistants[i]
        if i in self.sparse:
            cand = list(a.problem.candidates(info))
            lik = a.user.log_likelihood
            return cand, [self.table.index(lik, o, _call) for o in cand]
        c = a.problem.candidates(info)
        log_obs = a._u_obs
        cand = [int(o) for o in (np.arange(log_obs.shape[1]) if c is None else np.asarray(c))]
        return cand, [self.table.index(log_obs, o, _column) for o in cand]

    def _search(self, rows: list[int], beliefs: list, priors: list, infos: list, shown: list) -> None:
        if not rows:
            return
        belief = _normalize(np.stack(beliefs))  # [R, S]
        cands, index = zip(*(self._candidates(i, infos[i]) for i in rows))
        width = max(len(c) for c in cands)
        idx = np.array([k + [k[0]] * (width - len(k)) for k in index])  # padded with a real candidate
        post = _normalize(np.stack(priors)[:, None, :] + self.table.array()[idx])  # [R, K, S]
        scores = categorical_kl(belief[:, None, :], post)
        valid = np.arange(width)[None, :] < np.array([len(c) for c in cands])[:, None]
        scores = np.where(valid, scores, np.inf)
        best = scores.min(axis=1, keepdims=True)
        with np.errstate(invalid="ignore"):  # inf - inf where every score is infinite
            tied = (np.isclose(scores, best, rtol=1e-6, atol=1e-9) | (scores == best)) & valid
        first = np.argmax(tied, axis=1)
        several = tied.sum(axis=1) > 1
        for r, i in enumerate(rows):
            a = self.assistants[i]
            k = int(a.rng.choice(np.flatnonzero(tied[r]))) if several[r] else int(first[r])
            a.last_scores = scores[r, : len(cands[r])]
            self.belief[i] = belief[r]
            self.user_belief[i] = post[r, k]
            shown[i] = cands[r][k]


class _UserFilters:
    """The simulated users: Bayes-filter users (sparse or dense) as arrays, others one by one."""

    def __init__(self, users: list, dense_users: tuple, sparse_users: tuple):
        self.users = users
        self.sparse = {i for i, u in enumerate(users) if type(u) in sparse_users}
        self.dense = {i for i, u in enumerate(users) if type(u) in dense_users}
        self.table = _Table()
        self.belief: dict[int, np.ndarray] = {}
        self._exp_trans: dict[tuple[int, int], np.ndarray] = {}

    def internal_measures(self, i: int, info: dict) -> dict:
        if i in self.sparse or i in self.dense:
            b = self.belief.get(i)
            return {} if b is None else {"belief_true": float(b[int(info["state"])])}
        internal = getattr(self.users[i], "internal_measures", None)
        return {} if internal is None else internal(info)

    def act(self, rows: list[int], shown: list) -> list:
        actions: list = [None] * len(self.users)
        filt, priors, liks = [], [], []
        for i in rows:
            u = self.users[i]
            if i not in self.sparse and i not in self.dense:
                actions[i] = u.act(shown[i])
                continue
            filt.append(i)
            b = self.belief.get(i)
            fresh = b is None or (u.forget and u.rng.random() < u.forget)  # the draw act() makes, in its place
            o = int(shown[i])
            if i in self.sparse:
                model = u.model
                priors.append(model.log_init if fresh else model.predict(b, u.last_action))
                liks.append(self.table.index(model.log_likelihood, o, _call))
            else:
                priors.append(u.log_init if fresh else self._dense_predict(b, u.log_trans, u.last_action))
                liks.append(self.table.index(u.log_obs, o, _column))
        if filt:
            self._policy(filt, _normalize(np.stack(priors) + self.table.array()[np.array(liks)]), actions)
        return actions

    def _dense_predict(self, log_b: np.ndarray, log_trans: np.ndarray, action) -> np.ndarray:
        key = (id(log_trans), int(action))
        trans = self._exp_trans.get(key)
        if trans is None:
            trans = self._exp_trans[key] = np.exp(log_trans[action])
        m = np.max(log_b, axis=-1, keepdims=True)
        with np.errstate(divide="ignore"):
            return np.log(np.exp(log_b - m) @ trans) + m

    def _policy(self, rows: list[int], belief: np.ndarray, actions: list) -> None:
        """Eq. 4 for every row, logsumexp over states as each user computes it, then each
        user's own Gumbel draw (and lapse)."""
        from scipy.special import logsumexp as scipy_logsumexp

        from assistant.sparse import logsumexp

        sparse = [r for r, i in enumerate(rows) if i in self.sparse]
        dense = [r for r, i in enumerate(rows) if i in self.dense]
        logits = np.empty((len(rows), 0))
        if sparse:
            pol = np.stack([self.users[rows[r]].log_policy for r in sparse])
            sl = logsumexp(pol + belief[sparse][:, :, None], axis=1)
            logits = np.empty((len(rows), sl.shape[1]))
            logits[sparse] = sl
        if dense:
            pol = np.stack([self.users[rows[r]].log_policies[self.users[rows[r]].task] for r in dense])
            dl = scipy_logsumexp(pol + belief[dense][:, :, None], axis=1)
            if logits.shape[1] == 0:
                logits = np.empty((len(rows), dl.shape[1]))
            logits[dense] = dl
        for r, i in enumerate(rows):
            u = self.users[i]
            row = logits[r]
            if i in self.dense:
                row = row / u.temperature
            elif u.temperature != 1.0:
                row = row / u.temperature
            u.log_belief = self.belief[i] = belief[r]
            a = int(np.argmax(row + u.rng.gumbel(size=row.shape)))
            if u.lapse and u.rng.random() < u.lapse:
                a = int(u.rng.integers(len(row)))
            u.last_action = actions[i] = a
