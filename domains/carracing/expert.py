"""The privileged track-following controller that drives the world model's rollouts.

It reads what no participant sees (the track's centre line, the car's pose) and steers
toward a point a few track points ahead, pressing the same three keys a person has
(`domains.carracing.actions`). Steering noise makes the data cover recoveries: now and
then a random key is held for a few steps.
"""

from __future__ import annotations

import math

import numpy as np

from domains.carracing.actions import LEFT, NOOP, RIGHT

LOOKAHEAD = 5  # track points ahead (each about 3.5 world units)
THRESHOLD = 0.06  # rad of heading error below which it does not steer


def heading_error(env, lookahead: int = LOOKAHEAD) -> float:
    """Signed angle (rad, positive: the target is to the left) from the car's heading to
    the track point ``lookahead`` points past the nearest one."""
    u = env.unwrapped
    pos = np.asarray(u.car.hull.position, dtype=np.float64)
    centre = u._centre
    i = int(((centre - pos) ** 2).sum(axis=1).argmin())
    tx, ty = centre[(i + lookahead) % len(centre)]
    fwd = u.car.hull.GetWorldVector((0.0, 1.0))
    want = math.atan2(ty - pos[1], tx - pos[0])
    have = math.atan2(fwd[1], fwd[0])
    return (want - have + math.pi) % (2 * math.pi) - math.pi


def expert_key(env, threshold: float = THRESHOLD) -> int:
    err = heading_error(env)
    if err > threshold:
        return LEFT
    if err < -threshold:
        return RIGHT
    return NOOP


class NoisyExpert:
    """`expert_key` with steering noise: with probability ``noise`` per step a random key
    is held for a geometric number of steps (mean ``hold``)."""

    def __init__(self, rng: np.random.Generator, noise: float = 0.05, hold: float = 4.0):
        self.rng, self.noise, self.hold = rng, float(noise), float(hold)
        self._held: tuple[int, int] | None = None

    def __call__(self, env) -> int:
        if self._held is not None:
            key, left = self._held
            self._held = (key, left - 1) if left > 1 else None
            return key
        if self.noise and self.rng.random() < self.noise:
            key = int(self.rng.integers(3))
            steps = int(self.rng.geometric(1.0 / self.hold))
            self._held = (key, steps - 1) if steps > 1 else None
            return key
        return expert_key(env)
