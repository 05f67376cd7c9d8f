"""What the indoor user is told: a set of object categories, as a bit mask (0: nothing).

Apart from the env so that the screen (`domains.indoor.render`) reads reports without
importing the env that draws with it.
"""

from __future__ import annotations

from domains.indoor.floorplan import N_CATEGORIES

NOTHING = 0  # the empty set: no report this step


def bits(categories) -> int:
    """An observation (a set of categories) as a bit mask: bit k is category k."""
    out = 0
    for k in categories:
        out |= 1 << int(k)
    return out


def categories_of(obs: int) -> list[int]:
    """The categories of an observation's bit mask, in order."""
    obs = int(obs)
    return [k for k in range(N_CATEGORIES) if obs >> k & 1]
