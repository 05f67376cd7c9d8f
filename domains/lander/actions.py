"""The tilt lander's actions (kept apart from the environment so naming them loads no Box2D)."""

NOOP, LEFT, RIGHT = 0, 1, 2
ACTION_NAMES = ("none", "left thruster", "right thruster")
