"""The tilt lander's conditions: each a factory of one episode's assistant.

The shown observation is the indicator angle (a float). Unassisted shows the true angle;
ASE shows the inverse of the user-model version it is given (``ctx.user_model``, a
`LogisticPerception` from `LanderFamily.load`): until the first fit that is b_init, a
user who perceives what is shown, so ASE then shows (almost exactly) the true angle.
"""

from __future__ import annotations

from assistant.perception import PerceptionASE, ShowFeature
from domains.base import AssistantContext, Condition
from domains.lander.user_model import true_angle


def _ase(ctx: AssistantContext) -> PerceptionASE:
    if ctx.user_model is None:
        raise ValueError("the ase condition needs a user model (LanderFamily.load of a version)")
    return PerceptionASE(ctx.user_model, true_angle, name="ase")


CONDITIONS = {
    "unassisted": Condition(lambda ctx: ShowFeature(true_angle), description="the indicator at the true angle"),
    "ase": Condition(_ase, learns=True, description="the indicator at the inverse of the newest fitted perception model"),
}
