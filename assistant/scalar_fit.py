"""Maximum likelihood over one bounded scalar: a grid, then bounded Brent between the
best grid point's neighbours.

Where a user-model family has a single interpretable parameter (gridnav's and indoor's
theta in [0, 1]), Eq. 5 is a one-dimensional problem: a handful of likelihood
evaluations find the optimum that Adam through the unrolled filter approaches in about
150 gradient steps, and the grid keeps a second local optimum or a boundary optimum
(theta = 0, a user blind to set (a)) from being missed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from scipy.optimize import minimize_scalar

UNIT_GRID = (0.0, 1e-4, 1e-3, 1e-2, 0.05, 0.2, 0.5, 0.8, 1.0)


def minimise_scalar(nll: Callable[[float], float], grid: Sequence[float] = UNIT_GRID, xatol: float = 1e-5) -> tuple[float, list[float]]:
    """The minimiser of ``nll`` over [grid[0], grid[-1]] and every value tried (the loss
    history a model version keeps). Ties on the grid go to the smaller value."""
    grid = sorted(float(g) for g in grid)
    tried = {g: float(nll(g)) for g in grid}
    best = min(grid, key=lambda g: (tried[g], g))
    i = grid.index(best)
    lo, hi = grid[max(0, i - 1)], grid[min(len(grid) - 1, i + 1)]
    if hi > lo:
        res = minimize_scalar(lambda x: nll(float(x)), bounds=(lo, hi), method="bounded", options={"xatol": xatol})
        if float(res.fun) < tried[best]:
            best = float(res.x)
            tried[best] = float(res.fun)
    return float(best), list(tried.values())
