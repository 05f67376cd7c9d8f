# Two short gridnav episodes (25 steps each: end_at_goal false) for the store-outage tests.
name: outage
domain: gridnav
seed: 3
options: {dyn_smoothing: 0.1, end_at_goal: false}
instructions: Reach the green goal pose.
blocks:
  - name: main
    conditions: [unassisted]
    episodes: 2
