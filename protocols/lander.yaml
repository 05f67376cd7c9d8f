# The paper's Lunar Lander study (section 4.2.2): 5 practice, 10 unassisted, 5 training
# episodes with the perception model retrained after each, then 10 ASE episodes.
name: lander
domain: lander
description: Lunar Lander with a tilt indicator
seed: 2019
resume: replay
simulated_user:             # dry runs: a user who perceives half the shown angle
  name: half
  options: {}
instructions: |
  Keep the lander upright while it descends; the main engine fires by itself. Hold the
  LEFT or RIGHT arrow key to fire a side thruster; release it to stop. The red line
  shows the lander's tilt. Each episode lasts 10 seconds.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 5
  - name: unassisted
    conditions: [unassisted]
    episodes: 10
    questionnaire: &lander_items
      title: About the last episodes
      items:
        - I could tell when the lander was tilted
        - I was able to straighten the lander before it tilted out of control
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
    episodes: 10
    retrain:
      data_blocks: [unassisted, training]
      before_block: true
    questionnaire: *lander_items
