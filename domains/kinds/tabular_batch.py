"""Simulated episodes of a tabular domain stepped together: the kind's ``run_batch``.

Each job is one episode of `assistant.loop.run_episode`, played by the very objects the
one-at-a-time path makes from the job's seeds: the domain's env, the condition's
assistant and the simulated user. The envs step one by one (their draws are their own;
a step of these envs is cheap). What the kind knows is stepped as rows of one array per
step, for the dense (`domains.kinds.tabular`) and sparse (`domains.kinds.sparse_tabular`)
backends alike:

- ASE (`assistant.tabular.TabularASE`, `assistant.sparse.SparseASE`): the assistant's
  filter, its prediction of the user's, and the candidate search of Eq. 3;
- the Bayes-filter users (`BayesFilterUser`, `SparseFilterUser`): their filters and the
  soft-optimal policy of Eq. 4.

Any other assistant or user (a domain's own, e.g. indoor's random) steps through its own
methods, row by row. Every random draw comes from the episode's own generator, in the
order the one-at-a-time path makes them.

What is stored agrees with the one-at-a-time run: the simulated users' filters (their
measured ``belief_true``) are the operations a single user makes, row by row, bit for
bit. What only decides is computed another way, equal to rounding: ASE keeps its two
beliefs as probabilities (`_Searches`), Eq. 3's KL of every candidate is
``sum p log(p / prior) - p . log lik + log(prior . lik)`` (dot products with likelihood
rows exponentiated once per batch, instead of a normalised [K, S] posterior per
candidate), and Eq. 4's action logits are ``log(b . pi)`` up to a constant (pi =
exp(log pi) once per goal). A decision could differ only where two scores agree to
about 1e-13 but not to the 1e-6 that counts as a tie (`argmin_random_tie`), or two
Gumbel-perturbed logits agree to about 1e-13, as with gridnav's batched matrix products
(`domains.gridnav.batch`). The comparison tests (`tests/test_tabular_batch.py`) check the
stores row for row, measures included to the bit, and replay them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from assistant.loop import Episode, Step
from domains.base import AssistantContext, BatchedEpisode, DomainPlugin, EpisodeJob

CHUNK = 256  # episodes in memory at once (their envs and belief rows)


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
    table = _Table()
    for rows in groups.values():
        for start in range(0, len(rows), chunk):
            part = rows[start : start + chunk]
            for i, result in zip(part, _run_group(plugin, [jobs[i] for i in part], dense_users, sparse_users, table)):
                out[i] = result
    return out


def _run_group(plugin: DomainPlugin, jobs: list[EpisodeJob], dense_users: tuple, sparse_users: tuple, table: _Table) -> list:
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
        filters = _UserFilters(users, dense_users, sparse_users, table)
        searches = _Searches(assistants, table)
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


# -- the two backends' belief models, as the batch reads them ------------------------------
class _Model:
    """A belief model of either backend: ``init`` [S]; ``lik(obs)`` log p(obs | s) [S];
    ``owner``: what identifies ``lik`` (for the table); ``sparse``: deterministic dynamics
    ``next_state`` [A, S] smoothed by ``eps`` (else ``log_trans`` [A, S, S'])."""

    __slots__ = ("init", "owner", "lik", "sparse", "next_state", "eps", "log_trans")

    @classmethod
    def of_sparse(cls, model) -> _Model:
        out = cls()
        out.init, out.owner, out.lik, out.sparse = model.log_init, model.log_likelihood, model.log_likelihood, True
        out.next_state, out.eps, out.log_trans = model.next_state, float(model.dyn_smoothing), None
        return out

    @classmethod
    def of_dense(cls, log_init, log_trans, log_obs) -> _Model:
        out = cls()
        out.init, out.owner, out.sparse = log_init, log_obs, False
        out.lik = lambda o: log_obs[:, int(o)]
        out.next_state, out.eps, out.log_trans = None, 0.0, log_trans
        return out


def _normalize(x: np.ndarray, sparse: bool) -> np.ndarray:
    """Each backend's own normalisation along the last axis (`assistant.sparse.normalize`:
    its logsumexp; `assistant.bayes.normalize`: scipy's)."""
    if sparse:
        from assistant.sparse import normalize
    else:
        from assistant.bayes import normalize
    return normalize(x, axis=-1)


def _normalize_rows(x: np.ndarray, sparse: np.ndarray) -> np.ndarray:
    if sparse.all() or not sparse.any():
        return _normalize(x, bool(sparse.all()))
    out = np.empty_like(x)
    out[sparse] = _normalize(x[sparse], True)
    out[~sparse] = _normalize(x[~sparse], False)
    return out


class _Predict:
    """Beliefs pushed through one action: `assistant.sparse.predict_deterministic` for the
    sparse rows in one `np.bincount` (each bin sums its row's terms in the row's order),
    `assistant.bayes.predict` for the dense rows, one row at a time."""

    def __init__(self):
        self._exp_trans: dict[tuple[int, int], np.ndarray] = {}

    def __call__(self, log_b: np.ndarray, models: list[_Model], actions: list) -> np.ndarray:
        out = np.empty_like(log_b)
        sparse = [r for r, m in enumerate(models) if m.sparse]
        if sparse:
            out[sparse] = self._deterministic(log_b[sparse], [models[r] for r in sparse], [actions[r] for r in sparse])
        for r, m in enumerate(models):
            if not m.sparse:
                out[r] = self._dense(log_b[r], m.log_trans, actions[r])
        return out

    @staticmethod
    def _deterministic(log_b: np.ndarray, models: list[_Model], actions: list) -> np.ndarray:
        rows, n = log_b.shape
        first = models[0].next_state
        if all(m.next_state is first for m in models):
            nxt = first[np.asarray(actions, dtype=int)]
        else:
            nxt = np.stack([m.next_state[int(a)] for m, a in zip(models, actions)])
        eps = np.array([m.eps for m in models])[:, None]
        m = np.max(log_b, axis=1, keepdims=True)
        flat = (nxt + (np.arange(rows) * n)[:, None]).ravel()
        moved = np.bincount(flat, weights=np.exp(log_b - m).ravel(), minlength=rows * n).reshape(rows, n)
        total = moved.sum(axis=1, keepdims=True)
        with np.errstate(divide="ignore"):
            return np.log((1.0 - eps) * moved + eps * total / n) + m

    def _dense(self, log_b: np.ndarray, log_trans: np.ndarray, action) -> np.ndarray:
        key = (id(log_trans), int(action))
        trans = self._exp_trans.get(key)
        if trans is None:
            trans = self._exp_trans[key] = np.exp(log_trans[action])
        m = np.max(log_b, axis=-1, keepdims=True)
        with np.errstate(divide="ignore"):
            return np.log(np.exp(log_b - m) @ trans) + m


class _Table:
    """Distinct likelihood rows log p(o | s) [S] and their exp, appended as they are first
    asked for (owners: a sparse model's likelihood function, a dense model's [S, O] table,
    the same content once); every episode's rows are gathered from it by index."""

    def __init__(self):
        self._index: dict[tuple, int] = {}
        self._owners: dict[int, Any] = {}  # id -> key of the owner, kept alive with it
        self._log: np.ndarray | None = None
        self._exp: np.ndarray | None = None
        self._finite: np.ndarray | None = None
        self._n = 0

    def _owner_key(self, owner) -> Any:
        entry = self._owners.get(id(owner))
        if entry is None:
            key = ("array", owner.shape, owner.tobytes()) if isinstance(owner, np.ndarray) else ("fn", id(owner))
            entry = self._owners[id(owner)] = (key, owner)
        return entry[0]

    def index(self, model: _Model, obs: Any) -> int:
        key = (self._owner_key(model.owner), obs)
        k = self._index.get(key)
        if k is None:
            row = np.asarray(model.lik(obs), dtype=float)
            if self._log is None or self._n == len(self._log):
                grow = max(64, 2 * self._n)
                old_log, old_exp, old_fin = self._log, self._exp, self._finite
                self._log, self._exp = np.empty((grow, row.shape[0])), np.empty((grow, row.shape[0]))
                self._finite = np.empty(grow, dtype=bool)
                if old_log is not None:
                    self._log[: self._n], self._exp[: self._n], self._finite[: self._n] = old_log, old_exp, old_fin
            k = self._index[key] = self._n
            self._log[k], self._exp[k], self._finite[k] = row, np.exp(row), np.isfinite(row).all()
            self._n += 1
        return k

    @property
    def log(self) -> np.ndarray:
        assert self._log is not None
        return self._log

    @property
    def exp(self) -> np.ndarray:
        assert self._exp is not None
        return self._exp

    @property
    def finite(self) -> np.ndarray:
        assert self._finite is not None
        return self._finite


class _Searches:
    """The assistants: ASE rows (sparse or dense) stepped as arrays, the others one by one.

    An ASE row's two beliefs (its own, and its prediction of the user's) are kept as
    probabilities, normalised every step, rather than as log-probabilities: the filter
    (Eq. 1) is then a sum and a product per state, and the candidate search needs one
    logarithm per state instead of one exponential per state and candidate. They are
    what the assistant computes to rounding (its beliefs are not stored: only the
    observation it chooses is); the simulated users' filters, which are measured, are
    the exact ones (`_UserFilters`)."""

    def __init__(self, assistants: list, table: _Table):
        from assistant.sparse import SparseASE
        from assistant.tabular import TabularASE

        self.assistants, self.table = assistants, table
        self.own: dict[int, _Model] = {}
        self.user: dict[int, _Model] = {}
        for i, a in enumerate(assistants):
            if type(a) is SparseASE:
                self.own[i], self.user[i] = _Model.of_sparse(a.problem.model), _Model.of_sparse(a.user)
            elif type(a) is TabularASE:
                p = a.problem
                self.own[i] = _Model.of_dense(p.log_init, p.log_trans, None)
                self.user[i] = _Model.of_dense(a._u_init, a._u_trans, a._u_obs)
        self.belief = np.empty((0, 0))  # [episodes, S] probabilities (rows of the ASE episodes)
        self.user_belief = np.empty((0, 0))
        self._trans: dict[tuple[int, int], np.ndarray] = {}

    def _predict(self, p: np.ndarray, models: list[_Model], actions: list) -> np.ndarray:
        """p(s') = sum_s p(s'|s, a) p(s) for every row, unnormalised: deterministic dynamics
        mixed with uniform (one `np.bincount`), or a dense one's matrix."""
        rows, n = p.shape
        out = np.empty_like(p)
        sparse = [r for r, m in enumerate(models) if m.sparse]
        if sparse:
            first = models[sparse[0]].next_state
            if all(models[r].next_state is first for r in sparse):
                nxt = first[np.asarray([actions[r] for r in sparse], dtype=int)]
            else:
                nxt = np.stack([models[r].next_state[int(actions[r])] for r in sparse])
            flat = (nxt + (np.arange(len(sparse)) * n)[:, None]).ravel()
            moved = np.bincount(flat, weights=p[sparse].ravel(), minlength=len(sparse) * n).reshape(len(sparse), n)
            eps = np.array([models[r].eps for r in sparse])[:, None]
            out[sparse] = (1.0 - eps) * moved + eps * moved.sum(axis=1, keepdims=True) / n
        for r, m in enumerate(models):
            if not m.sparse:
                key = (id(m.log_trans), int(actions[r]))
                trans = self._trans.get(key)
                if trans is None:
                    trans = self._trans[key] = np.exp(m.log_trans[actions[r]])
                out[r] = p[r] @ trans
        return out

    def reset(self, rows: list[int], obs: list, infos: list) -> list:
        shown: list = [None] * len(self.assistants)
        search = []
        for i in rows:
            if i in self.own:
                search.append(i)
            else:
                shown[i] = self.assistants[i].reset(obs[i], infos[i])
        if search:
            own = np.stack([self.own[i].init + self.assistants[i].problem.evidence(obs[i], infos[i]) for i in search])
            prior = np.stack([self.user[i].init for i in search])
            self.belief, self.user_belief = np.empty((len(self.assistants), own.shape[1])), np.empty((len(self.assistants), own.shape[1]))
            self._search(search, _probabilities(own), _probabilities(prior), infos, shown)
        return shown

    def step(self, rows: list[int], actions: list, obs: list, infos: list) -> list:
        shown: list = [None] * len(self.assistants)
        search = []
        for i in rows:
            if i in self.own:
                search.append(i)
            else:
                shown[i] = self.assistants[i].step(actions[i], obs[i], infos[i])
        if search:
            acts = [actions[i] for i in search]
            own = self._predict(self.belief[search], [self.own[i] for i in search], acts)
            own *= np.exp(np.stack([self.assistants[i].problem.evidence(obs[i], infos[i]) for i in search]))
            prior = self._predict(self.user_belief[search], [self.user[i] for i in search], acts)
            with np.errstate(invalid="ignore", divide="ignore"):
                self._search(search, own / own.sum(axis=1, keepdims=True), prior / prior.sum(axis=1, keepdims=True), infos, shown)
        return shown

    def _candidates(self, i: int, info: dict) -> list:
        """Row i's candidates, as its assistant returns them."""
        c = self.assistants[i].problem.candidates(info)
        if self.own[i].sparse:
            return list(c)
        return [int(o) for o in (np.arange(self.user[i].owner.shape[1]) if c is None else np.asarray(c))]

    def _search(self, rows: list[int], p: np.ndarray, prior: np.ndarray, infos: list, shown: list) -> None:
        """Eq. 3 for every row: KL(p || q_k), q_k proportional to prior * lik_k, is
        ``sum p log(p / prior) - p . log lik_k + log(prior . lik_k)``; the tie-break is
        `assistant.synthesis.argmin_random_tie`'s (its tolerance, the assistant's generator)."""
        cands = [self._candidates(i, infos[i]) for i in rows]
        index = [[self.table.index(self.user[i], o) for o in c] for i, c in zip(rows, cands)]
        sizes = np.array([len(c) for c in cands])
        width = int(sizes.max())
        idx = np.array([k + [k[0]] * (width - len(k)) for k in index])  # padded with a real candidate
        valid = np.arange(width)[None, :] < sizes[:, None]
        lik, exp_lik = self.table.log[idx], self.table.exp[idx]  # [R, K, S]
        with np.errstate(invalid="ignore", divide="ignore"):
            h = np.sum(np.where(p > 0, p * np.log(p / prior), 0.0), axis=1)
            if self.table.finite[idx].all():
                cross = np.matmul(lik, p[:, :, None])[:, :, 0]
            else:  # a likelihood of 0 somewhere: only the states p weighs count
                cross = np.sum(np.where(p[:, None, :] > 0, p[:, None, :] * lik, 0.0), axis=2)
            z = np.matmul(exp_lik, prior[:, :, None])[:, :, 0]
            scores = np.where(valid, h[:, None] - cross + np.log(z), np.inf)
            best = scores.min(axis=1, keepdims=True)
            tied = ((np.abs(scores - best) <= 1e-9 + 1e-6 * np.abs(best)) & np.isfinite(best) | (scores == best)) & valid
        several = tied.sum(axis=1) > 1
        choice = np.argmax(tied, axis=1)
        for r in np.flatnonzero(several):
            choice[r] = int(self.assistants[rows[r]].rng.choice(np.flatnonzero(tied[r])))
        at = np.arange(len(rows))
        self.belief[rows] = p
        self.user_belief[rows] = prior * exp_lik[at, choice] / z[at, choice][:, None]
        for r, i in enumerate(rows):
            shown[i] = cands[r][choice[r]]


def _probabilities(log_b: np.ndarray) -> np.ndarray:
    """Log-beliefs [R, S] as normalised probabilities."""
    e = np.exp(log_b - np.max(log_b, axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


class _UserFilters:
    """The simulated users: Bayes-filter users (sparse or dense) as arrays, others one by
    one. Their filters are the users' own operations, row by row (the measured
    ``belief_true`` agrees bit for bit); the logits of Eq. 4 are ``log(b . pi)``."""

    def __init__(self, users: list, dense_users: tuple, sparse_users: tuple, table: _Table):
        self.users, self.table, self.predict = users, table, _Predict()
        self.models: dict[int, _Model] = {}
        for i, u in enumerate(users):
            if type(u) in sparse_users:
                self.models[i] = _Model.of_sparse(u.model)
            elif type(u) in dense_users:
                self.models[i] = _Model.of_dense(u.log_init, u.log_trans, u.log_obs)
        n_states = next((m.init.shape[0] for m in self.models.values()), 0)
        self.belief = np.zeros((len(users), n_states))  # log-beliefs, rows of the filtering users
        self.started = np.zeros(len(users), dtype=bool)
        self._pi: dict[int, tuple[Any, np.ndarray]] = {}

    def internal_measures(self, i: int, info: dict) -> dict:
        if i in self.models:
            return {"belief_true": float(self.belief[i, int(info["state"])])} if self.started[i] else {}
        internal = getattr(self.users[i], "internal_measures", None)
        return {} if internal is None else internal(info)

    def _policy(self, i: int) -> tuple[int, np.ndarray]:
        """pi(a | s) [S, A] of row i's task (made once per policy array), and its key."""
        u = self.users[i]
        log_pi = u.log_policy if self.models[i].sparse else u.log_policies[u.task]
        hit = self._pi.get(id(log_pi))
        if hit is None or hit[0] is not log_pi:
            hit = self._pi[id(log_pi)] = (log_pi, np.exp(log_pi))
        return id(log_pi), hit[1]

    def act(self, rows: list[int], shown: list) -> list:
        actions: list = [None] * len(self.users)
        filt, fresh, moved, acts = [], [], [], []
        for i in rows:
            u = self.users[i]
            if i not in self.models:
                actions[i] = u.act(shown[i])
                continue
            if not self.started[i] or (u.forget and u.rng.random() < u.forget):  # the draw act() makes, in its place
                fresh.append(len(filt))
            else:
                moved.append(len(filt))
                acts.append(u.last_action)
            filt.append(i)
        if not filt:
            return actions
        x = np.empty((len(filt), self.belief.shape[1]))
        for r in fresh:
            x[r] = self.models[filt[r]].init
        if moved:
            x[moved] = self.predict(self.belief[[filt[r] for r in moved]], [self.models[filt[r]] for r in moved], acts)
        index = [self.table.index(self.models[i], int(shown[i])) for i in filt]  # (may grow the table)
        x += self.table.log[index]
        sparse = np.array([self.models[i].sparse for i in filt])
        belief, weights = np.empty_like(x), np.empty_like(x)
        if sparse.any():
            belief[sparse], weights[sparse] = _sparse_normalize(x[sparse])
        if not sparse.all():
            belief[~sparse] = _normalize(x[~sparse], False)
            weights[~sparse] = np.exp(belief[~sparse] - belief[~sparse].max(axis=1, keepdims=True))
        self.belief[filt] = belief
        self.started[filt] = True
        groups: dict[int, tuple[np.ndarray, list[int]]] = {}
        for r, i in enumerate(filt):
            key, pi = self._policy(i)
            groups.setdefault(key, (pi, []))[1].append(r)
        logits = np.empty((len(filt), next(iter(groups.values()))[0].shape[1]))
        with np.errstate(divide="ignore"):
            for pi, members in groups.values():  # Eq. 4: log sum_s pi(a|s) b(s), up to a constant per row
                logits[members] = np.log(weights[members] @ pi)
        for r, i in enumerate(filt):
            u = self.users[i]
            row = logits[r] if u.temperature == 1.0 else logits[r] / u.temperature
            u.log_belief = belief[r]
            a = int(np.argmax(row + u.rng.gumbel(size=row.shape)))
            if u.lapse and u.rng.random() < u.lapse:
                a = int(u.rng.integers(len(row)))
            u.last_action = actions[i] = a
        return actions


def _sparse_normalize(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`assistant.sparse.normalize` along the last axis, step for step (the same numbers),
    and its exp(x - max x), the belief up to a factor per row (for the policy)."""
    m = np.max(x, axis=-1, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    e = np.exp(x - m)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.log(np.sum(e, axis=-1, keepdims=True)) + m
        out = x - z
    return np.where(np.isfinite(z), out, -np.inf), e
