"""Terminal states in soft Q-iteration are absorbing: their reward once, nothing after."""

import numpy as np
import pytest

from assistant.soft_q import log_policy, soft_q_iteration

RIGHT, STAY = 0, 1


def chain() -> tuple[np.ndarray, np.ndarray]:
    """States 0 - 1 - 2 in a row; RIGHT moves one to the right (2 stays), STAY stays.
    Reward 1 on arriving in 2, the goal."""
    trans = np.zeros((2, 3, 3))
    for s in range(3):
        trans[RIGHT, s, min(s + 1, 2)] = 1.0
        trans[STAY, s, s] = 1.0
    return trans, np.array([0.0, 0.0, 1.0])


def test_terminal_goal_by_hand():
    """Two steps of the recursion written out: V1 = (log 2, log(1 + e), 0 at the goal)."""
    trans, reward = chain()
    q = soft_q_iteration(trans, reward, horizon=2, terminal=np.array([False, False, True]))
    v1 = np.array([np.log(2.0), np.log(1.0 + np.e), 0.0])
    expected = np.array(
        [
            [v1[1], v1[0]],  # from 0: RIGHT arrives in 1 (no reward), STAY stays in 0
            [1.0 + v1[2], v1[1]],  # from 1: RIGHT earns the goal's 1 and nothing after
            [0.0, 0.0],  # the goal itself: frozen
        ]
    )
    np.testing.assert_allclose(q, expected, rtol=1e-12)


def test_without_terminal_the_goal_keeps_paying():
    """The same chain with no terminal states: staying at the goal earns 1 per step plus
    the entropy bonus, which is what `terminal` removes."""
    trans, reward = chain()
    q = soft_q_iteration(trans, reward, horizon=2)
    assert q[1, RIGHT] == pytest.approx(1.0 + 1.0 + np.log(2.0))


def test_a_zero_reward_trap_no_longer_attracts():
    """From 1, a trap (3, zero reward) or the goal (2): an absorbing trap is worth 0, while
    a looping one gathers log 2 per step of entropy and beats the goal for a long horizon."""
    trans = np.zeros((2, 4, 4))
    trans[RIGHT, 1, 2] = trans[STAY, 1, 3] = 1.0  # STAY from 1 falls into the trap
    for s in (0, 2, 3):
        trans[:, s, s] = 1.0
    reward = np.array([0.0, 0.0, 1.0, 0.0])
    looping = log_policy(soft_q_iteration(trans, reward, horizon=10, terminal=np.array([0, 0, 1, 0], bool)))
    absorbing = log_policy(soft_q_iteration(trans, reward, horizon=10, terminal=np.array([0, 0, 1, 1], bool)))
    assert looping[1, STAY] > looping[1, RIGHT]
    assert absorbing[1, RIGHT] > absorbing[1, STAY]
    assert np.exp(absorbing[1, RIGHT]) == pytest.approx(np.e / (1 + np.e))


def test_terminal_per_goal():
    """[G, S] terminal: each goal absorbing for its own task only."""
    trans, _ = chain()
    rewards = np.eye(3)
    q = soft_q_iteration(trans, rewards, horizon=3, terminal=np.eye(3, dtype=bool))
    for g in range(3):
        alone = soft_q_iteration(trans, rewards[g], horizon=3, terminal=np.arange(3) == g)
        np.testing.assert_allclose(q[g], alone)
