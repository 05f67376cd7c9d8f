"""The participant's screen for MNIST: the rows shown so far, at their true positions.

Shown pixels are ink (dark) on paper (white); rows not shown yet are a neutral grey, so
"not shown" is never confused with "shown and blank". The newest row is marked in the
margin, and a line under the image says how many rows have been shown (and the
participant's current answer). `MNISTScreen` is the study's screen.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from domains.base import Screen
from domains.mnist.data import N_ROWS, SIDE, RowCodec, decode_row

PIXEL = 12
MARGIN = 24
TEXT_BAND = 40
BACKGROUND = (250, 250, 247)
PAPER = (255, 255, 255)
INK = (20, 20, 24)
UNSHOWN = (170, 172, 178)
MARKER = (245, 140, 20)
TEXT = (30, 32, 38)


@lru_cache(maxsize=2)
def _font(size: int):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # very old Pillow
        return ImageFont.load_default()


def rows_from_observations(shown: Iterable[np.ndarray]) -> dict[int, np.ndarray]:
    """Row index -> pixels, from the row observations shown so far."""
    out = {}
    for obs in shown:
        r, pixels = decode_row(obs)
        out[r] = np.asarray(pixels)
    return out


def render_screen(
    rows: Mapping[int, np.ndarray] | Iterable[np.ndarray], latest: int | None = None, answer: str | None = None
) -> np.ndarray:
    """Frame [H, W, 3] uint8 of the partial image.

    ``rows``: row index -> 28 pixels, or the list of row observations shown so far (then
    the newest is the last one). ``latest``: the row to mark as new. ``answer``: the
    participant's current answer, shown under the image.
    """
    if not isinstance(rows, Mapping):
        shown = list(rows)
        rows = rows_from_observations(shown)
        if latest is None and shown:
            latest = decode_row(shown[-1])[0]
    grid = np.empty((N_ROWS, SIDE, 3), dtype=np.uint8)
    grid[:] = UNSHOWN
    for r, pixels in rows.items():
        ink = np.asarray(pixels).reshape(SIDE) > 0.5
        grid[r] = np.where(ink[:, None], INK, PAPER)
    big = np.repeat(np.repeat(grid, PIXEL, axis=0), PIXEL, axis=1)
    side = SIDE * PIXEL
    img = Image.new("RGB", (side + 2 * MARGIN, side + 2 * MARGIN + TEXT_BAND), BACKGROUND)
    img.paste(Image.fromarray(big), (MARGIN, MARGIN))
    draw = ImageDraw.Draw(img)
    draw.rectangle([MARGIN - 1, MARGIN - 1, MARGIN + side, MARGIN + side], outline=TEXT)
    if latest is not None:
        y0 = MARGIN + latest * PIXEL
        w, mid = MARGIN - 8, y0 + PIXEL // 2
        draw.polygon([(4, y0), (4 + w, mid), (4, y0 + PIXEL)], fill=MARKER)  # left margin, pointing in
        x1 = MARGIN + side + 4
        draw.polygon([(x1 + w, y0), (x1, mid), (x1 + w, y0 + PIXEL)], fill=MARKER)  # right margin, pointing in
    caption = f"rows shown: {len(rows)} of {N_ROWS}" + (f"     your answer: {answer}" if answer is not None else "")
    draw.text((MARGIN, side + 2 * MARGIN), caption, fill=TEXT, font=_font(18))
    return np.asarray(img, dtype=np.uint8)


NOT_SURE = 10  # = domains.mnist.env.NOT_SURE


class MNISTScreen(Screen):
    """The participant's view: the rows shown so far at their true positions, unshown rows a
    neutral grey, the newest row marked, the current answer under the image. Practice
    episodes look the same. ``frame`` takes a row observation (or its stored form)."""

    def __init__(self, practice: bool = False):
        self.practice = bool(practice)
        self.task = None
        self.rows: dict[int, np.ndarray] = {}
        self.answer: str | None = None
        self._codec = RowCodec()

    def reset(self, task) -> None:
        self.task = task
        self.rows = {}
        self.answer = None

    def frame(self, shown):
        row, pixels = decode_row(self._codec.decode(shown))
        self.rows[row] = pixels  # keyed by row: drawing a frame again changes nothing
        return render_screen(self.rows, latest=row, answer=self.answer)

    def observe_action(self, action) -> None:
        """The participant's latest label, shown under the image from the next frame on."""
        self.answer = "not sure" if int(action) == NOT_SURE else str(int(action))
