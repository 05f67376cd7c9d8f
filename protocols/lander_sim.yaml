# `ase-study simulate lander`: Algorithm 1 with a simulated user, the way the lander study
# ran (paper section 4.2.2). Unassisted episodes first; the perception model is fitted on
# them before training, then refitted after each training episode (on the unassisted
# episodes and the training episodes so far); the assisted block plays with the last fit.
# The assisted block shares its tasks with the unassisted one, so the k-th ASE episode
# starts like the k-th unassisted one (same random force and push): paired starts.
# --episodes sets the unassisted and assisted blocks, --train-episodes the training block.
name: lander-simulation
domain: lander
description: Lunar Lander with a tilt indicator, simulated user who perceives half the angle
seed: 0
# The needle is drawn with the original's 0.1 rad dead zone, and simulated users see it as
# drawn, which takes even the half user outside ASE's model family; --dead-zone 0 keeps
# half/offset/unbiased inside it. --user late|deadzone|noisy: users outside it by design.
options:
  dead_zone: 0.1
simulated_user:
  name: half
  options: {}
instructions: A simulated participant keeps the lander level.
blocks:
  - name: unassisted
    conditions: [unassisted]
    tasks: lander-starts
    episodes: 10
  - name: training
    conditions: [ase]
    episodes: 5
    retrain:
      data_blocks: [unassisted]
      include_block: true
      before_block: true
      after_each_episode: true
  - name: assisted
    conditions: [ase]
    tasks: lander-starts
    episodes: 10
    retrain:
      data_blocks: [unassisted, training]
      before_block: true
