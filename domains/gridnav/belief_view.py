"""The experimenter's live belief view of gridnav: belief heatmaps over the 5 x 5 grid."""

from __future__ import annotations

import numpy as np

from domains.belief_maps import draw_belief_maps


def draw_gridnav_beliefs(world, assistant: np.ndarray, user: np.ndarray, state: int) -> np.ndarray:
    """The assistant's and the predicted participant's belief (log-probabilities over
    poses), each summed over headings per cell; the true cell marked."""
    xy = np.asarray([world.pose(s)[:2] for s in range(world.n_states)])
    x, y, _ = world.pose(state)
    return draw_belief_maps(xy, world.size, world.size, np.exp(assistant), np.exp(user), (x, y), cell_px=48)
