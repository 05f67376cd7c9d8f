# Indoor navigation with spoken guidance, in the browser (beyond the paper, which only
# simulated it): the participant sees the floor plan (their mental map) and the goal pose,
# never their own position, and is told, in text and aloud, one thing in view each step,
# the way a visually impaired person would hear it. Unassisted passes on the ambient report
# (mostly walls, floor and ceiling); ASE names the thing that best tells where they are.
# 1 practice episode, then 3 unassisted and 3 ASE episodes, counterbalanced.
name: indoor
domain: indoor
description: indoor navigation on a floor plan from spoken reports of one thing in view
seed: 2024
resume: replay
options:
  speak: true               # each report is also said aloud (the browser's speech synthesis)
  obs_every: 1
simulated_user:             # dry runs (simulate-study)
  name: bandwidth
  options: {theta: 0.0, dyn_smoothing: 0.2}
instructions: |
  You are somewhere on this floor, facing north, east, south or west, but you cannot see
  where. Each step you are told (and hear) one thing that is in view in front of you; the
  map lights every place where that thing stands. Walls, floor and ceiling are in view
  almost everywhere. The green arrow is your goal: stand in that cell, facing that way.

  Keys: W moves forward one cell, A turns left, D turns right, S stays put.

  An episode ends at the goal, or after 100 steps. After each episode you will be asked
  which goal you had. The first episode is practice.
blocks:
  - name: practice
    practice: true
    conditions: [ase]
    episodes: 1
  - name: main
    intro: |
      Practice is over. 6 more episodes, played the same way, then a few questions.
    conditions: [unassisted, ase]
    ordering: counterbalanced
    episodes: 6
    questionnaire:
      title: About the last three episodes
      items:
        - I was often able to infer my current position and orientation
        - I was often able to move toward the goal
        - I often found the guidance helpful
        - I often forgot which position and orientation I believed I was in
