"""The indoor-navigation conditions: the sparse tabular kind's (`domains.kinds.sparse_tabular`)
with indoor's descriptions, and indoor's own random; each a factory of one episode's assistant.

- unassisted: the ambient report (one visible category, by its share of the view) passed through;
- random: a category drawn uniformly from all 34 on each report step, seen or not (the
  paper's Random baseline "randomly generates observations"), not the kind's admissible one;
- naive_ase: ASE with b itself as the user model (theta = 1): it does not know the
  bandwidth limit, so it tends to show the whole visible set, which the user ignores (an
  ablation, not in the paper's table);
- ase: ASE with the newest user-model version (b_H itself with ``user_model: known``).

On steps without a report every condition shows nothing.
"""

from __future__ import annotations

from dataclasses import replace

from assistant.sparse import SparseRandom
from domains.base import AssistantContext, Condition
from domains.indoor.env import NOTHING
from domains.indoor.user_model import ALL_SINGLETONS, models_of
from domains.kinds.sparse_tabular import sparse_conditions


def _any_category(info: dict):
    return ALL_SINGLETONS if info["report"] else (NOTHING,)


def _random(ctx: AssistantContext):
    return SparseRandom(_any_category, ctx.rng)


_KIND = sparse_conditions(models_of)
CONDITIONS = {
    "unassisted": replace(_KIND["unassisted"], description="the ambient report: one visible category, by its share of the view"),
    "random": Condition(_random, description="one of the 34 categories uniformly at random, seen or not"),
    "naive_ase": replace(_KIND["naive_ase"], description="ASE with the assistant's own belief update (does not know the bandwidth limit)"),
    "ase": replace(_KIND["ase"], description="ASE with the newest user-model version (b_H with user_model: known)"),
}
