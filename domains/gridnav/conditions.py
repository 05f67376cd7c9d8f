"""The 2D-navigation conditions: each a factory of one episode's assistant."""

from __future__ import annotations

from assistant.base import Unassisted
from assistant.tabular import RandomAssistant, TabularASE
from domains.base import AssistantContext, Condition
from domains.gridnav.user_model import INITIAL_THETA, models_of


def _random(ctx: AssistantContext):
    return RandomAssistant(models_of(ctx.options).problem, ctx.rng)


def _naive_ase(ctx: AssistantContext):
    models = models_of(ctx.options)
    return TabularASE(models.problem, models.user_model(INITIAL_THETA), ctx.rng, name="naive_ase")


def _ase(ctx: AssistantContext):
    return TabularASE(models_of(ctx.options).problem, ctx.user_model, ctx.rng, name="ase")


def _ase_fixed(ctx: AssistantContext):
    models = models_of(ctx.options)
    return TabularASE(models.problem, models.user_model(ctx.options.fixed_theta), ctx.rng, name="ase_fixed")


CONDITIONS = {
    "unassisted": Condition(lambda ctx: Unassisted(), description="one visible object, uniformly at random"),
    "random": Condition(_random, description="a random object in front (the same as unassisted here)"),
    "naive_ase": Condition(_naive_ase, description="ASE with the initial user model (theta = 1) throughout"),
    "ase": Condition(_ase, learns=True, description="ASE with the newest fitted theta"),
    "ase_fixed": Condition(_ase_fixed, description="an ablation: ASE with theta held at the option fixed_theta (default 0.5), never fitted"),
}
