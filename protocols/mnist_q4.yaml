# Paper Q4 as a live study: ASE learns f_theta, an RNN model of this person's digit
# recognition (user_model: rnn), from their own answers, between episodes. A baseline
# block (random rows and naive ASE, whose user model is the assistant's encoder f,
# interleaved) starts D; before the ASE block f_theta is fitted on every earlier
# participant's baseline and ASE episodes plus this participant's baseline, and refit in
# the background after each ASE episode (the next episode uses the newest finished fit).
# 300 Adam iterations take about a second on a CPU, well within a person's 28 steps.
name: mnist-q4
domain: mnist
description: Digit classification under a bandwidth limit, with a learned user model (paper Q4)
seed: 2019
resume: replace
options:
  user_model: rnn
  readout: policy
  fit:                      # a person's D is small: a short constant-step fit (the default, 6000
    iterations: 300         # cosine-annealed iterations, is what simulations of 6,000 episodes need)
    lr_schedule: constant
    batch_size: 32
simulated_user:             # dry runs (simulate-study): the Q4 user, its own LSTM classifier
  name: q4
  options: {}
instructions: |
  A handwritten digit is revealed one row of pixels at a time. At every step, choose the
  digit you think it is (keys 0-9), or N for "not sure". You may change your answer at
  every step; answer as early and as accurately as you can. Between digits the assistant
  learns from your answers which rows help you most; after each digit you are told what
  it was. There are 12 digits in two parts of 6.
blocks:
  - name: baseline
    feedback: true
    conditions: [random, naive_ase]
    ordering: interleaved
    episodes: 6
  - name: assisted
    intro: |
      The second part: 6 more digits. Between digits the study may take a few seconds to
      get ready.
    feedback: true
    conditions: [ase]
    episodes: 6
    retrain:
      data_blocks: [baseline]
      include_block: true
      before_block: true
      after_each_episode: true
      pool: study
