"""Simulated 2D-navigation episodes stepped together (`GridNavPlugin.run_batch`).

Each job is one episode of `assistant.loop.run_episode` with a `GridNavEnv`, one of the
domain's conditions and a `users.BayesFilterUser`; here all of them advance one step at
a time together. The filters of every episode (the assistant's, its prediction of the
user's, and the simulated user's own) are rows of one array per step, the
observation synthesis of Eq. 3 scores every episode's candidates at once, and the
models are grouped: episodes that share a user model (or an action) share one matrix
product. Every random draw still comes from the episode's own generators, in the order
the one-at-a-time path makes them, so a batched episode is the same episode
(`tests/test_batched_simulation.py` compares the two paths and replays the store).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np
from gymnasium.utils import seeding
from scipy.special import logsumexp

from assistant.bayes import normalize
from assistant.divergence import categorical_kl
from assistant.loop import Episode, Step
from domains.base import BatchedEpisode, EpisodeJob
from domains.gridnav.env import EPISODE_STEPS, GOAL_REWARD
from domains.gridnav.user_model import INITIAL_THETA, models_of
from domains.gridnav.users import SIMULATED_USERS, make_bayes_user, truthful_answer

BATCHED_CONDITIONS = ("unassisted", "random", "naive_ase", "ase", "ase_fixed")
FILTERING = ("naive_ase", "ase", "ase_fixed")


def supports(jobs: list[EpisodeJob]) -> bool:
    """Jobs this module can step: the domain's own conditions and Bayes-filter users."""
    return all(
        j.condition in BATCHED_CONDITIONS and j.user.make is make_bayes_user and any(j.user is u for u in SIMULATED_USERS.values())
        for j in jobs
    )


@dataclass
class _Models:
    """Distinct (log_init, exp(log_trans), log_obs.T) triples and which row uses which."""

    init: list = field(default_factory=list)
    trans: list = field(default_factory=list)  # [A, S, S'] probabilities
    obs_t: list = field(default_factory=list)  # [O, S] log-likelihoods
    log_trans: list = field(default_factory=list)
    _keys: dict = field(default_factory=dict)

    def index(self, key, matrices) -> int:
        if key not in self._keys:
            log_init, log_trans, log_obs = matrices()
            self._keys[key] = len(self.init)
            self.init.append(log_init)
            self.log_trans.append(log_trans)
            self.trans.append(np.exp(log_trans))
            self.obs_t.append(np.ascontiguousarray(log_obs.T))
        return self._keys[key]


