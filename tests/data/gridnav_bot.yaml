# A short gridnav study for the scripted participant's tests (tests/test_bot.py): every page
# a person meets (consent, the device and connection checks, instructions, the task with its
# goal question, a questionnaire with its confirmation, the closing page), in two episodes.
name: gridnav-bot
domain: gridnav
seed: 11
options:
  end_at_goal: false    # every episode runs its 25 steps
consent:
  text: This is a test study. Do you agree to take part?
screening:
  seconds: 0.5
  rate_hz: 20
instructions: Reach the green goal pose.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 1
  - name: main
    conditions: [unassisted]
    episodes: 1
    questionnaire:
      items: [I was often able to infer my current position and orientation, I often found the guidance helpful]
