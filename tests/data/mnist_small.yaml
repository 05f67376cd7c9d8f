# A small mnist protocol for tests: the shipped study's shape (protocols/mnist.yaml) with
# 6 digits. tests/test_mnist_study.py adds `options: {weights: <tiny weights file>}`;
# run as it is, it uses the cached default networks (trained on first use).
name: mnist-small
domain: mnist
seed: 11
resume: replace
simulated_user:
  name: bandwidth
  options:
    not_sure_below: 0.5  # some "not sure" answers, so their 0.1 score is exercised
instructions: Say which digit it is, one row at a time.
blocks:
  - name: digits
    conditions: [unassisted, random, ase]
    ordering: interleaved
    episodes: 6
