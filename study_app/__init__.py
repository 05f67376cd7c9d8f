"""The browser study app (viser) and the `ase-study` command line.

- `server.StudyServer`: the viser server; one private view per tab; participants by pid;
  the experimenter view behind a token.
- `participant.BrowserParticipant`: a person in a tab as a `Participant` of the one step
  loop, plus the session hooks (instructions, questionnaires, progress, closing);
  `ParticipantDisconnected` / `ParticipantAborted`.
- `status.StatusRegistry`: what the experimenter view shows (runner and app write it).
- `keys`: the browser -> server channel (key-down/up, blur, clicks) and why it exists.
- `frames`: frame encoding and the per-step timing records; `pages`: every page's HTML.
- `demo`: ``python -m study_app.demo``; `synthetic`: a tiny real-time domain for tests.
"""
