"""One participant in a tab, as a `Participant` of the one step loop.

`participant.BrowserParticipant` (the adapter the runner drives) over `tab.TabController`
(the attached tab, its events, pause and abort), `input_policy` (turn-based, real-time),
`step_timer` (timing on an injected clock), `frames` (frame encoding, per-step timing
records), `screen_feed` (the episode's frames), `interludes` (the pages between episodes),
`forms`, `screening`, `feedback` (per-episode feedback) and `status` (what the
experimenter's page shows of each participant).

Imports `study_app.web` and nothing above it.
"""
