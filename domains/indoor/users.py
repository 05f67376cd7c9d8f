"""Simulated participants for indoor navigation: the paper's bandwidth-limited user, the
sparse tabular kind's Bayes-filter user (`domains.kinds.sparse_tabular.SparseFilterUser`)
with theta = 0: it knows the map, ignores any observation of more than one object, and
walks soft-shortest paths (Eq. 4, a constant cost per step).

Light on purpose (numpy and pydantic at import): protocol checks list the simulated users.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from domains.base import SimulatedUser
from domains.kinds.sparse_tabular import SparseFilterUser, make_sparse_user
from domains.kinds.tabular import BayesUserOptions


class MapUserOptions(BayesUserOptions):
    theta: float = Field(
        0.0, ge=0.0, le=1.0, description="how much of a multi-object observation the user takes in (0: ignores it, the bandwidth limit)"
    )


def make_map_user(options, user: MapUserOptions, rng: np.random.Generator) -> SparseFilterUser:
    from domains.indoor.user_model import models_of

    return make_sparse_user(models_of(options), user, rng)


SIMULATED_USERS = {
    "bandwidth": SimulatedUser(
        MapUserOptions,
        make_map_user,
        "knows the map, ignores any observation of more than one object (theta = 0), walks soft-shortest paths",
    ),
}