def _predict(log_b: np.ndarray, model: np.ndarray, actions: np.ndarray, trans: list) -> np.ndarray:
    """`assistant.bayes.predict` for every row: row i through ``trans[model[i]][actions[i]]``."""
    m = np.max(log_b, axis=-1, keepdims=True)
    p = np.exp(log_b - m)
    out = np.empty_like(p)
    n_actions = trans[0].shape[0]
    keys = model * n_actions + actions
    for key in np.unique(keys):
        rows = np.flatnonzero(keys == key)
        out[rows] = p[rows] @ trans[key // n_actions][key % n_actions]
    with np.errstate(divide="ignore"):
        return np.log(out) + m


def _likelihood(model: np.ndarray, obs: np.ndarray, obs_t: list) -> np.ndarray:
    """log p(obs_i | s) under row i's model: [B, S] (``obs`` [B]) or [B, K, S] (``obs`` [B, K])."""
    out = np.empty((*obs.shape, obs_t[0].shape[1]))
    for k in np.unique(model):
        rows = np.flatnonzero(model == k)
        out[rows] = obs_t[k][obs[rows]]
    return out


def run_batch(jobs: list[EpisodeJob]) -> list[BatchedEpisode]:
    """Every job's episode, as `run_episode` would have run it alone (see the module doc)."""
    groups: dict[str, list[int]] = {}
    for i, job in enumerate(jobs):  # one world (layout, dynamics noise) per group
        groups.setdefault(job.options.model_dump_json(), []).append(i)
    out: list[BatchedEpisode | None] = [None] * len(jobs)
    for rows in groups.values():
        for i, result in zip(rows, _run_group([jobs[i] for i in rows])):
            out[i] = result
    return out


@dataclass(frozen=True)
class _Tables:
    """A world's lookups as arrays, made once per world: what is in front of each state
    (as lists, as the env draws from them, and padded to [S, K]), the next state [S, A],
    cell distances [S, S] and the assistant's evidence by true state [S, S]."""

    visible: list
    cand_pad: np.ndarray
    cand_len: np.ndarray
    next_state: np.ndarray
    cell_dist: np.ndarray
    evidence: np.ndarray

    @classmethod
    def of(cls, models) -> _Tables:
        if getattr(models, "_batch_tables", None) is None:
            world = models.world
            visible = [world.visible(s) for s in range(world.n_states)]
            k_max = max(len(v) for v in visible)
            models._batch_tables = cls(
                visible,
                np.array([v + [v[0]] * (k_max - len(v)) for v in visible]),  # padded with a real candidate
                np.array([len(v) for v in visible]),
                np.array([[world.next_state(s, a) for a in range(world.n_actions)] for s in range(world.n_states)]),
                np.array([[world.cell_distance(s, g) for g in range(world.n_states)] for s in range(world.n_states)], dtype=float),
                np.array([models._evidence(None, {"visible": v}) for v in visible]),
            )
        return models._batch_tables


def _run_group(jobs: list[EpisodeJob]) -> list[BatchedEpisode]:
    options = jobs[0].options
    models = models_of(options)
    world = models.world
    n = len(jobs)
    tables = _Tables.of(models)
    visible, cand_pad, cand_len = tables.visible, tables.cand_pad, tables.cand_len
    next_state, cell_dist, evidence = tables.next_state, tables.cell_dist, tables.evidence
    k_max = cand_pad.shape[1]
    problem = models.problem

    # -- the envs (gymnasium seeds its generator the same way) -------------------------------
    env_rng = [seeding.np_random(j.seeds["env"])[0] for j in jobs]
    start, goal = np.zeros(n, dtype=int), np.zeros(n, dtype=int)
    for i, job in enumerate(jobs):
        while True:
            s0, g0 = (int(v) for v in env_rng[i].integers(0, world.n_states, size=2))
            if cell_dist[s0, g0] > 0:
                break
        ro = job.reset_options or {}
        start[i], goal[i] = int(ro.get("start", s0)), int(ro.get("goal", g0))
        if cell_dist[start[i], goal[i]] == 0:
            raise ValueError("start and goal must be at different positions")
    state = start.copy()
    d0 = cell_dist[start, goal]
    obs = np.array([int(env_rng[i].choice(visible[state[i]])) for i in range(n)])

    # -- the assistants ----------------------------------------------------------------------
    a_rng = [np.random.default_rng(j.seeds["assistant"]) for j in jobs]
    kinds = [j.condition for j in jobs]
    filt = np.array([k in FILTERING for k in kinds])
    um = _Models()

    def assistant_model(job: EpisodeJob):
        if job.condition == "naive_ase":
            theta = INITIAL_THETA
        elif job.condition == "ase_fixed":
            theta = job.options.fixed_theta
        else:  # ase: the loaded version
            return um.index(("loaded", id(job.user_model)), job.user_model.matrices)
        return um.index(("theta", float(theta)), partial(models.user_matrices, float(theta)))

    a_model = np.array([assistant_model(j) if f else 0 for j, f in zip(jobs, filt)], dtype=int)
    a_log_trans_true = np.exp(problem.log_trans)
    belief = normalize(problem.log_init[None, :] + evidence[state])  # the assistant's own (rows not filtering unused)
    user_prior = np.array([um.init[a_model[i]] if filt[i] else problem.log_init for i in range(n)])
    user_pred = np.zeros_like(user_prior)  # its prediction of the user's posterior

    def synthesize(active: np.ndarray) -> np.ndarray:
        """Eq. 3 for the filtering rows in ``active``; the others pass on the ambient one."""
        shown = obs.copy()
        for i in active[np.isin(kinds_arr[active], ("random",))]:
            shown[i] = int(a_rng[i].choice(np.asarray(visible[state[i]])))
        rows = active[filt[active]]
        if rows.size == 0:
            return shown
        cands = cand_pad[state[rows]]  # [R, K]
        post = normalize(user_prior[rows][:, None, :] + _likelihood(a_model[rows], cands, um.obs_t), axis=-1)
        scores = categorical_kl(belief[rows][:, None, :], post)
        scores[np.arange(k_max)[None, :] >= cand_len[state[rows]][:, None]] = np.inf
        best = scores.min(axis=1, keepdims=True)
        tied = np.isclose(scores, best, rtol=1e-6, atol=1e-9) | (scores == best)
        for r, i in enumerate(rows):
            t = np.flatnonzero(tied[r])
            k = int(t[0] if len(t) == 1 else a_rng[i].choice(t))
            shown[i] = int(cands[r, k])
            user_pred[i] = post[r, k]
        return shown

    kinds_arr = np.array(kinds)

    # -- the simulated users -------------------------------------------------------------------
    u_rng = [np.random.default_rng(j.seeds["user"]) for j in jobs]
    uu = _Models()
    u_model = np.array(
        [
            uu.index(
                ("user", j.user_options.theta, j.user_options.dyn_smoothing),
                partial(models.user_matrices, j.user_options.theta, j.user_options.dyn_smoothing),
            )
            for j in jobs
        ],
        dtype=int,
    )
    lapse = np.array([j.user_options.lapse for j in jobs])
    forget = np.array([getattr(j.user_options, "forget", 0.0) for j in jobs])
    temperature = np.array([getattr(j.user_options, "temperature", 1.0) for j in jobs])
    u_belief = np.zeros((n, world.n_states))
    last_action = np.zeros(n, dtype=int)
    policies = models.log_policies  # [G, S, A]
    n_actions = world.n_actions

    episodes = [Episode(task=int(goal[i]), seed=j.seeds["env"]) for i, j in enumerate(jobs)]
    active = np.arange(n)
    shown = synthesize(active)
    t = 0
    while active.size:
        # the users act on what they were shown
        if t == 0:
            prior = np.array([uu.init[u_model[i]] for i in active])
        else:
            prior = _predict(u_belief[active], u_model[active], last_action[active], uu.trans)
            for r, i in enumerate(active):
                if forget[i] and u_rng[i].random() < forget[i]:  # a lapse of memory
                    prior[r] = uu.init[u_model[i]]
        post = normalize(prior + _likelihood(u_model[active], shown[active], uu.obs_t))
        u_belief[active] = post
        logits = logsumexp(policies[goal[active]] + post[:, :, None], axis=1) / temperature[active][:, None]
        for r, i in enumerate(active):
            a = int(np.argmax(logits[r] + u_rng[i].gumbel(size=n_actions)))
            if lapse[i] and u_rng[i].random() < lapse[i]:
                a = int(u_rng[i].integers(n_actions))
            last_action[i] = a
        # the envs step
        acts = last_action[active]
        before = state[active]
        after = next_state[before, acts]
        state[active] = after
        new_obs = np.array([int(env_rng[i].choice(visible[state[i]])) for i in active])
        at_goal = after == goal[active]
        distance = cell_dist[after, goal[active]] / d0[active]
        t += 1
        done = np.zeros(active.size, dtype=bool)
        for r, i in enumerate(active):
            measures = {"distance": float(distance[r]), "at_goal": bool(at_goal[r]), "belief_true": float(u_belief[i, before[r]])}
            episodes[i].steps.append(
                Step(
                    t=t - 1,
                    ambient=int(obs[i]),
                    shown=int(shown[i]),
                    action=int(acts[r]),
                    reward=float(GOAL_REWARD if at_goal[r] else 0.0),
                    measures=measures,
                )
            )
            terminated = jobs[i].options.end_at_goal and bool(at_goal[r])
            done[r] = terminated or t >= EPISODE_STEPS
        obs[active] = new_obs
        active = active[~done]
        if not active.size:
            break
        # the assistants see the new ambient observation
        rows = active[filt[active]]
        if rows.size:
            a_acts = last_action[rows]
            prior_a = _predict(belief[rows], np.zeros(rows.size, dtype=int), a_acts, [a_log_trans_true])
            belief[rows] = normalize(prior_a + evidence[state[rows]])
            user_prior[rows] = _predict(user_pred[rows], a_model[rows], a_acts, um.trans)
        shown = synthesize(active)
    return [BatchedEpisode(ep, partial(truthful_answer, int(goal[i]))) for i, ep in enumerate(episodes)]
