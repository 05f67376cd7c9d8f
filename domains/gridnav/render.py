"""The participant's screen for 2D navigation, drawn as an RGB array.

The participant never sees where they are: only their mental map (5x5 cells split into
four heading triangles), the goal pose in green, and the reported object: orange circles
where their map puts it, the border lit when it is the wall, and its name. Rows and
columns are numbered (the task question names the goal as "row 5, column 4"; rows from
the top, columns from the left) and north is marked up. Practice screens also shade every
pose consistent with what was observed so far.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from domains.gridnav.world import UNKNOWN, GridWorld

CELL = 128  # drawn large: shown at 1:1 on a 1080p screen, scaled down (smoothly) below that
MARGIN = 32
LABELS = 34  # the band of row numbers (left) and column numbers (top), outside the lit border
TEXT_BAND = 100
BACKGROUND = (250, 250, 247)
TRIANGLE = (226, 228, 233)
OUTLINE = (150, 154, 165)
GOAL = (46, 170, 80)
SHADE = (150, 190, 240)
MARKER = (245, 140, 20)
BORDER_LIT = (245, 140, 20)
INK = (30, 32, 38)


@lru_cache(maxsize=4)
def _font(size: int):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # very old Pillow
        return ImageFont.load_default()


def _triangle(x: int, y: int, heading: int) -> list[tuple[float, float]]:
    x0, y0 = LABELS + MARGIN + x * CELL, LABELS + MARGIN + y * CELL
    tl, tr, br, bl = (x0, y0), (x0 + CELL, y0), (x0 + CELL, y0 + CELL), (x0, y0 + CELL)
    c = (x0 + CELL / 2, y0 + CELL / 2)
    return [(tl, tr, c), (tr, br, c), (br, bl, c), (bl, tl, c)][heading]


def report_text(world: GridWorld, obs: int | None) -> tuple[str, str]:
    """(headline, note) describing the report."""
    if obs is None:
        return "", ""
    name = world.name(obs)
    if world.obs_set(obs) == UNKNOWN:
        return f"You see: {name}", f"(you do not know where the {name} is)"
    if world.is_wall(obs):
        return f"You see: {name}", "(you are facing the border)"
    return f"You see: {name}", ""


def render_screen(
    world: GridWorld,
    goal: int,
    obs: int | None,
    consistent: np.ndarray | None = None,
) -> np.ndarray:
    """Frame [H, W, 3] uint8 for the report ``obs`` with goal pose ``goal``.

    ``consistent``: optional boolean [S] mask of poses to shade (practice mode).
    """
    side = LABELS + 2 * MARGIN + world.size * CELL
    img = Image.new("RGB", (side, side + TEXT_BAND), BACKGROUND)
    draw = ImageDraw.Draw(img)
    if obs is not None and world.is_wall(obs):
        draw.rectangle([LABELS + 4, LABELS + 4, side - 5, side - 5], outline=BORDER_LIT, width=MARGIN - 10)
    font = _font(22)
    for i in range(world.size):
        mid = LABELS + MARGIN + (i + 0.5) * CELL
        draw.text((mid, LABELS / 2 + 1), str(i + 1), fill=INK, font=font, anchor="mm")  # column
        draw.text((LABELS / 2 + 1, mid), str(i + 1), fill=INK, font=font, anchor="mm")  # row
    c = LABELS / 2 + 1  # north is up: a small arrow over an N in the corner
    draw.polygon([(c, 3), (c - 6, 12), (c + 6, 12)], fill=OUTLINE)
    draw.text((c, 23), "N", fill=OUTLINE, font=_font(15), anchor="mm")
    for s in range(world.n_states):
        x, y, h = world.pose(s)
        fill = TRIANGLE
        if consistent is not None and consistent[s]:
            fill = SHADE
        if s == goal:
            fill = GOAL
        draw.polygon(_triangle(x, y, h), fill=fill, outline=OUTLINE)
    for cell in world.known_cells(obs) if obs is not None else []:
        y, x = divmod(cell, world.size)
        cx, cy, r = LABELS + MARGIN + (x + 0.5) * CELL, LABELS + MARGIN + (y + 0.5) * CELL, CELL * 0.2
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=MARKER, outline=INK, width=2)
    headline, note = report_text(world, obs)
    draw.text((LABELS + MARGIN, side + 8), headline, fill=INK, font=_font(32))
    draw.text((LABELS + MARGIN, side + 54), note, fill=INK, font=_font(24))
    return np.asarray(img, dtype=np.uint8)
