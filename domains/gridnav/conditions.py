"""The 2D-navigation conditions: the tabular kind's four (`domains.kinds.tabular`), and
ase_fixed, an ablation; each a factory of one episode's assistant."""

from __future__ import annotations

from dataclasses import replace

from assistant.tabular import TabularASE
from domains.base import AssistantContext, Condition
from domains.gridnav.user_model import models_of
from domains.kinds.tabular import standard_conditions


def _ase_fixed(ctx: AssistantContext):
    models = models_of(ctx.options)
    return TabularASE(models.problem, models.user_model(ctx.options.fixed_theta), ctx.rng, name="ase_fixed")


_STANDARD = standard_conditions(models_of)
CONDITIONS = {
    "unassisted": replace(_STANDARD["unassisted"], description="one visible object, uniformly at random"),
    "random": replace(_STANDARD["random"], description="a random object in front (the same as unassisted here)"),
    "naive_ase": _STANDARD["naive_ase"],
    "ase": _STANDARD["ase"],
    "ase_fixed": Condition(
        _ase_fixed, description="an ablation: ASE with theta held at the option fixed_theta (default 0.5), never fitted"
    ),
}
