# `ase-study simulate gridnav`: Algorithm 1 with a simulated user, the way the 2D-navigation
# study ran. Unassisted and naive-ASE episodes come first on the same tasks (the k-th
# episode of each condition has the same start and goal), theta is fitted on all of them,
# then ASE plays the same tasks again. --episodes sets the episodes per condition.
name: gridnav-simulation
domain: gridnav
description: 2D navigation, simulated user blind to set (a)
seed: 0
# --layout sparse puts unique known landmarks in only 8 of the 25 cells (learning theta
# matters there; on the paper's layout any theta < 1 shows the same); --fixed-theta T adds
# a block of ase_fixed (theta held at T, never fitted) on the same tasks; --user picks a
# simulated user inside the model family (bayes) or outside it (dynamics, forgetful,
# temperature).
options:
  dyn_smoothing: 0.2        # the user model's dynamics noise, as in the paper's simulations
  layout: paper             # every cell has one object of each set, as in the study
  end_at_goal: true         # an episode ends on reaching the goal pose, as the original did
simulated_user:
  name: bayes
  options: {theta: 0.0, dyn_smoothing: 0.2}
instructions: A simulated participant navigates to the goal.
blocks:
  - name: baseline
    conditions: [unassisted, naive_ase]
    ordering: interleaved
    tasks: gridnav-tasks
    episodes: 20
  - name: assisted
    conditions: [ase]
    tasks: gridnav-tasks
    episodes: 10
    retrain:
      data_blocks: [baseline]
      before_block: true
