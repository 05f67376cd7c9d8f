"""The participant's keys and the continuous action they become (light: plugin.py imports it).

As in the original study: steering +-0.25 while an arrow key is held (a press starts it, a
release stops it) and the gas pulsed automatically, so a key state and the step index fix
the action the car gets. The assistant's world model is trained on and rolled forward with
exactly these continuous actions (`continuous_action`).
"""

from __future__ import annotations

import numpy as np

NOOP, LEFT, RIGHT = 0, 1, 2
N_ACTIONS = 3
ACTION_NAMES = ("none", "left", "right")
STEER = 0.25
GAS = 1.0  # while the pulse is on (gym ramps a wheel's gas up by 0.1 a step and cuts it at once)
GAS_PERIOD = 3  # the gas is on for GAS_ON of every GAS_PERIOD steps: about 40 units/s on the road
GAS_ON = 2


def gas_at(t: int) -> float:
    return GAS if int(t) % GAS_PERIOD < GAS_ON else 0.0


def continuous_action(key: int, t: int) -> np.ndarray:
    """gym's (steer, gas, brake) for key ``key`` at step ``t`` (negative steer: left)."""
    steer = {NOOP: 0.0, LEFT: -STEER, RIGHT: STEER}[int(key)]
    return np.array([steer, gas_at(t), 0.0], dtype=np.float32)
