# `ase-study simulate carracing`: the paper's Car Racing simulation (Q1's setting, and one
# point of Q5's delay sweep) with the simulated driver, a controller on the world model's
# (z, h) cloned from the expert whose belief takes every frame as live. Each condition
# drives the same tracks (`tasks`: the k-th episode of each block has the k-th track).
# --episodes sets the episodes per condition, --delay the delay, --max-steps their length;
# `ase-study sweep carracing` runs this over delays and seeds.
name: carracing-simulation
domain: carracing
description: Car Racing with observation delay, simulated driver
seed: 0
options:
  delay: 5
  max_steps: 400
simulated_user:
  name: driver
  options: {}
instructions: A simulated driver keeps the car on the road.
blocks:
  - name: unassisted
    conditions: [unassisted]
    tasks: carracing-tracks
    episodes: 4
  - name: ase
    conditions: [ase]
    tasks: carracing-tracks
    episodes: 4
  - name: random
    conditions: [random]
    tasks: carracing-tracks
    episodes: 4
  - name: oracle
    conditions: [oracle]
    tasks: carracing-tracks
    episodes: 4
