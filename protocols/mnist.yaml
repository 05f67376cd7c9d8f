# The paper's MNIST study (section 4.1.1): 25 digits per participant, the unassisted,
# random and ASE conditions randomly interleaved (seeded per participant). The paper
# reports no questionnaire for this study.
name: mnist
domain: mnist
description: Digit classification under a bandwidth limit of one pixel row per step
seed: 2019
resume: replace
# ASE's user model is the assistant's own encoder f (user_model: encoder, the default):
# the paper's MNIST study had nothing to learn, so there is no retrain section.
options:
  user_model: encoder
simulated_user:             # dry runs (simulate-study): the paper's bandwidth-limited user
  name: bandwidth
  options: {}
instructions: |
  A handwritten digit is revealed one row of pixels at a time. At every step, choose the
  digit you think it is (keys 0-9), or N for "not sure". You may change your answer at
  every step; answer as early and as accurately as you can.

  There are 25 digits, with a short break after every 8. After each digit you are told
  what it was.
breaks:
  every: 8
  text: Time for a short break. Rest your eyes for a moment, then continue when you are ready.
blocks:
  - name: digits
    feedback: true
    conditions: [unassisted, random, ase]
    ordering: interleaved
    episodes: 25
