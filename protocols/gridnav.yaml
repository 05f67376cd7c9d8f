# The paper's 2D-navigation study (section 4.2.1): 12 participants, 3 practice episodes,
# 5 unassisted and 5 naive-ASE episodes counterbalanced, then 5 ASE episodes with theta
# fitted on every earlier participant's data plus this participant's first two blocks.
name: gridnav
domain: gridnav
description: 2D navigation with an incomplete mental map of object locations
seed: 2019
resume: replay
options:
  dyn_smoothing: 0.1        # the user model's dynamics noise, as in the study
simulated_user:             # dry runs (simulate-study): a user who knows nothing of set (a)
  name: bayes
  options: {theta: 0.0, dyn_smoothing: 0.2}
instructions: |
  You are somewhere in a 5 x 5 building, facing north, east, south or west, but you
  cannot see where. The map shows the building from above, north up, with rows numbered
  from the top and columns from the left. Each cell has four triangles, one for each way
  you could face.

  Each step you are told about one thing directly in front of you. The orange circles
  mark where that thing could be, as far as your map knows: you are facing one of them.
  Some things are not on your map at all (then there are no circles). When the whole
  border of the map lights up orange, you are facing the outside wall.

  The green triangle is your goal: stand in that cell, facing that way.

  Keys: W moves forward one cell, A turns left, D turns right, S stays put and looks again.
  An episode ends when you reach the goal, or after 25 steps. After each episode you will be asked which goal you had
  (by its row, column and direction). The first 3 episodes are practice: the blue
  shading shows every place you could be.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 3
  - name: baseline
    intro: |
      Practice is over. From now on the blue shading is gone: you find your way with the
      map and what you are told. There are 10 episodes in this part, then a few questions.
    conditions: [unassisted, naive_ase]
    ordering: counterbalanced
    episodes: 10
    questionnaire: &gridnav_items
      title: About the last five episodes
      items:
        - I was often able to infer my current position and orientation
        - I was often able to move toward the goal
        - I often found the guidance helpful
        - I often forgot which position and orientation I believed I was in
  - name: assisted
    intro: |
      The last part: 5 more episodes, played the same way, then the same questions again.
    conditions: [ase]
    episodes: 5
    retrain:
      data_blocks: [baseline]
      pool: study
      before_block: true
    questionnaire: *gridnav_items
