"""The paper's 2D navigation world: a 5x5 grid, four headings, 78 reportable objects.

A state is a pose (x, y, heading); ``state = (y * size + x) * 4 + heading`` with headings
N, E, S, W = 0, 1, 2, 3 (north is up on screen, y grows downward). Actions: turn left,
turn right, forward, stay.

Observations come in three sets of 26 (25 objects + one border item), index
``set * 26 + j``. Object j of every set stands in cell j. The border item (j = 25) is seen
when facing out of the grid.

Two layouts (``layout``):

- ``paper``: the study's: every cell holds one object of each set. Every cell then has a
  unique known landmark (set (c)), so an assistant that believes the participant knows set
  (a) at all (any theta < 1) picks set (c) anyway: what it learns about theta changes
  nothing it shows.
- ``sparse``: set (c) stands in only ``SPARSE_KNOWN`` of the 25 cells (drawn with
  ``layout_seed``); in the other cells the choice is between set (a)'s unique but unknown
  object and set (b)'s known but ambiguous ones, which is where knowing theta matters.
  Set (b) objects there have ``SPARSE_COPIES`` locations, not two.

- set 0, category (a): unique, but the participant's mental map does not show where they are;
- set 1, category (b): known, not unique: each object has a second, random cell;
- set 2, category (c): unique and known.

An object is visible from a neighbouring cell when facing it. The ambient observation is
one visible object, uniformly at random.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

HEADINGS = ("N", "E", "S", "W")
DELTAS = ((0, -1), (1, 0), (0, 1), (-1, 0))
ACTIONS = ("turn left", "turn right", "forward", "stay")
TURN_LEFT, TURN_RIGHT, FORWARD, STAY = range(4)
PER_SET = 26
WALL = 25
UNKNOWN, AMBIGUOUS, KNOWN = 0, 1, 2
SET_NAMES = ("unique, unknown", "known, not unique", "unique, known")

_NAMES = (
    # set (a): unique, location unknown to the participant (j = 25 is the fence on the border)
    "statue",
    "aquarium",
    "piano",
    "telescope",
    "harp",
    "globe",
    "clock tower",
    "fountain",
    "totem",
    "anvil",
    "chandelier",
    "gong",
    "sundial",
    "loom",
    "organ",
    "easel",
    "kiln",
    "birdbath",
    "canoe",
    "printing press",
    "spinning wheel",
    "sextant",
    "weathervane",
    "wishing well",
    "orrery",
    "fence",
    # set (b): known, two locations each (j = 25 is the wall)
    "plant",
    "chair",
    "lamp",
    "bench",
    "rug",
    "bin",
    "shelf",
    "stool",
    "vase",
    "crate",
    "mirror",
    "poster",
    "basket",
    "cushion",
    "candle",
    "bucket",
    "ladder",
    "barrel",
    "coat rack",
    "umbrella",
    "kettle",
    "radio",
    "fan",
    "broom",
    "cabinet",
    "wall",
    # set (c): unique and known (j = 25 is the wall)
    "bathtub",
    "computer",
    "fireplace",
    "bookcase",
    "bed",
    "sofa",
    "armchair",
    "painting",
    "window",
    "door",
    "fridge",
    "oven",
    "sink",
    "wardrobe",
    "desk",
    "television",
    "dresser",
    "bunk bed",
    "treadmill",
    "pool table",
    "drum kit",
    "coffee machine",
    "grandfather clock",
    "trophy case",
    "washing machine",
    "wall",
)


LAYOUTS = ("paper", "sparse")
SPARSE_KNOWN = 8  # cells with a set (c) landmark in the sparse layout
SPARSE_COPIES = 3  # locations of each set (b) object in the sparse layout


@dataclass(frozen=True)
class GridWorld:
    size: int = 5
    layout_seed: int = 0
    extra_cells: tuple[int, ...] = field(default=())
    layout: str = "paper"
    known_landmarks: tuple[int, ...] = field(default=())  # cells with a set (c) object

    def __post_init__(self):
        if self.layout not in LAYOUTS:
            raise ValueError(f"unknown gridnav layout {self.layout!r}; expected one of {', '.join(LAYOUTS)}")
        cells = self.size * self.size
        if not self.extra_cells:
            rng = np.random.default_rng(self.layout_seed)
            extra = tuple(int((j + rng.integers(1, cells)) % cells) for j in range(cells))
            object.__setattr__(self, "extra_cells", extra)
        if self.layout == "sparse":
            # a second generator: the paper layout's draws above stay as they were
            rng = np.random.default_rng([self.layout_seed, 1])
            if not self.known_landmarks:
                keep = np.sort(rng.choice(cells, size=SPARSE_KNOWN, replace=False))
                object.__setattr__(self, "known_landmarks", tuple(int(c) for c in keep))
            # every set (b) object gets SPARSE_COPIES - 1 extra cells, all different from its own
            more = tuple(
                tuple(int(c) for c in rng.choice([c for c in range(cells) if c != j], size=SPARSE_COPIES - 1, replace=False))
                for j in range(cells)
            )
            object.__setattr__(self, "_copies", more)
        else:
            if not self.known_landmarks:
                object.__setattr__(self, "known_landmarks", tuple(range(cells)))
            object.__setattr__(self, "_copies", tuple((c,) for c in self.extra_cells))

    def copies(self, j: int) -> tuple[int, ...]:
        """The cells other than j where set (b)'s object j also stands."""
        return self._copies[j]

    # -- indexing ---------------------------------------------------------------
    @property
    def n_cells(self) -> int:
        return self.size * self.size

    @property
    def n_states(self) -> int:
        return self.n_cells * 4

    @property
    def n_obs(self) -> int:
        return 3 * PER_SET

    @property
    def n_actions(self) -> int:
        return 4

    def state(self, x: int, y: int, heading: int) -> int:
        return (y * self.size + x) * 4 + heading

    def pose(self, s: int) -> tuple[int, int, int]:
        cell, heading = divmod(int(s), 4)
        y, x = divmod(cell, self.size)
        return x, y, heading

    @staticmethod
    def obs_index(obj_set: int, j: int) -> int:
        return obj_set * PER_SET + j

    @staticmethod
    def obs_set(o: int) -> int:
        return int(o) // PER_SET

    def name(self, o: int) -> str:
        return _NAMES[int(o)]

    def known_cells(self, o: int) -> list[int]:
        """Cells where the participant's mental map puts observation ``o`` (empty for set (a) and walls)."""
        k, j = divmod(int(o), PER_SET)
        if k == UNKNOWN or j == WALL:
            return []
        if k == AMBIGUOUS:
            return [j, *self.copies(j)]
        return [j] if j in self.known_landmarks else []

    def is_wall(self, o: int) -> bool:
        k, j = divmod(int(o), PER_SET)
        return j == WALL and k != UNKNOWN

    # -- dynamics and sensing ---------------------------------------------------
    def next_state(self, s: int, a: int) -> int:
        x, y, h = self.pose(s)
        if a == TURN_LEFT:
            h = (h - 1) % 4
        elif a == TURN_RIGHT:
            h = (h + 1) % 4
        elif a == FORWARD:
            nx, ny = x + DELTAS[h][0], y + DELTAS[h][1]
            if 0 <= nx < self.size and 0 <= ny < self.size:
                x, y = nx, ny
        return self.state(x, y, h)

    def front_cell(self, s: int) -> int | None:
        x, y, h = self.pose(s)
        nx, ny = x + DELTAS[h][0], y + DELTAS[h][1]
        if 0 <= nx < self.size and 0 <= ny < self.size:
            return ny * self.size + nx
        return None

    def visible(self, s: int) -> list[int]:
        """Observations that truthfully describe what is in front of pose ``s``."""
        c = self.front_cell(s)
        if c is None:
            return [self.obs_index(k, WALL) for k in range(3)]
        out = [self.obs_index(UNKNOWN, c), self.obs_index(AMBIGUOUS, c)]
        if c in self.known_landmarks:
            out.append(self.obs_index(KNOWN, c))
        out += [self.obs_index(AMBIGUOUS, j) for j in range(self.n_cells) if c in self.copies(j)]
        return sorted(out)

    @cached_property
    def visible_mask(self) -> np.ndarray:
        """[S, O] boolean: observation o is visible from state s."""
        m = np.zeros((self.n_states, self.n_obs), dtype=bool)
        for s in range(self.n_states):
            m[s, self.visible(s)] = True
        return m

    @cached_property
    def trans_prob(self) -> np.ndarray:
        """[A, S, S'] deterministic transition probabilities."""
        t = np.zeros((self.n_actions, self.n_states, self.n_states))
        for a in range(self.n_actions):
            for s in range(self.n_states):
                t[a, s, self.next_state(s, a)] = 1.0
        return t

    @cached_property
    def obs_prob(self) -> np.ndarray:
        """[S, O] p(o|s) of the ambient observation: uniform over the visible objects."""
        m = self.visible_mask.astype(float)
        return m / m.sum(axis=1, keepdims=True)

    def observation_indices(self, obj_set: int) -> np.ndarray:
        return np.arange(obj_set * PER_SET, (obj_set + 1) * PER_SET)

    def cell_distance(self, a: int, b: int) -> int:
        """Manhattan distance between the positions of two states."""
        ax, ay, _ = self.pose(a)
        bx, by, _ = self.pose(b)
        return abs(ax - bx) + abs(ay - by)
