"""Domain kinds: building blocks for the common shapes of task, so a domain declares
rather than codes. Each kind brings its belief update, its user-model family with its fit,
the standard conditions, simulated users and a live belief view for the experimenter.

- `domains.kinds.tabular`: discrete states and an observation model as arrays (the Bayes
  filter of Eq. 1, the candidate search of Eq. 3, a theta family; gridnav's shape);
  `domains.kinds.sparse_tabular` is its backend for many states with deterministic
  dynamics as an index array and an observation model as a function (indoor's shape).
- `domains.kinds.indicator`: a shown scalar with a perception bias to learn (the lander's shape).
- `domains.kinds.latent`: an encoder's belief (Eq. 2; MNIST's and Car Racing's shape).

Kinds import `assistant` and `domains.base` only, never `sessions` or `study_app`.
"""
