"""Building blocks for the common kinds of domain, so that most tasks declare rather than code.

- `domains.kinds.tabular`: discrete states and an observation model as arrays (gridnav, indoor).
- `domains.kinds.indicator`: a shown scalar with a perception bias to learn (the lander).
- `domains.kinds.latent`: an encoder's belief (MNIST, Car Racing).
"""
