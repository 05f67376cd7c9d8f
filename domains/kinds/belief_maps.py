"""Belief heatmaps for the experimenter's live belief view (tabular domains).

Two maps side by side: the assistant's belief and the belief it predicts the participant
holds (each summed over headings per grid square), the true position marked. Domains with
poses on a grid call `draw_belief_maps` from their plugin's ``draw_beliefs``.
"""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw, ImageFont


def _cmap(p: np.ndarray) -> np.ndarray:
    """Probability (scaled to the map's maximum) -> RGB, white to dark blue."""
    t = np.clip(p, 0.0, 1.0)[..., None]
    lo, hi = np.array([247, 251, 255], float), np.array([8, 48, 107], float)
    return (lo + (hi - lo) * np.sqrt(t)).astype(np.uint8)


def draw_belief_maps(
    xy: np.ndarray,
    width: int,
    height: int,
    assistant: np.ndarray,
    user: np.ndarray,
    true_xy: tuple[int, int] | None,
    walkable: np.ndarray | None = None,
    cell_px: int | None = None,
) -> np.ndarray:
    """``xy``: [S, 2] grid square of each state; ``assistant``, ``user``: [S] probabilities.
    Returns an RGB image: "assistant" | "predicted participant"."""
    cell_px = cell_px or max(6, min(48, 300 // max(width, height)))
    maps = []
    for title, p in (("assistant's belief", assistant), ("predicted participant's belief", user)):
        grid = np.zeros((height, width))
        np.add.at(grid, (xy[:, 1], xy[:, 0]), p)
        rgb = _cmap(grid / max(grid.max(), 1e-12))
        if walkable is not None:
            rgb[~walkable] = (60, 60, 60)
        img = Image.fromarray(rgb).resize((width * cell_px, height * cell_px), Image.NEAREST)
        canvas = Image.new("RGB", (img.width, img.height + 22), "white")
        canvas.paste(img, (0, 22))
        draw = ImageDraw.Draw(canvas)
        draw.text((2, 4), f"{title} (max {grid.max():.2f})", fill="black", font=ImageFont.load_default())
        if true_xy is not None:
            x, y = true_xy
            draw.rectangle(
                [x * cell_px, 22 + y * cell_px, (x + 1) * cell_px - 1, 22 + (y + 1) * cell_px - 1],
                outline=(220, 30, 30),
                width=max(2, cell_px // 8),
            )
        maps.append(canvas)
    out = Image.new("RGB", (maps[0].width * 2 + 12, maps[0].height), "white")
    out.paste(maps[0], (0, 0))
    out.paste(maps[1], (maps[0].width + 12, 0))
    return np.asarray(out)
