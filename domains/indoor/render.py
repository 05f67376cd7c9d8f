"""The participant's screen for indoor navigation, drawn as an RGB array.

Like gridnav's, the participant never sees where they are. They see their mental map:
the floor plan with every room's name, every piece of furniture as a labelled block (a
two-letter code, named in the legend beside the map), windows, paintings and doors; the
goal pose as a green arrow; and what they were just told, in words under the map, with
every place on the map where it stands lit in orange.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from domains.indoor.floorplan import CAT, CATEGORIES, DOOR, FURNITURE, WALL
from domains.indoor.reports import NOTHING, categories_of
from domains.indoor.world import DELTAS, IndoorWorld

CELL = 24
MARGIN = 16
LEGEND_W = 230
TEXT_BAND = 84
BACKGROUND = (250, 250, 247)
WALL_INK = (88, 92, 104)
DOOR_FILL = (196, 150, 98)
WINDOW_FILL = (150, 200, 240)
PAINTING_FILL = (214, 170, 60)
GOAL = (40, 160, 70)
LIT = (245, 140, 20)
INK = (30, 32, 38)
FAINT = (120, 124, 134)
ROOM_TINT = {
    "living room": (244, 236, 222),
    "kitchen": (236, 244, 226),
    "bedroom": (236, 234, 248),
    "bathroom": (224, 240, 246),
    "office": (246, 240, 226),
    "gym": (240, 230, 234),
    "hall": (236, 236, 236),
}
PIECE_FILL = {
    "living room": (208, 180, 140),
    "kitchen": (160, 196, 130),
    "bedroom": (170, 160, 214),
    "bathroom": (130, 190, 210),
    "office": (214, 190, 130),
    "gym": (206, 150, 170),
    "hall": (170, 170, 170),
}
CODES = {
    "bed": "Bd",
    "wardrobe": "Wd",
    "nightstand": "Ns",
    "dresser": "Dr",
    "toilet": "To",
    "shower": "Sh",
    "bathtub": "Bt",
    "sink": "Si",
    "refrigerator": "Fr",
    "oven": "Ov",
    "kitchen counter": "Kc",
    "dishwasher": "Dw",
    "dining table": "Dt",
    "sofa": "So",
    "television": "Tv",
    "armchair": "Ac",
    "fireplace": "Fp",
    "bookshelf": "Bs",
    "desk": "De",
    "office chair": "Oc",
    "filing cabinet": "Fc",
    "printer": "Pr",
    "treadmill": "Tm",
    "exercise bike": "Eb",
    "coat rack": "Cr",
    "shoe rack": "Sr",
    "plant": "Pl",
    "lamp": "La",
}
EVERYWHERE = {CAT["wall"], CAT["floor"], CAT["ceiling"]}


@lru_cache(maxsize=8)
def _font(size: int):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # very old Pillow
        return ImageFont.load_default()


def report_text(obs: int) -> tuple[str, str]:
    """(headline, note) for what the participant is told."""
    cats = categories_of(obs)
    if obs == NOTHING or not cats:
        return "Nothing is said this step", "(keep track of your moves; the next report will come)"
    names = ", ".join(CATEGORIES[k] for k in cats)
    if len(cats) > 1:
        return f"In view: {names}", f"({len(cats)} things at once)"
    if cats[0] in EVERYWHERE:
        return f"In view: {names}", "(seen from almost everywhere)"
    return f"In view: {names}", "(orange on the map: everywhere it stands)"


def speech_text(obs: int) -> str | None:
    """What a screen reader would say: the object's name (None: nothing to say)."""
    cats = categories_of(obs)
    return ", ".join(CATEGORIES[k] for k in cats) if cats else None


def _pieces(world: IndoorWorld) -> list[tuple[int, int, int, int, int]]:
    """(category, x0, y0, x1, y1) of each piece of furniture (same-category connected cells)."""
    plan = world.plan
    seen = np.zeros(plan.kind.shape, dtype=bool)
    out = []
    for y in range(plan.height):
        for x in range(plan.width):
            if plan.kind[y, x] != FURNITURE or seen[y, x]:
                continue
            c = int(plan.category[y, x])
            stack, cells = [(x, y)], []
            seen[y, x] = True
            while stack:
                cx, cy = stack.pop()
                cells.append((cx, cy))
                for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    nx, ny = cx + dx, cy + dy
                    if (
                        0 <= nx < plan.width
                        and 0 <= ny < plan.height
                        and not seen[ny, nx]
                        and plan.kind[ny, nx] == FURNITURE
                        and plan.category[ny, nx] == c
                    ):
                        seen[ny, nx] = True
                        stack.append((nx, ny))
            xs, ys = [p[0] for p in cells], [p[1] for p in cells]
            out.append((c, min(xs), min(ys), max(xs), max(ys)))
    return out


def _box(x0, y0, x1=None, y1=None, inset=0):
    x1 = x0 if x1 is None else x1
    y1 = y0 if y1 is None else y1
    return [
        MARGIN + x0 * CELL + inset,
        MARGIN + y0 * CELL + inset,
        MARGIN + (x1 + 1) * CELL - 1 - inset,
        MARGIN + (y1 + 1) * CELL - 1 - inset,
    ]


