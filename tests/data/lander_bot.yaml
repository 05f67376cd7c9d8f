# A short real-time lander study for the scripted participant's tests (tests/test_bot.py):
# two episodes of at most 3 s (45 steps at the domain's 15 steps/s).
name: lander-bot
domain: lander
seed: 5
options:
  max_steps: 45
instructions: Keep the lander level with the arrow keys.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 1
  - name: main
    conditions: [unassisted]
    episodes: 1
