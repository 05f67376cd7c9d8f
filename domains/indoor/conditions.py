"""The indoor-navigation conditions: each a factory of one episode's assistant.

- unassisted: the ambient report (one visible category, by its share of the view) passed through;
- random: a category drawn uniformly from all 34 on each report step, seen or not (the
  paper's Random baseline "randomly generates observations");
- naive_ase: ASE with b itself as the user model (theta = 1): it does not know the
  bandwidth limit, so it tends to show the whole visible set, which the user ignores (an
  ablation, not in the paper's table);
- ase: ASE with the newest user-model version (b_H itself with ``user_model: known``).

On steps without a report every condition shows nothing.
"""

from __future__ import annotations

from assistant.base import Unassisted
from assistant.sparse import SparseASE, SparseRandom
from domains.base import AssistantContext, Condition
from domains.indoor.env import NOTHING
from domains.indoor.user_model import ALL_SINGLETONS, OWN_THETA, models_of


def _any_category(info: dict):
    return ALL_SINGLETONS if info["report"] else (NOTHING,)


def _random(ctx: AssistantContext):
    return SparseRandom(_any_category, ctx.rng)


def _naive_ase(ctx: AssistantContext):
    models = models_of(ctx.options)
    return SparseASE(models.problem, models.belief_model(OWN_THETA), ctx.rng, name="naive_ase")


def _ase(ctx: AssistantContext):
    if ctx.user_model is None:
        raise ValueError("the ase condition needs a loaded user model (ctx.user_model)")
    return SparseASE(models_of(ctx.options).problem, ctx.user_model, ctx.rng, name="ase")


CONDITIONS = {
    "unassisted": Condition(lambda ctx: Unassisted(), description="the ambient report: one visible category, by its share of the view"),
    "random": Condition(_random, description="one of the 34 categories uniformly at random, seen or not"),
    "naive_ase": Condition(_naive_ase, description="ASE with the assistant's own belief update (does not know the bandwidth limit)"),
    "ase": Condition(_ase, learns=True, description="ASE with the newest user-model version (b_H with user_model: known)"),
}
