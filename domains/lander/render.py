"""The participant's screen for the tilt lander, drawn as an RGB array (PIL; gym's pygame renderer is not used).

As in the study: a dark sky over flat grey ground; the lander's body and legs blended into
the background (0.1 of their colour, 0.9 of the sky) so that tilt is read off the red
indicator, a needle of 2 world units from the lander's centre drawn at the angle the
assistant chose (0 points straight up; positive is counter-clockwise, like the lander's
angle). The lander starts at the top of gym's viewport, so the frame adds a band of sky
above it (``TOP_MARGIN``) where the needle stays in view. Practice screens draw the body in its full colours, so participants can learn how
the indicator relates to the lander. ``dead_zone`` reproduces the original
code's indicator dead zone (the needle's angle shrunk toward 0 by that many radians, in
every condition); the domain's option defaults to the original's 0.1 rad, this function
to none (0), so the env's own ``render()`` draws the true angle.

A held arrow key shows as a side thruster's flame (``thrust``: the action being applied),
where gym's exhaust leaves (the left arrow fires the engine whose exhaust leaves on the
right). The flame is drawn level whatever the lander's tilt, so it tells the participant
that the key works without showing the tilt the indicator is there to show.
"""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from domains.lander.actions import LEFT, NOOP, RIGHT
from domains.lander.indicator import displayed
from domains.lander.physics import SCALE, VIEWPORT_H, VIEWPORT_W

SKY = (12, 14, 22)
GROUND = (170, 172, 178)
BODY_FILL = (128, 102, 230)  # gym's lander colours
BODY_EDGE = (77, 77, 128)
INDICATOR = (235, 40, 40)
FLAME = (255, 176, 48)
FLAME_CORE = (255, 240, 170)
FLAME_AWAY = 0.75  # world units from the lander's centre to the flame's root
FLAME_LENGTH = 1.1  # world units
FLAME_HEIGHT = 14 / 30  # gym's SIDE_ENGINE_HEIGHT / SCALE above the centre
BODY_BRIGHTNESS = 0.1
INDICATOR_LENGTH = 2.0  # world units
INDICATOR_WIDTH = 5  # pixels at scale 1
TOP_MARGIN = INDICATOR_LENGTH + 0.5  # world units of sky above gym's viewport
FRAME_W, FRAME_H = VIEWPORT_W, int(round(VIEWPORT_H + TOP_MARGIN * SCALE))  # pixels at scale 1


def blend(color, background=SKY, alpha: float = BODY_BRIGHTNESS) -> tuple[int, int, int]:
    """``alpha`` of ``color`` over ``background``."""
    return tuple(int(round(alpha * c + (1.0 - alpha) * b)) for c, b in zip(color, background))


def indicator_end(env, angle: float, dead_zone: float = 0.0) -> tuple[tuple[float, float], tuple[float, float]]:
    """Start and end of the needle in world coordinates for indicator angle ``angle``."""
    a = displayed(angle, dead_zone)
    cx, cy = env.lander.position
    return (cx, cy), (cx - INDICATOR_LENGTH * math.sin(a), cy + INDICATOR_LENGTH * math.cos(a))


def flame(env, thrust: int) -> list[tuple[float, float]] | None:
    """The side thruster's flame for action ``thrust`` (world coordinates; None: no thruster)."""
    if thrust not in (LEFT, RIGHT):
        return None
    out = 1.0 if thrust == LEFT else -1.0  # gym: lateral -1 (left) sends the exhaust out to the right
    cx, cy = env.lander.position
    x0, y0 = cx + out * FLAME_AWAY, cy + FLAME_HEIGHT
    return [(x0, y0 + 0.22), (x0 + out * FLAME_LENGTH, y0), (x0, y0 - 0.22)]


def render_screen(
    env, indicator_angle: float, *, practice: bool = False, scale: float = 1.0, dead_zone: float = 0.0, thrust: int = NOOP
) -> np.ndarray:
    """Frame [H, W, 3] uint8 of ``env``'s current world with the indicator at ``indicator_angle``
    (rad) and the flame of the side thruster that ``thrust`` fires."""
    s = SCALE * scale
    w, h = int(round(FRAME_W * scale)), int(round(FRAME_H * scale))

    def px(x: float, y: float) -> tuple[float, float]:
        return (x * s, h - y * s)

    img = Image.new("RGB", (w, h), SKY)
    draw = ImageDraw.Draw(img)
    ground = env.helipad_y
    draw.rectangle([0, px(0, ground)[1], w, h], fill=GROUND)  # flat terrain
    fill, edge = (BODY_FILL, BODY_EDGE) if practice else (blend(BODY_FILL), blend(BODY_EDGE))
    for body in [*env.legs, env.lander]:
        for fixture in body.fixtures:
            verts = [px(*(body.transform * v)) for v in fixture.shape.vertices]
            draw.polygon(verts, fill=fill, outline=edge)
    fire = flame(env, int(thrust))
    if fire is not None:
        pts = [px(*v) for v in fire]
        draw.polygon(pts, fill=FLAME)
        (ax, ay), (bx, by), (cx_, cy_) = pts
        draw.polygon([(ax, (ay * 2 + cy_) / 3), (ax + (bx - ax) * 0.55, by), (cx_, (ay + cy_ * 2) / 3)], fill=FLAME_CORE)
    (x0, y0), (x1, y1) = indicator_end(env, float(indicator_angle), dead_zone)
    width = max(1, int(round(INDICATOR_WIDTH * scale)))
    p0, p1 = px(x0, y0), px(x1, y1)
    draw.line([p0, p1], fill=INDICATOR, width=width)
    r = width / 2
    for cx, cy in (p0, p1):
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=INDICATOR)
    return np.asarray(img, dtype=np.uint8)
