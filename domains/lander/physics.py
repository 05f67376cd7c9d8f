"""gym's LunarLander physics with the tilt study's constants, and its viewport.

gym reads these constants as module globals, so rather than copying its source or
patching its installed module, we execute gym's ``lunar_lander.py`` a second time as a
private module and set the constants there (`domains.lander.env` subclasses its
``LunarLander``). Apart from the env so that the screen (`domains.lander.render`) can
know the viewport without importing the env that draws with it.
"""

from __future__ import annotations

import importlib.util

MAIN_ENGINE_POWER = 5.0
SIDE_ENGINE_POWER = 0.02
INITIAL_RANDOM = 250.0


def _private_gym_lunar_lander():
    """gym's lunar_lander module, loaded afresh under our own name, with the study's constants."""
    origin = importlib.util.find_spec("gymnasium.envs.box2d.lunar_lander").origin
    spec = importlib.util.spec_from_file_location("domains.lander.env._gym_lunar_lander", origin)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.MAIN_ENGINE_POWER = MAIN_ENGINE_POWER
    module.SIDE_ENGINE_POWER = SIDE_ENGINE_POWER
    module.INITIAL_RANDOM = INITIAL_RANDOM
    return module


_gym_ll = _private_gym_lunar_lander()
SCALE = _gym_ll.SCALE
VIEWPORT_W, VIEWPORT_H = _gym_ll.VIEWPORT_W, _gym_ll.VIEWPORT_H
WORLD_W, WORLD_H = VIEWPORT_W / SCALE, VIEWPORT_H / SCALE
