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
  LEFT or RIGHT arrow key to fire a side thruster (you see its flame); release it to
  stop. The red line shows the lander's tilt: keep it pointing straight up.

  Each episode starts when you press the space bar (or an arrow key) and ends when the
  lander touches the ground, usually after 7 to 9 seconds (at most 10). The first 5
  episodes are practice, with the lander drawn in full colour; after each one you are
  told whether it landed.
blocks:
  - name: practice
    practice: true
    feedback: true
    conditions: [unassisted]
    episodes: 5
  - name: unassisted
    intro: |
      Practice is over. From now on the lander itself is hard to see: read its tilt off
      the red line. 10 episodes, then two questions.
    conditions: [unassisted]
    episodes: 10
    questionnaire: &lander_items
      title: About the last episodes
      items:
        - I could tell when the lander was tilted
        - I was able to straighten the lander before it tilted out of control
  - name: training
    intro: |
      Next part: 15 more episodes, played the same way. Between episodes the study may
      take a few seconds to get ready.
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
