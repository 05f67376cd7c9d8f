# A small gridnav protocol for tests: the shipped study's shape with fewer episodes.
name: gridnav-small
domain: gridnav
seed: 7
options:
  dyn_smoothing: 0.1
  end_at_goal: false    # every episode runs its 25 steps: the tests count steps and key presses
simulated_user:
  name: bayes
  options: {theta: 0.0}
instructions: Reach the green goal pose.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 1
  - name: baseline
    conditions: [unassisted, naive_ase]
    ordering: counterbalanced
    episodes: 4
    questionnaire:
      items: [I was often able to infer my current position and orientation, I often found the guidance helpful]
  - name: assisted
    conditions: [ase]
    episodes: 2
    retrain:
      data_blocks: [baseline]
      pool: study
    questionnaire:
      items: [I often found the guidance helpful]
