"""The lander's tilt needle as an indicator (`domains.kinds.indicator`): the true tilt from
``info["angle"]``, shown anywhere in [-pi, pi], drawn shrunk toward level by the domain's
``dead_zone``. Light (no Box2D, no torch): the plugin, the screen, the simulated users and
the user model all read it."""

from __future__ import annotations

import math

import numpy as np

from domains.kinds.indicator import Indicator


def displayed(angle, dead_zone: float):
    """The needle's angle on screen: ``angle`` shrunk toward level by ``dead_zone``. A float,
    or an array of angles (the batched simulation draws every episode's needle at once)."""
    return np.copysign(np.maximum(np.abs(angle) - dead_zone, 0.0), angle) if dead_zone else angle


def _drawn(shown: float, options) -> float:
    return displayed(float(shown), float(getattr(options, "dead_zone", 0.0) or 0.0))


TILT = Indicator(key="angle", low=-math.pi, high=math.pi, label="tilt", unit="rad", view=(-0.6, 0.6), drawn=_drawn)
