# The paper's Car Racing study (section 4.1.2): 2 practice episodes without delay, then
# 3 unassisted and 3 ASE episodes with a 5-step observation delay, counterbalanced.
name: carracing
domain: carracing
description: Car Racing with observation delay
seed: 2019
resume: replay
options:
  delay: 5
instructions: |
  Drive the car along the track; the gas is pulsed for you. Hold the LEFT or RIGHT arrow
  key to steer. The picture is sometimes delayed. Each episode lasts 50 seconds.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 2
    options:
      delay: 0
  - name: main
    conditions: [unassisted, ase]
    ordering: counterbalanced
    episodes: 6
    questionnaire:
      title: About the last three episodes
      items:
        - I was able to keep the car on the road
        - I could anticipate the consequences of my steering actions
        - I could tell when the car was about to go off road
        - I could tell when I needed to steer to keep the car on the road
        - I was often able to determine the car's current position using the picture on the screen
        - I could tell that the picture on the screen was sometimes delayed
        - The delay made it harder to perform the task
