"""Small helpers shared by the browser tests."""

from __future__ import annotations

from functools import partial

from domains.gridnav import DOMAIN as GRIDNAV
from domains.gridnav.env import GridNavEnv
from domains.gridnav.render import render_screen


def wait_page(page, page_id: str, timeout: float = 15000) -> None:
    page.wait_for_selector(f'[data-ase-page="{page_id}"]', timeout=timeout)


def wait_frame(page, frame_id: int, timeout: float = 15000) -> None:
    """Until the frame with this id (or a later one) is on the tab's screen."""
    page.wait_for_function(f"window.__ase && window.__ase.f >= {int(frame_id)}", timeout=timeout)


def gridnav_setup(participant, max_steps: int = 25, label: str = "Episode 1 of 1") -> GridNavEnv:
    env = GridNavEnv(max_steps=max_steps)
    participant.configure(controls=GRIDNAV.controls, max_steps=max_steps, label=label,
                          screen_for_task=lambda goal: partial(render_screen, env.world, goal))
    return env


def frame_base(participant) -> int:
    """Id of the last frame this participant was sent (the next episode's first is this + 1)."""
    return participant.frame_id
