# A short lander protocol for browser tests: practice, one unassisted episode, one ASE
# episode with the perception model fitted on the unassisted one.
name: lander-small
domain: lander
seed: 3
instructions: Keep the lander level with the arrow keys.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 1
  - name: unassisted
    conditions: [unassisted]
    episodes: 1
  - name: assisted
    conditions: [ase]
    episodes: 1
    retrain:
      data_blocks: [unassisted]
    questionnaire:
      items: [I could tell when the lander was tilted]
