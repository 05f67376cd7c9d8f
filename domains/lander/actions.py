"""The tilt lander's actions and the hard-coded policy (kept apart from the environment and
the torch user model so that naming them loads neither Box2D nor torch)."""

NOOP, LEFT, RIGHT = 0, 1, 2
ACTION_NAMES = ("none", "left thruster", "right thruster")
N_ACTIONS = 3
POLICY_THRESHOLD = 0.05  # rad: the perceived tilt at which the hard-coded policy fires a thruster


def hard_policy(perceived: float, threshold: float = POLICY_THRESHOLD) -> int:
    """The hard-coded policy: counter the perceived tilt once past the threshold.

    Tilted counter-clockwise (angle > 0): the right thruster, which turns the lander back
    clockwise; the mirror image for the left thruster.
    """
    if perceived > threshold:
        return RIGHT
    if perceived < -threshold:
        return LEFT
    return NOOP
