"""A tiny real-time domain for testing and benchmarking the browser path (not a study domain).

A dot on a horizontal track, moved by held keys (left/right), stepped at ``rate_hz``. Its
frame is drawn with numpy (cheap, so a benchmark measures the link, not the renderer) and
shows a bar whose length is the step index, so a person can see frames advance.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from domains.base import Controls

LEFT, IDLE, RIGHT = -1, 0, 1


def controls(rate_hz: float = 20.0) -> Controls:
    return Controls(
        keys={"arrowleft": LEFT, "arrowright": RIGHT, "a": LEFT, "d": RIGHT},
        legend={"\u2190 / A": "move left", "\u2192 / D": "move right"},
        realtime=True,
        rate_hz=rate_hz,
        idle_action=IDLE,
    )


class DotEnv(gym.Env):
    """Observation: ``(x, t)``; action in {-1, 0, 1}; truncated after ``max_steps``."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, width: int = 40, max_steps: int = 100):
        self.width = width
        self.max_steps = max_steps
        self.observation_space = spaces.Box(0, max(width, max_steps), shape=(2,), dtype=np.int64)
        self.action_space = spaces.Discrete(3, start=-1)
        self.x = width // 2
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.t = self.width // 2, 0
        return np.array([self.x, self.t]), {"task": None}

    def step(self, action):
        self.x = int(np.clip(self.x + int(action), 0, self.width - 1))
        self.t += 1
        return np.array([self.x, self.t]), 0.0, False, self.t >= self.max_steps, {}


def make_screen(width: int = 40, max_steps: int = 100, size: tuple[int, int] = (300, 400)):
    """``screen(shown) -> [H, W, 3]`` for `DotEnv` observations, ``size`` = (H, W)."""
    h, w = size

    def screen(shown) -> np.ndarray:
        x, t = int(shown[0]), int(shown[1])
        img = np.full((h, w, 3), 245, dtype=np.uint8)
        img[h // 2 - 2 : h // 2 + 2, :] = 200
        cx = int((x + 0.5) / width * w)
        r = max(4, h // 20)
        img[h // 2 - r : h // 2 + r, max(0, cx - r) : cx + r] = (40, 110, 220)
        img[h - 12 : h - 4, 4 : 4 + int((w - 8) * min(1.0, t / max_steps))] = (46, 160, 80)
        return img

    return screen
