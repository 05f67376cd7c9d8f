"""A seeded floor plan: typed rooms off a hall, doors, furniture, on a grid of cells.

The paper's Q3 used one Matterport3D floor discretised by Habitat (1,640 poses, 34
object categories); that scan is licence-gated, so the floor is generated instead. The
layout is a small apartment: a hall (corridor) two cells wide across the middle, rooms on
both sides of it separated by one-cell walls, each room opening onto the hall by a door
(and some neighbouring rooms by a second door), and furniture of the room's type standing
against its walls. Furniture cells are obstacles; doorways are walkable.

Cells (``FloorPlan.kind``): ``OUTSIDE``/``WALL`` block, ``FREE``/``DOOR`` are walkable,
``FURNITURE`` blocks and carries its category in ``FloorPlan.category``. Wall cells carry
``wall``, ``window`` (outer walls) or ``painting``. The default (seed 0, 35 cells wide)
gives 1,640 poses (walkable cells x 4 headings, the paper's count by chance; other seeds
give 1,600-1,700); `tests/test_indoor_env.py` checks the range.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

OUTSIDE, WALL, FREE, DOOR, FURNITURE = range(5)

# The 34 categories: structure first, then furniture by the room type it stands in.
CATEGORIES = (
    "wall",
    "floor",
    "ceiling",
    "door",
    "window",
    "bed",
    "wardrobe",
    "nightstand",
    "dresser",  # bedroom
    "toilet",
    "shower",
    "bathtub",
    "sink",  # bathroom
    "refrigerator",
    "oven",
    "kitchen counter",
    "dishwasher",
    "dining table",  # kitchen
    "sofa",
    "television",
    "armchair",
    "fireplace",
    "bookshelf",  # living room
    "desk",
    "office chair",
    "filing cabinet",
    "printer",  # office
    "treadmill",
    "exercise bike",  # gym
    "coat rack",
    "shoe rack",  # hall
    "plant",
    "painting",
    "lamp",  # anywhere
)
CAT = {name: i for i, name in enumerate(CATEGORIES)}
N_CATEGORIES = len(CATEGORIES)

# How tall each category stands, as a fraction of the wall (what it hides of the view).
HEIGHT = {
    "wall": 1.0,
    "window": 1.0,
    "painting": 1.0,
    "door": 1.0,
    "wardrobe": 0.9,
    "refrigerator": 0.85,
    "bookshelf": 0.85,
    "shower": 0.9,
    "coat rack": 0.7,
    "plant": 0.5,
    "lamp": 0.6,
    "bed": 0.25,
    "nightstand": 0.25,
    "dresser": 0.4,
    "toilet": 0.2,
    "bathtub": 0.25,
    "sink": 0.4,
    "oven": 0.4,
    "kitchen counter": 0.4,
    "dishwasher": 0.4,
    "dining table": 0.35,
    "sofa": 0.3,
    "television": 0.5,
    "armchair": 0.3,
    "fireplace": 0.5,
    "desk": 0.35,
    "office chair": 0.4,
    "filing cabinet": 0.45,
    "printer": 0.4,
    "treadmill": 0.5,
    "exercise bike": 0.45,
    "shoe rack": 0.25,
}

# Room types and the furniture each gets: (category, length along the wall, depth).
FURNISHING = {
    "living room": [
        ("sofa", 3, 1),
        ("television", 1, 1),
        ("armchair", 1, 1),
        ("fireplace", 2, 1),
        ("bookshelf", 2, 1),
        ("lamp", 1, 1),
        ("plant", 1, 1),
    ],
    "kitchen": [
        ("refrigerator", 1, 1),
        ("oven", 1, 1),
        ("kitchen counter", 3, 1),
        ("dishwasher", 1, 1),
        ("dining table", 2, 2),
        ("plant", 1, 1),
    ],
    "bedroom": [("bed", 2, 2), ("wardrobe", 2, 1), ("nightstand", 1, 1), ("dresser", 2, 1), ("lamp", 1, 1)],
    "bathroom": [("toilet", 1, 1), ("shower", 1, 1), ("bathtub", 2, 1), ("sink", 1, 1)],
    "office": [("desk", 2, 1), ("office chair", 1, 1), ("filing cabinet", 1, 1), ("printer", 1, 1), ("bookshelf", 2, 1), ("plant", 1, 1)],
    "gym": [("treadmill", 2, 1), ("exercise bike", 1, 1), ("plant", 1, 1)],
    "hall": [("coat rack", 1, 1), ("shoe rack", 2, 1), ("plant", 1, 1), ("lamp", 1, 1)],
}
FREESTANDING = {"dining table"}  # may stand away from the walls
ROOM_TYPES = ("living room", "kitchen", "bedroom", "bedroom", "bathroom", "office", "gym")


@dataclass(frozen=True)
class Room:
    name: str  # room type, e.g. "bedroom"
    x0: int
    y0: int
    x1: int  # inclusive interior bounds
    y1: int

    @property
    def cells(self) -> list[tuple[int, int]]:
        return [(x, y) for y in range(self.y0, self.y1 + 1) for x in range(self.x0, self.x1 + 1)]


@dataclass(frozen=True, eq=False)  # arrays inside: hashed by identity
class FloorPlan:
    """One generated floor. ``kind[y, x]`` and ``category[y, x]`` (-1 where none); ``room[y, x]``
    indexes ``rooms`` (-1 for walls, -2 outside)."""

    seed: int
    width: int
    height: int
    kind: np.ndarray = field(repr=False)
    category: np.ndarray = field(repr=False)
    room: np.ndarray = field(repr=False)
    rooms: tuple[Room, ...] = ()

    @cached_property
    def walkable(self) -> np.ndarray:
        return (self.kind == FREE) | (self.kind == DOOR)

    def room_name(self, x: int, y: int) -> str:
        r = int(self.room[y, x])
        return self.rooms[r].name if r >= 0 else ("doorway" if self.kind[y, x] == DOOR else "")

    def object_cells(self) -> dict[int, list[tuple[int, int]]]:
        """category -> the cells showing it (furniture, windows, paintings), for the map."""
        out: dict[int, list[tuple[int, int]]] = {}
        ys, xs = np.nonzero(self.category >= 0)
        for y, x in zip(ys.tolist(), xs.tolist()):
            out.setdefault(int(self.category[y, x]), []).append((x, y))
        return out


def generate(seed: int = 0, width: int = 35, room_depth: int = 7, hall_width: int = 2) -> FloorPlan:
    """A floor: an outer wall, the hall across the middle, rooms above and below it."""
    rng = np.random.default_rng(seed)
    height = 1 + room_depth + 1 + hall_width + 1 + room_depth + 1
    kind = np.full((height, width), WALL, dtype=np.int8)
    category = np.full((height, width), -1, dtype=np.int16)
    room = np.full((height, width), -1, dtype=np.int16)
    hy0 = 1 + room_depth + 1
    bands = [(1, room_depth), (hy0 + hall_width + 1, hy0 + hall_width + room_depth)]
    # split each band into rooms by vertical walls
    boxes = []
    for y0, y1 in bands:
        x = 1
        while x <= width - 2:
            left = width - 2 - x + 1
            w = int(rng.integers(5, 9))
            if left - w - 1 < 5:  # the rest would be too narrow: take it all
                w = left
            boxes.append((x, y0, x + w - 1, y1))
            x += w + 1
    types = list(ROOM_TYPES)
    rng.shuffle(types)
    extra = ["bedroom", "office", "bathroom", "gym", "kitchen"]  # for more boxes than room types
    # the largest box is the living room (if the shuffle put it elsewhere, swap)
    names = [types[i] if i < len(types) else extra[(i - len(types)) % len(extra)] for i in range(len(boxes))]
    big = int(np.argmax([(b[2] - b[0] + 1) * (b[3] - b[1] + 1) for b in boxes]))
    li = names.index("living room")
    names[big], names[li] = names[li], names[big]
    rooms = [Room(n, *b) for n, b in zip(names, boxes)]
    rooms.append(Room("hall", 1, hy0, width - 2, hy0 + hall_width - 1))
    for i, r in enumerate(rooms):
        for x, y in r.cells:
            kind[y, x] = FREE
            room[y, x] = i
    # doors: every room to the hall, and some neighbours to each other
    for r in rooms[:-1]:
        dy = r.y1 + 1 if r.y1 + 1 == hy0 - 1 else r.y0 - 1
        x = int(rng.integers(r.x0 + 1, r.x1))
        kind[dy, x] = DOOR
    for i in range(len(rooms) - 2):
        a, b = rooms[i], rooms[i + 1]
        if a.y0 == b.y0 and a.x1 + 2 == b.x0 and rng.random() < 0.4:
            y = int(rng.integers(a.y0 + 1, a.y1))
            kind[y, a.x1 + 1] = DOOR
    # outer walls: windows on the long sides (rooms only), the rest wall
    for x in range(width):
        for y in (0, height - 1):
            if 0 < x < width - 1 and room[1 if y == 0 else height - 2, x] >= 0 and rng.random() < 0.18:
                category[y, x] = CAT["window"]
    _furnish(rng, kind, category, room, rooms)
    # paintings on some inner wall cells that face a walkable cell
    for y in range(1, height - 1):
        for x in range(1, width - 1):
            if kind[y, x] == WALL and category[y, x] < 0 and rng.random() < 0.06:
                if any(kind[y + dy, x + dx] == FREE for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))):
                    category[y, x] = CAT["painting"]
    wall = (kind == WALL) & (category < 0)
    category[wall] = CAT["wall"]
    return FloorPlan(seed, width, height, kind, category, room, tuple(rooms))


def _furnish(rng, kind, category, room, rooms) -> None:
    """Furniture against the walls of each room, kept only while every walkable cell stays
    reachable and no doorway is blocked."""
    for i, r in enumerate(rooms):
        for name, length, depth in FURNISHING[r.name]:
            spots = _spots(r, length, depth, against_wall=name not in FREESTANDING)
            rng.shuffle(spots)
            for cells in spots[:40]:
                if _can_place(kind, cells):
                    for x, y in cells:
                        kind[y, x] = FURNITURE
                        category[y, x] = CAT[name]
                        room[y, x] = i
                    if _connected(kind):
                        break
                    for x, y in cells:  # undo: it cut the floor in two
                        kind[y, x] = FREE
                        category[y, x] = -1


def _spots(r: Room, length: int, depth: int, against_wall: bool) -> list[list[tuple[int, int]]]:
    spots = []
    for horizontal in (True, False):
        w, h = (length, depth) if horizontal else (depth, length)
        for y in range(r.y0, r.y1 - h + 2):
            for x in range(r.x0, r.x1 - w + 2):
                touches = x == r.x0 or y == r.y0 or x + w - 1 == r.x1 or y + h - 1 == r.y1
                if touches or not against_wall:
                    spots.append([(x + i, y + j) for j in range(h) for i in range(w)])
    return spots


def _can_place(kind, cells) -> bool:
    for x, y in cells:
        if kind[y, x] != FREE:
            return False
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if kind[y + dy, x + dx] == DOOR:  # keep doorways clear on both sides
                return False
    return True


def _connected(kind) -> bool:
    walk = (kind == FREE) | (kind == DOOR)
    ys, xs = np.nonzero(walk)
    if len(ys) == 0:
        return False
    seen = np.zeros_like(walk)
    queue = deque([(int(xs[0]), int(ys[0]))])
    seen[ys[0], xs[0]] = True
    n = 1
    while queue:
        x, y = queue.popleft()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nx, ny = x + dx, y + dy
            if walk[ny, nx] and not seen[ny, nx]:
                seen[ny, nx] = True
                n += 1
                queue.append((nx, ny))
    return n == int(walk.sum())
