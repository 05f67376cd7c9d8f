"""gym's CarRacing road drawing, the same pixels for a fraction of the CPU.

gym's ``_render_road`` moves every polygon of the playfield (400 grass patches and some
300 road tiles) to the screen one vertex at a time in Python (a ``pygame.math.Vector2``
rotation per vertex) and then draws the few dozen that can be on screen. At 20 steps/s
that was most of a real-time session's CPU (about 10 of the 15 ms of an env step, measured
with ``benchmarks/bench_carracing_browser.py``), and it holds the GIL, so sessions in one
server queue behind each other. `draw_road` moves all vertices at once with numpy, with
the same floating-point operations in the same order as gym and pygame (the angle reduced
to [0, 2 pi) as ``Vector2.rotate_rad`` does; pygame's exact quarter turns fall back to
gym's own code), keeps gym's visibility test and draws the same polygons in the same order
with the same coordinates: the frame is bit-identical, which replay relies on (a stored
frame's digest is compared with the re-rendered one; ``tests/test_carracing_drawing.py``
compares against gym's drawing).
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium.envs.box2d.car_racing import GRASS_DIM, MAX_SHAPE_DIM, PLAYFIELD, WINDOW_H, WINDOW_W
from pygame import gfxdraw

_EPSILON = 1e-6  # pygame's VECTOR_EPSILON: within it of a quarter turn, Vector2 rotates exactly


def _grass() -> list[list[tuple[float, float]]]:
    """gym's grass patches, in its order."""
    return [
        [
            (GRASS_DIM * x + GRASS_DIM, GRASS_DIM * y + 0),
            (GRASS_DIM * x + 0, GRASS_DIM * y + 0),
            (GRASS_DIM * x + 0, GRASS_DIM * y + GRASS_DIM),
            (GRASS_DIM * x + GRASS_DIM, GRASS_DIM * y + GRASS_DIM),
        ]
        for x in range(-20, 20, 2)
        for y in range(-20, 20, 2)
    ]


class RoadPolygons:
    """Every polygon gym draws for one track, as one vertex array (built once per track)."""

    def __init__(self, env):
        b = PLAYFIELD
        field = [(b, b), (b, -b), (-b, -b), (-b, b)]
        polys = [field, *_grass(), *([(p[0], p[1]) for p in poly] for poly, _ in env.road_poly)]
        self.n_fixed = len(polys) - len(env.road_poly)  # the field and the grass: their colours never change
        sizes = np.array([len(p) for p in polys])
        self.starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        self.xy = np.array([v for p in polys for v in p], dtype=np.float64).reshape(-1, 2)
        self.road = env.road_poly


def _quarter_turn(angle: float) -> bool:
    a = math.fmod(angle, 2 * math.pi)
    if a < 0:
        a += 2 * math.pi
    return math.fmod(a + _EPSILON, math.pi / 2) < 2 * _EPSILON


def draw_road(env, zoom: float, translation, angle: float, fallback) -> None:
    """gym's ``CarRacing._render_road(zoom, translation, angle)`` on ``env.surf``;
    ``fallback`` is gym's own (for pygame's exact quarter turns)."""
    if _quarter_turn(angle):
        return fallback(zoom, translation, angle)
    polys = getattr(env, "_ase_road", None)
    if polys is None or polys.road is not env.road_poly:
        polys = env._ase_road = RoadPolygons(env)
    a = math.fmod(angle, 2 * math.pi)
    if a < 0:
        a += 2 * math.pi
    c, s = math.cos(a), math.sin(a)
    x, y = polys.xy[:, 0], polys.xy[:, 1]
    sx = (c * x - s * y) * zoom + translation[0]
    sy = (s * x + c * y) * zoom + translation[1]
    inside = (-MAX_SHAPE_DIM <= sx) & (sx <= WINDOW_W + MAX_SHAPE_DIM) & (-MAX_SHAPE_DIM <= sy) & (sy <= WINDOW_H + MAX_SHAPE_DIM)
    shown = np.logical_or.reduceat(inside, polys.starts)
    shown[0] = True  # the background field is drawn unclipped
    ends = np.append(polys.starts[1:], len(sx))
    surf, road, n_fixed = env.surf, env.road_poly, polys.n_fixed
    for i in np.flatnonzero(shown):
        lo, hi = polys.starts[i], ends[i]
        poly = list(zip(sx[lo:hi].tolist(), sy[lo:hi].tolist()))
        # a tile's colour changes in place when the car first drives on it: read it now
        color = env.bg_color if i == 0 else env.grass_color if i < n_fixed else [int(c) for c in road[i - n_fixed][1]]
        gfxdraw.aapolygon(surf, poly, color)
        gfxdraw.filled_polygon(surf, poly, color)
