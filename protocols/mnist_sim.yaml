# `ase-study simulate mnist`: the paper's MNIST simulations with a simulated participant.
# As written (--user bandwidth, paper Q1): the bandwidth-limited user is the assistant's
# own encoder f (user_model: encoder, nothing to learn); unassisted, random and ASE each
# play the same test digits (`tasks`: the k-th episode of each block has the k-th digit).
# --episodes sets the episodes per condition. --user q4 replaces the blocks with
# Algorithm 1 and a learned f_theta (see domains.mnist.plugin.q4_blocks).
name: mnist-simulation
domain: mnist
description: MNIST under a bandwidth limit, simulated user
seed: 0
options:
  split: test
  user_model: encoder
simulated_user:
  name: bandwidth
  options: {}
instructions: A simulated participant says which digit it is, one row at a time.
blocks:
  - name: unassisted
    conditions: [unassisted]
    tasks: mnist-eval
    episodes: 200
  - name: random
    conditions: [random]
    tasks: mnist-eval
    episodes: 200
  - name: ase
    conditions: [ase]
    tasks: mnist-eval
    episodes: 200
