# `ase-study simulate indoor`: the paper's Q3 table (appendix "Habitat navigation") on a
# generated floor, with the bandwidth-limited simulated user who knows the map. Each block
# plays the same tasks (`tasks`: the k-th episode of every block has the k-th start and
# goal). As written ASE knows b_H (user_model: known), as in the paper; naive ASE, which
# assumes the user takes in everything, is an ablation the paper does not have.
# --episodes sets the episodes per condition; --user-model fit fits theta on the naive-ASE
# block before the ASE block (Algorithm 1).
name: indoor-simulation
domain: indoor
description: indoor navigation, bandwidth-limited simulated user (paper Q3)
seed: 0
options:
  dyn_smoothing: 0.2        # the user model's dynamics noise, as in the paper's simulations
  obs_every: 1              # a report every step (the paper's table; the notes say every 5)
  user_model: known
simulated_user:
  name: bandwidth
  options: {theta: 0.0, dyn_smoothing: 0.2}
instructions: A simulated participant walks to the goal pose.
blocks:
  - name: unassisted
    conditions: [unassisted]
    tasks: indoor-eval
    episodes: 100
  - name: random
    conditions: [random]
    tasks: indoor-eval
    episodes: 100
  - name: naive_ase
    conditions: [naive_ase]
    tasks: indoor-eval
    episodes: 100
  - name: ase
    conditions: [ase]
    tasks: indoor-eval
    episodes: 100
