"""Poses, dynamics and what is in view on a generated floor (`domains.indoor.floorplan`).

A state is a pose: a walkable cell and a heading, ``state = cell * 4 + heading`` with
cells numbered row by row and headings N, E, S, W = 0, 1, 2, 3 (north is up on the map,
y grows downward). Actions: turn left, turn right, forward (blocked by walls and
furniture: you stay), stay. Dynamics are deterministic and kept as an index array
``next_state[a, s]`` (no |S| x |S| x |A| tensor).

The view stands in for Habitat's semantic pixel counts: from the middle of the cell, rays
spread over a 90 degree field of view (90 degrees tall too), one per image column. Each ray meets the first
wall or piece of furniture; a perspective column (eye at half the wall's height) is then
split into floor, the object (up to its height), the wall behind a low object, and
ceiling, and a doorway the ray passes under adds its lintel. A category's share of the
view is its share of all columns. ``visible`` are the categories filling at least
``min_share`` of it; the ambient observation is one of them drawn in proportion to its
share (more pixels, more likely), so walls, floor and ceiling dominate it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from domains.indoor.floorplan import CAT, CATEGORIES, DOOR, FURNITURE, HEIGHT, N_CATEGORIES, WALL, FloorPlan, generate

HEADINGS = ("N", "E", "S", "W")
DELTAS = ((0, -1), (1, 0), (0, 1), (-1, 0))
ACTIONS = ("turn left", "turn right", "forward", "stay")
TURN_LEFT, TURN_RIGHT, FORWARD, STAY = range(4)
N_ACTIONS = 4

_HEIGHTS = np.array([HEIGHT.get(c, 1.0) for c in CATEGORIES])
_DECOR = {CAT["painting"]: 0.4, CAT["window"]: 0.5}  # share of the wall's span they cover
_LINTEL = 0.8  # a doorway's opening, as a fraction of the wall's height
_HALF_VIEW = 1.0  # tan(half the vertical field of view): 90 degrees, Habitat's default camera


@dataclass(frozen=True, eq=False)  # arrays inside: hashed by identity
class IndoorWorld:
    """A floor with its pose graph and view tables; derived tables are computed once."""

    plan: FloorPlan = field(default_factory=generate)
    fov_deg: float = 90.0
    n_rays: int = 24
    min_share: float = 0.002
    ambient: str = "share"  # the ambient report: "share" (by share of the view) or "uniform" (among the visible)

    # -- indexing ---------------------------------------------------------------
    @cached_property
    def cells(self) -> np.ndarray:
        """[C, 2] (x, y) of the walkable cells, row by row."""
        ys, xs = np.nonzero(self.plan.walkable)
        return np.stack([xs, ys], axis=1)

    @cached_property
    def cell_index(self) -> np.ndarray:
        """[H, W] cell number of each walkable grid square, -1 elsewhere."""
        idx = np.full(self.plan.kind.shape, -1, dtype=np.int64)
        idx[self.cells[:, 1], self.cells[:, 0]] = np.arange(len(self.cells))
        return idx

    @property
    def n_cells(self) -> int:
        return len(self.cells)

    @property
    def n_states(self) -> int:
        return 4 * self.n_cells

    @property
    def n_categories(self) -> int:
        return N_CATEGORIES

    def state(self, x: int, y: int, heading: int) -> int:
        return int(self.cell_index[y, x]) * 4 + int(heading)

    def pose(self, s: int) -> tuple[int, int, int]:
        cell, heading = divmod(int(s), 4)
        x, y = self.cells[cell]
        return int(x), int(y), heading

    # -- dynamics ---------------------------------------------------------------
    @cached_property
    def next_state(self) -> np.ndarray:
        """[A, S] deterministic successor of every pose under every action."""
        s = np.arange(self.n_states)
        cell, h = s // 4, s % 4
        out = np.empty((N_ACTIONS, self.n_states), dtype=np.int64)
        out[TURN_LEFT] = cell * 4 + (h - 1) % 4
        out[TURN_RIGHT] = cell * 4 + (h + 1) % 4
        out[STAY] = s
        d = np.asarray(DELTAS)[h]
        nx, ny = self.cells[cell, 0] + d[:, 0], self.cells[cell, 1] + d[:, 1]
        ahead = self.cell_index[ny, nx]
        out[FORWARD] = np.where(ahead >= 0, ahead * 4 + h, s)
        out.setflags(write=False)
        return out

    @cached_property
    def cell_distance(self) -> np.ndarray:
        """[C, C] steps between cells along the floor (4-neighbour moves), int16."""
        rows, cols = [], []
        for c, (x, y) in enumerate(self.cells):
            for dx, dy in DELTAS:
                n = self.cell_index[y + dy, x + dx]
                if n >= 0:
                    rows.append(c)
                    cols.append(int(n))
        graph = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(self.n_cells, self.n_cells))
        dist = shortest_path(graph, unweighted=True, directed=False)
        if not np.isfinite(dist).all():
            raise ValueError("the floor's walkable cells are not all connected")
        return dist.astype(np.int16)

    def distance(self, a: int, b: int) -> int:
        """Steps along the floor between the cells of two poses."""
        return int(self.cell_distance[int(a) // 4, int(b) // 4])

    # -- the view ---------------------------------------------------------------
    @cached_property
    def view_share(self) -> np.ndarray:
        """[S, K] share of the view each category fills from each pose (rows sum to 1)."""
        share = _cast(self.plan, self.cells, self.fov_deg, self.n_rays)
        share.setflags(write=False)
        return share

    @cached_property
    def visible_mask(self) -> np.ndarray:
        """[S, K] the categories that fill at least ``min_share`` of the view."""
        m = self.view_share >= self.min_share
        m.setflags(write=False)
        return m

    @cached_property
    def obs_prob(self) -> np.ndarray:
        """[S, K] p(ambient report = k | s): the visible categories, in proportion to their
        share (``ambient="share"``) or uniformly (``"uniform"``)."""
        if self.ambient not in ("share", "uniform"):
            raise ValueError(f"ambient must be 'share' or 'uniform', not {self.ambient!r}")
        p = np.where(self.visible_mask, self.view_share if self.ambient == "share" else 1.0, 0.0)
        p = p / p.sum(axis=1, keepdims=True)
        p.setflags(write=False)
        return p

    @cached_property
    def visible_bits(self) -> np.ndarray:
        """[S] the visible set of each pose as a bit mask (bit k: category k)."""
        return (self.visible_mask.astype(np.int64) << np.arange(N_CATEGORIES, dtype=np.int64)).sum(axis=1)

    def visible(self, s: int) -> list[int]:
        return np.flatnonzero(self.visible_mask[int(s)]).tolist()


def _cast(plan: FloorPlan, cells: np.ndarray, fov_deg: float, n_rays: int, step: float = 0.05, max_dist: float = 60.0) -> np.ndarray:
    """Shares [4 * C, K] by marching every ray of every pose at once (see the module doc)."""
    n_cells = len(cells)
    offsets = np.deg2rad(np.linspace(-fov_deg / 2, fov_deg / 2, n_rays + 1)[:-1] + fov_deg / n_rays / 2)
    heading_angle = np.array([-np.pi / 2, 0.0, np.pi / 2, np.pi])  # N, E, S, W with y down
    ang = heading_angle[None, :, None] + offsets[None, None, :]  # [1, 4, R]
    ang = np.broadcast_to(ang, (n_cells, 4, n_rays)).reshape(-1)
    cos_off = np.broadcast_to(np.cos(offsets)[None, None, :], (n_cells, 4, n_rays)).reshape(-1)
    ox = np.repeat(cells[:, 0] + 0.5, 4 * n_rays)
    oy = np.repeat(cells[:, 1] + 0.5, 4 * n_rays)
    dx, dy = np.cos(ang), np.sin(ang)
    n = len(ang)
    kind = plan.kind.astype(np.int64)
    cat = plan.category.astype(np.int64)
    width = plan.width
    kind_flat, cat_flat = kind.ravel(), cat.ravel()
    d1 = np.full(n, np.inf)
    c1 = np.full(n, CAT["wall"])
    d2 = np.full(n, np.inf)
    c2 = np.full(n, CAT["wall"])
    dd = np.full(n, np.inf)  # first doorway passed under
    stage = np.zeros(n, dtype=np.int8)  # 0: looking for the first hit, 1: for the wall behind, 2: done
    active = np.arange(n)
    t = 0.0
    while active.size and t < max_dist:
        t += step
        px = np.floor(ox[active] + t * dx[active]).astype(np.int64)
        py = np.floor(oy[active] + t * dy[active]).astype(np.int64)
        flat = py * width + px
        k, c = kind_flat[flat], cat_flat[flat]
        perp = t * cos_off[active]
        door = (k == DOOR) & (perp >= 0.5) & ~np.isfinite(dd[active]) & (stage[active] == 0)
        dd[active[door]] = perp[door]
        blocked = (k == WALL) | (k == FURNITURE)
        st = stage[active]
        first = blocked & (st == 0)
        d1[active[first]] = perp[first]
        c1[active[first]] = c[first]
        tall = _HEIGHTS[np.maximum(c, 0)] >= 0.99
        stage[active[first]] = np.where(tall[first], 2, 1)
        behind = blocked & (st == 1) & tall
        d2[active[behind]] = perp[behind]
        c2[active[behind]] = c[behind]
        stage[active[behind]] = 2
        active = active[stage[active] < 2]

    def frac(lo, hi):  # share of a column between heights lo and hi on screen (90 degrees tall)
        return np.clip(np.minimum(hi, _HALF_VIEW) - np.maximum(lo, -_HALF_VIEW), 0.0, None) / (2 * _HALF_VIEW)

    h1 = _HEIGHTS[c1]
    share = np.zeros((n, N_CATEGORIES))
    rows = np.arange(n)
    floor = frac(-np.inf, -0.5 / d1)
    obj1 = frac(-0.5 / d1, (h1 - 0.5) / d1)
    top = (h1 - 0.5) / d1
    low = np.isfinite(d2)
    floor2 = np.where(low, frac(top, -0.5 / d2), 0.0)
    obj2 = np.where(low, frac(np.maximum(top, -0.5 / d2), 0.5 / d2), 0.0)
    top = np.where(low, np.maximum(top, 0.5 / d2), top)
    ceiling = frac(top, np.inf)
    lintel = np.where(np.isfinite(dd), frac((_LINTEL - 0.5) / dd, 0.5 / dd), 0.0)
    lintel = np.minimum(lintel, ceiling)
    ceiling = ceiling - lintel
    share[rows, CAT["floor"]] += floor + floor2
    share[rows, CAT["ceiling"]] += ceiling
    share[rows, CAT["door"]] += lintel
    for obj, c in ((obj1, c1), (obj2, c2)):
        cover = np.ones(n)  # a painting or window covers part of its wall; the rest is wall
        for k, f in _DECOR.items():
            cover = np.where(c == k, f, cover)
        np.add.at(share, (rows, c), obj * cover)
        share[rows, CAT["wall"]] += obj * (1 - cover)
    share = share.reshape(n_cells * 4, n_rays, N_CATEGORIES).mean(axis=1)
    return share / share.sum(axis=1, keepdims=True)