@lru_cache(maxsize=4)
def _base(world: IndoorWorld) -> Image.Image:
    """The map without goal or report (drawn once per floor)."""
    plan = world.plan
    map_w, map_h = plan.width * CELL, plan.height * CELL
    img = Image.new("RGB", (2 * MARGIN + map_w + LEGEND_W, 2 * MARGIN + map_h + TEXT_BAND), BACKGROUND)
    draw = ImageDraw.Draw(img)
    for y in range(plan.height):
        for x in range(plan.width):
            k, c = plan.kind[y, x], plan.category[y, x]
            if k == WALL:
                draw.rectangle(_box(x, y), fill=WALL_INK)
                if c == CAT["window"]:
                    draw.rectangle(_box(x, y, inset=6), fill=WINDOW_FILL)
                elif c == CAT["painting"]:
                    draw.rectangle(_box(x, y, inset=5), fill=PAINTING_FILL)
            elif k == DOOR:
                draw.rectangle(_box(x, y), fill=DOOR_FILL)
            else:
                draw.rectangle(_box(x, y), fill=ROOM_TINT.get(plan.room_name(x, y), (238, 238, 238)))
    for c, x0, y0, x1, y1 in _pieces(world):
        room = plan.room_name(x0, y0)
        draw.rounded_rectangle(_box(x0, y0, x1, y1, inset=2), radius=4, fill=PIECE_FILL.get(room, (180, 180, 180)), outline=INK, width=1)
        cx, cy = MARGIN + (x0 + x1 + 1) * CELL / 2, MARGIN + (y0 + y1 + 1) * CELL / 2
        draw.text((cx, cy), CODES.get(CATEGORIES[c], "?"), fill=INK, font=_font(13), anchor="mm")
    for r in plan.rooms:  # the room's name in its middle, over a light band
        cx, cy = MARGIN + (r.x0 + r.x1 + 1) * CELL / 2, MARGIN + (r.y0 + r.y1 + 1) * CELL / 2
        if r.name == "hall":
            cy = MARGIN + (r.y0 + 0.5) * CELL
        box = draw.textbbox((cx, cy), r.name, font=_font(14), anchor="mm")
        draw.rectangle([box[0] - 3, box[1] - 2, box[2] + 3, box[3] + 2], fill=(255, 255, 255))
        draw.text((cx, cy), r.name, fill=FAINT, font=_font(14), anchor="mm")
    lx = 2 * MARGIN + map_w
    draw.text((lx, MARGIN), "On your map", fill=INK, font=_font(16))
    present = sorted({c for c, *_ in _pieces(world)}, key=lambda c: CATEGORIES[c])
    y = MARGIN + 24
    for c in present:
        draw.text((lx, y), f"{CODES[CATEGORIES[c]]}  {CATEGORIES[c]}", fill=INK, font=_font(13))
        y += 16
    for label, fill in (("window", WINDOW_FILL), ("painting", PAINTING_FILL), ("door", DOOR_FILL)):
        draw.rectangle([lx, y + 2, lx + 12, y + 14], fill=fill, outline=WALL_INK)
        draw.text((lx + 18, y), label, fill=INK, font=_font(13))
        y += 16
    return img


def _arrow(x: int, y: int, heading: int) -> list[tuple[float, float]]:
    """A triangle in cell (x, y) pointing the way of ``heading``."""
    cx, cy = MARGIN + (x + 0.5) * CELL, MARGIN + (y + 0.5) * CELL
    dx, dy = DELTAS[heading]
    r = CELL / 2 - 3
    return [(cx + dx * r, cy + dy * r), (cx - dx * r - dy * r, cy - dy * r + dx * r), (cx - dx * r + dy * r, cy - dy * r - dx * r)]


def render_screen(world: IndoorWorld, goal: int, obs: int | None) -> np.ndarray:
    """Frame [H, W, 3] uint8: the map, the goal pose ``goal`` and the report ``obs``."""
    img = _base(world).copy()
    draw = ImageDraw.Draw(img)
    plan = world.plan
    lit = set(categories_of(obs)) if obs else set()
    lit -= EVERYWHERE
    if lit:
        for c, x0, y0, x1, y1 in _pieces(world):
            if c in lit:
                draw.rounded_rectangle(_box(x0, y0, x1, y1, inset=1), radius=4, fill=LIT, outline=INK, width=3)
                cx, cy = MARGIN + (x0 + x1 + 1) * CELL / 2, MARGIN + (y0 + y1 + 1) * CELL / 2
                draw.text((cx, cy), CODES.get(CATEGORIES[c], "?"), fill=INK, font=_font(13), anchor="mm")
        ys, xs = np.nonzero(np.isin(plan.category, list(lit)) & (plan.kind == WALL))
        for x, y in zip(xs.tolist(), ys.tolist()):
            draw.rectangle(_box(x, y, inset=3), fill=LIT, outline=INK, width=2)
        if CAT["door"] in lit:
            ys, xs = np.nonzero(plan.kind == DOOR)
            for x, y in zip(xs.tolist(), ys.tolist()):
                draw.rectangle(_box(x, y, inset=1), fill=LIT, outline=INK, width=2)
    gx, gy, gh = world.pose(goal)
    draw.rectangle(_box(gx, gy), outline=GOAL, width=2)
    draw.polygon(_arrow(gx, gy, gh), fill=GOAL, outline=INK)
    headline, note = report_text(obs or NOTHING)
    top = 2 * MARGIN + plan.height * CELL
    draw.text((MARGIN, top + 4), headline, fill=INK, font=_font(26))
    draw.text((MARGIN, top + 42), note + "   ·   green arrow: your goal (stand there, facing that way)", fill=FAINT, font=_font(16))
    return np.asarray(img, dtype=np.uint8)
