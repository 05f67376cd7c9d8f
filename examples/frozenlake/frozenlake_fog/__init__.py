"""FrozenLake in fog: an ase-study domain outside the core (see the README)."""
