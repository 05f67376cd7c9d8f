"""The indoor floor, its pose graph, the ray-cast view and `ase/IndoorNav-v0`."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import domains  # noqa: F401  (registers the gymnasium ids)
from assistant.bayes import predict
from assistant.sparse import predict_deterministic
from domains.indoor.env import NOTHING, IndoorNavEnv, bits, categories_of
from domains.indoor.floorplan import CAT, CATEGORIES, FURNITURE, WALL, generate
from domains.indoor.user_model import models_for
from domains.indoor.world import FORWARD, STAY, TURN_LEFT, TURN_RIGHT, IndoorWorld


@pytest.fixture(scope="module")
def world():
    return models_for().world


def test_default_floor_has_the_papers_size(world):
    assert 1500 <= world.n_states <= 1800
    assert world.n_states == 1640  # the paper's count, as it happens
    assert len(CATEGORIES) == 34 and world.n_categories == 34
    # every category is on the floor and in view from somewhere
    assert world.visible_mask.any(axis=0).all(), [c for c, v in zip(CATEGORIES, world.visible_mask.any(axis=0)) if not v]
    names = {r.name for r in world.plan.rooms}
    assert {"bedroom", "bathroom", "kitchen", "living room", "office", "hall"} <= names


def test_generator_is_deterministic_and_seeded():
    a, b, c = generate(0), generate(0), generate(1)
    assert np.array_equal(a.kind, b.kind) and np.array_equal(a.category, b.category)
    assert not np.array_equal(a.kind, c.kind)
    for seed in range(4):  # other seeds: also in range, also connected
        w = IndoorWorld(generate(seed))
        assert 1500 <= w.n_states <= 1800 and w.cell_distance.max() > 0


def test_dynamics(world):
    s = world.state(*world.pose(0))
    assert (world.next_state[STAY] == np.arange(world.n_states)).all()
    for a, b in ((TURN_LEFT, TURN_RIGHT), (TURN_RIGHT, TURN_LEFT)):
        assert (world.next_state[b][world.next_state[a]] == np.arange(world.n_states)).all()
    # forward into a wall or furniture stays put; otherwise moves one cell
    blocked = moved = 0
    for s in range(world.n_states):
        x, y, h = world.pose(s)
        nx, ny, nh = world.pose(world.next_state[FORWARD, s])
        assert nh == h and abs(nx - x) + abs(ny - y) in (0, 1)
        if (nx, ny) == (x, y):
            blocked += 1
        else:
            moved += 1
    assert blocked > 100 and moved > 1000


def test_sparse_prediction_matches_the_dense_one(world):
    rng = np.random.default_rng(0)
    n = world.n_states
    log_b = np.log(rng.dirichlet(np.ones(n)))
    eps = 0.2
    for a in range(4):
        dense = np.full((n, n), eps / n)
        dense[np.arange(n), world.next_state[a]] += 1 - eps
        np.testing.assert_allclose(predict_deterministic(log_b, world.next_state[a], eps), predict(log_b, np.log(dense)), atol=1e-9)


def test_view_shares(world):
    share = world.view_share
    np.testing.assert_allclose(share.sum(axis=1), 1.0)
    assert (share >= 0).all()
    plan = world.plan
    for s in range(world.n_states):
        x, y, h = world.pose(s)
        dx, dy = ((0, -1), (1, 0), (0, 1), (-1, 0))[h]
        kind, cat = plan.kind[y + dy, x + dx], plan.category[y + dy, x + dx]
        if kind == WALL and cat == CAT["wall"]:  # nose to a bare wall: it fills the middle of the view
            assert share[s, CAT["wall"]] > 0.5, (x, y, h)
        if kind == FURNITURE:  # the piece right in front is the most visible thing besides structure
            furniture = share[s].copy()
            furniture[[CAT[c] for c in ("wall", "floor", "ceiling", "door", "window", "painting")]] = 0
            assert furniture.argmax() == cat, (x, y, h, CATEGORIES[cat])
    # structure fills most of the view on average: the ambient report is mostly uninformative
    assert share[:, [CAT["wall"], CAT["floor"], CAT["ceiling"]]].sum(axis=1).mean() > 0.7
    # a bed is seen only from rooms with a bed in them, or through a doorway
    bed = world.visible_mask[:, CAT["bed"]]
    rooms = {plan.room_name(*world.pose(s)[:2]) for s in np.flatnonzero(bed)}
    assert "bedroom" in rooms and rooms <= {"bedroom", "hall", "doorway"}


def test_env_passes_gymnasium_check():
    env = gym.make("ase/IndoorNav-v0")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.unwrapped.render_mode is None
    env.close()


def test_ambient_reports_follow_the_view_shares(world):
    env = IndoorNavEnv(world=world, obs_every=1)
    obs, info = env.reset(seed=3)
    counts = np.zeros(world.n_categories)
    for _ in range(4000):
        env.t = 0  # stay at the start pose and draw again
        o = env._observe()
        (k,) = categories_of(o)
        counts[k] += 1
    assert set(np.flatnonzero(counts)) <= set(info["visible"])
    np.testing.assert_allclose(counts / counts.sum(), world.obs_prob[info["state"]], atol=0.03)


def test_reports_every_n_steps_and_nothing_between(world):
    env = IndoorNavEnv(world=world, obs_every=5)
    obs, info = env.reset(seed=1)
    seen = [obs]
    for t in range(1, 20):
        obs, _, term, trunc, info = env.step(STAY)
        seen.append(obs)
        assert info["report"] == (t % 5 == 0) and info["visible_bits"] == bits(info["visible"])
    assert all(o != NOTHING for o in seen[::5]) and all(o == NOTHING for i, o in enumerate(seen) if i % 5)


def _pose_steps(world, start: int, goal: int) -> int:
    """Fewest actions from pose ``start`` to pose ``goal`` (breadth-first over next_state)."""
    frontier, seen, d = [start], {start}, 0
    while goal not in seen:
        d += 1
        frontier = [int(n) for s in frontier for n in world.next_state[:, s] if int(n) not in seen]
        seen.update(frontier)
    return d


def test_soft_optimal_policy_walks_shortest_paths_and_the_episode_ends_at_the_goal(world):
    models = models_for()
    env = IndoorNavEnv(world=world)
    for seed in range(5):
        env.reset(seed=seed)
        pol = models.log_policy(env.goal)
        steps, term = 0, False
        while not term:
            _, r, term, trunc, info = env.step(int(np.argmax(pol[env.state])))
            steps += 1
            assert not trunc
        assert info["at_goal"] and info["distance"] == 0 and r == 0.0
        assert steps == _pose_steps(world, env.start, env.goal)
    assert models.log_policy(env.goal) is pol  # cached per goal


def test_truncated_after_100_steps(world):
    env = IndoorNavEnv(world=world)
    env.reset(seed=8)
    for _ in range(100):
        _, _, term, trunc, _ = env.step(STAY)
    assert trunc and not term and env.t == 100
    with pytest.raises(ValueError):
        env.step(7)
