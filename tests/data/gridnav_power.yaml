# A tiny gridnav study for power tests: unassisted episodes, then ASE with theta fitted on
# every earlier participant's unassisted episodes and this participant's; few episodes,
# each ending at the goal. No counterbalanced block, so any sample size is whole cycles.
name: gridnav-power
domain: gridnav
seed: 11
options:
  dyn_smoothing: 0.1
simulated_user:
  name: bayes
  options: {theta: 0.0, dyn_smoothing: 0.2}
instructions: Reach the green goal pose.
blocks:
  - name: baseline
    conditions: [unassisted]
    tasks: power-tasks
    episodes: 4
  - name: assisted
    conditions: [ase]
    tasks: power-tasks
    episodes: 4
    retrain:
      data_blocks: [baseline]
      pool: study
