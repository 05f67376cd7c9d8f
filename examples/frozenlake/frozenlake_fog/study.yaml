# A simulated study of FrozenLake in fog: unassisted and naive-ASE episodes on shared tasks,
# theta fitted on them, then ASE on the same tasks.
#   ase-study simulate-study frozenlake_fog/study.yaml --participants 4 --db fog.sqlite
#   ase-study analyze --db fog.sqlite
name: frozenlake-fog
domain: frozenlake_fog
description: FrozenLake with a foggy report; the simulated user ignores reports of the rightmost column
seed: 0
options: {map_name: 4x4, is_slippery: false, fog: 0.6}
simulated_user:
  name: bayes
  options: {theta: 0.0, dyn_smoothing: 0.5}
instructions: Cross the frozen lake to the green goal. You do not see where you are; the fog tells you, not always right.
blocks:
  - name: baseline
    conditions: [unassisted, naive_ase]
    ordering: interleaved
    tasks: lake
    episodes: 10
  - name: assisted
    conditions: [ase]
    tasks: lake
    episodes: 5
    retrain: {data_blocks: [baseline]}
