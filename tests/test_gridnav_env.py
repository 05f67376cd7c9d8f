"""The 2D-navigation world, environment and participant screen."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import domains  # noqa: F401  (registers the gymnasium ids)
from domains.gridnav.env import GridNavEnv
from domains.gridnav.render import BORDER_LIT, GOAL, MARKER, SHADE, render_screen
from domains.gridnav.user_model import GridNavModels
from domains.gridnav.world import AMBIGUOUS, FORWARD, KNOWN, TURN_LEFT, TURN_RIGHT, UNKNOWN, WALL, GridWorld


@pytest.fixture(scope="module")
def world():
    return GridWorld()


def test_sizes(world):
    assert world.n_states == 100 and world.n_obs == 78 and world.n_actions == 4


def test_env_passes_gymnasium_checker():
    env = gym.make("ase/GridNav-v0", render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)


def test_objects_are_seen_from_the_neighbouring_cell_when_facing_them(world):
    s = world.state(2, 3, 0)  # at (2, 3) facing north: cell (2, 2) = 12 is in front
    vis = world.visible(s)
    for k in (UNKNOWN, AMBIGUOUS, KNOWN):
        assert world.obs_index(k, 12) in vis
    assert all(world.obs_set(o) != UNKNOWN or o == world.obs_index(UNKNOWN, 12) for o in vis)
    # extra instances of set (b) that sit in cell 12 are visible too
    extras = [j for j in range(25) if world.extra_cells[j] == 12]
    assert {world.obs_index(AMBIGUOUS, j) for j in extras} <= set(vis)


def test_wall_when_facing_out(world):
    s = world.state(0, 0, 3)  # west edge facing west
    assert world.visible(s) == [world.obs_index(k, WALL) for k in range(3)]
    assert world.is_wall(world.obs_index(KNOWN, WALL)) and not world.is_wall(world.obs_index(UNKNOWN, WALL))


def test_set_b_objects_have_two_known_locations_and_set_a_none(world):
    for j in range(25):
        assert len(set(world.known_cells(world.obs_index(AMBIGUOUS, j)))) == 2
        assert world.known_cells(world.obs_index(KNOWN, j)) == [j]
        assert world.known_cells(world.obs_index(UNKNOWN, j)) == []


def test_dynamics(world):
    s = world.state(1, 1, 1)  # facing east
    assert world.pose(world.next_state(s, FORWARD)) == (2, 1, 1)
    assert world.pose(world.next_state(s, TURN_LEFT)) == (1, 1, 0)
    assert world.pose(world.next_state(s, TURN_RIGHT)) == (1, 1, 2)
    edge = world.state(4, 1, 1)
    assert world.next_state(edge, FORWARD) == edge  # bumping into the wall


def test_ambient_observation_is_uniform_over_visible(world):
    env = GridNavEnv(world=world)
    env.reset(seed=0, options={"start": world.state(2, 3, 0), "goal": world.state(0, 0, 0)})
    counts = {}
    for _ in range(2000):
        o = env._observe()
        counts[o] = counts.get(o, 0) + 1
    assert set(counts) == set(world.visible(env.state))
    freq = np.array(list(counts.values())) / 2000
    assert np.all(np.abs(freq - 1 / len(counts)) < 0.05)


def test_episode_length_and_reward():
    env = GridNavEnv()
    obs, info = env.reset(seed=3)
    assert info["distance"] == pytest.approx(1.0)
    for t in range(25):
        obs, r, term, trunc, info = env.step(3)
        assert not term and trunc == (t == 24)
    with pytest.raises(ValueError):
        env.step(7)


def colour_count(img, colour):
    return int(np.all(img == np.array(colour, dtype=np.uint8), axis=-1).sum())


def test_screen_shows_goal_markers_border_and_name(world):
    goal = world.state(1, 1, 2)
    known = render_screen(world, goal, world.obs_index(KNOWN, 7))
    ambiguous = render_screen(world, goal, world.obs_index(AMBIGUOUS, 7))
    unknown = render_screen(world, goal, world.obs_index(UNKNOWN, 7))
    wall = render_screen(world, goal, world.obs_index(KNOWN, WALL))
    assert known.dtype == np.uint8 and known.shape[2] == 3
    assert colour_count(known, GOAL) > 500
    one, two = colour_count(known, MARKER), colour_count(ambiguous, MARKER)
    assert one > 200 and abs(two - 2 * one) < 0.1 * one  # two circles for a non-unique object
    assert colour_count(unknown, MARKER) == 0  # no circle where the user does not know
    assert colour_count(wall, BORDER_LIT) > 5000 and colour_count(known, BORDER_LIT) == one
    assert not np.array_equal(known[-60:], unknown[-60:])  # the name text differs


def test_practice_shading_marks_consistent_poses(world):
    models = GridNavModels(world=world)
    start = world.state(2, 3, 0)
    obs = world.obs_index(KNOWN, 12)
    consistent = models.consistent_states([obs], [])
    assert consistent[start] and consistent.sum() <= 4
    img = render_screen(world, world.state(0, 0, 0), obs, consistent=consistent)
    assert colour_count(img, SHADE) > 100
    # an unknown object rules nothing out for the participant
    assert models.consistent_states([world.obs_index(UNKNOWN, 12)], []).all()
    # after moving, the consistent set follows the dynamics
    after = models.consistent_states([obs, world.obs_index(KNOWN, 7)], [FORWARD])
    assert after[world.next_state(start, FORWARD)]
