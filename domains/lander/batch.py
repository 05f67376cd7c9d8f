"""Simulated tilt-lander episodes stepped together (`LanderPlugin.run_batch`).

Each job is one episode of `assistant.loop.run_episode` with a `TiltLanderEnv`, the
unassisted or the ASE condition and a `users.TiltUser`; here all of them advance one step
at a time together. Box2D steps each env on its own (the physics is the floor; a
gymnasium vector env would only add its own bookkeeping, the envs already step in one
loop); around it every step is rows of arrays: the needle as drawn, the users' perception
and their hard-coded policy. ASE's shown angle (Eq. 3 with the perceived angle as the
belief: the inverse of the row's perception model at the true angle) is one call of the
model's own ``inverse`` per row and step, on one number as the one-at-a-time path calls it:
numpy may compute the logarithm of an array with SIMD code that differs in the last bit
from its one-number path on some CPUs (AVX-512), and exactness matters more than the few
microseconds a vectorised call would save. Every random draw still comes from the episode's own generators: gym's
for the physics, the user's in the order `TiltUser.act` draws (noise, then the lapse
coin, the key and how long it is held), so a batched episode is the same episode
(`tests/test_lander_batch.py` compares the two paths and replays the store).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from assistant.loop import Episode, Step
from domains.base import BatchedEpisode, EpisodeJob
from domains.lander.actions import LEFT, N_ACTIONS, NOOP, RIGHT
from domains.lander.indicator import displayed
from domains.lander.users import SIMULATED_USERS

BATCHED_CONDITIONS = ("unassisted", "ase")


def supports(jobs: list[EpisodeJob]) -> bool:
    """Jobs this module can step: the domain's conditions and its own simulated users."""
    return all(j.condition in BATCHED_CONDITIONS and any(j.user is u for u in SIMULATED_USERS.values()) for j in jobs)


def _groups(keys: list) -> list[np.ndarray]:
    """Row indices per distinct key, in order of first appearance."""
    out: dict = {}
    for i, key in enumerate(keys):
        out.setdefault(key, []).append(i)
    return [np.array(rows, dtype=int) for rows in out.values()]


def run_batch(jobs: list[EpisodeJob], make_env: Callable, measure: Callable[[dict, int, dict], dict]) -> list[BatchedEpisode]:
    """Every job's episode, as `run_episode` would have run it alone (see the module doc);
    ``make_env(options)`` and ``measure(info, action, next_info)`` are the plugin's."""
    n = len(jobs)
    envs = [make_env(j.options) for j in jobs]
    try:
        return _run(jobs, envs, measure, n)
    finally:
        for env in envs:
            env.close()


def _run(jobs: list[EpisodeJob], envs: list, measure: Callable, n: int) -> list[BatchedEpisode]:
    users = [j.user.make(j.options, j.user_options, np.random.default_rng(j.seeds["user"])) for j in jobs]
    # the users' perception, vectorised over the rows that share a user, its options and the needle's dead zone
    u_groups = _groups([(id(j.user), j.user_options.model_dump_json(), users[i].dead_zone) for i, j in enumerate(jobs)])
    # ASE's inverse per row (see the module doc); unassisted rows show the true angle
    ase = np.array([j.condition == "ase" for j in jobs])
    noise_sd = np.array([u.noise_sd for u in users])
    lapse = np.array([u.lapse for u in users])
    lapse_steps = np.array([u.lapse_steps for u in users])
    threshold = np.array([u.threshold for u in users])
    rngs = [u.rng for u in users]
    held_key = np.full(n, -1, dtype=int)  # a lapse's key held for more steps (-1: none)
    held_left = np.zeros(n, dtype=int)

    obs: list = [None] * n
    info: list = [None] * n
    episodes = []
    for i, (job, env) in enumerate(zip(jobs, envs)):
        obs[i], info[i] = env.reset(seed=job.seeds["env"], options=job.reset_options)
        episodes.append(Episode(task=info[i].get("task"), seed=job.seeds["env"]))
        users[i].reset(info[i].get("task"))
    angle = np.array([float(inf["angle"]) for inf in info])

    def assist(active: np.ndarray) -> np.ndarray:
        shown = angle.copy()
        for i in active[ase[active]]:
            shown[i] = float(jobs[i].user_model.inverse(float(angle[i])))
        return shown

    active = np.arange(n)
    shown = assist(active)
    t = 0
    while active.size:
        # the users perceive the needle as drawn, with their own noise, and act
        perceived = np.empty(n)
        for rows in u_groups:
            rows = rows[np.isin(rows, active)]
            if rows.size:
                user = users[rows[0]]
                perceived[rows] = user.perceive(displayed(shown[rows], user.dead_zone))
        noise = np.empty(active.size)
        forced = np.full(active.size, -1, dtype=int)  # a lapse's key (-1: the policy acts)
        for r, i in enumerate(active):
            rng = rngs[i]
            noise[r] = rng.normal(0.0, noise_sd[i])
            if held_key[i] >= 0:
                forced[r] = held_key[i]
                held_left[i] -= 1
                if held_left[i] <= 0:
                    held_key[i] = -1
                continue
            if rng.random() < lapse[i]:
                forced[r] = key = int(rng.integers(N_ACTIONS))
                if lapse_steps[i] > 1:  # held for a geometric number of steps with this mean
                    steps = int(rng.geometric(1.0 / lapse_steps[i]))
                    if steps > 1:
                        held_key[i], held_left[i] = key, steps - 1
        p = perceived[active] + noise
        thr = threshold[active]
        policy = np.where(p > thr, RIGHT, np.where(p < -thr, LEFT, NOOP))
        actions = np.where(forced >= 0, forced, policy)
        # the envs step
        done = np.zeros(active.size, dtype=bool)
        for r, i in enumerate(active):
            a = int(actions[r])
            next_obs, reward, terminated, truncated, next_info = envs[i].step(a)
            m = measure(info[i], a, next_info)
            m["perceived"] = float(p[r])  # TiltUser.internal_measures
            episodes[i].steps.append(Step(t=t, ambient=obs[i], shown=float(shown[i]), action=a, reward=float(reward), measures=m))
            done[r] = terminated or truncated
            obs[i], info[i] = next_obs, next_info
            angle[i] = float(next_info["angle"])
        active = active[~done]
        t += 1
        if active.size:
            shown = assist(active)
    return [BatchedEpisode(ep, users[i].answer_task) for i, ep in enumerate(episodes)]
