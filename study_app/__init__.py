"""The browser study app (viser) and the `ase-study` command line.

- `app.StudyApp` (``ase-study serve``): builds and starts the pieces of a served study and
  stops them: `sessions_host.SessionsHost` (a session thread per participant, with
  `admission`), `preparation`, `fit_progress`, `status_feed`, `experimenter` (the
  experimenter's page and what it asks of the study) and `lifetime` (closing, a vanished
  store).
- `server.StudyServer`: the viser server; one private view per tab; participants by pid;
  the experimenter view behind a token.
- `participant.BrowserParticipant`: a person in a tab as a `Participant` of the one step
  loop, plus the session hooks (instructions, questionnaires, progress, closing): a thin
  adapter over `tab.TabController` (the attached tab, its events, pause and abort),
  `input_policy` (turn-based, real-time), `step_timer` (timing on an injected clock),
  `screen_feed` (the episode's frames), `interludes` (the pages between episodes), `forms`
  and `screening`; `ParticipantDisconnected` / `ParticipantAborted`.
- `status.StatusRegistry`: what the experimenter view shows (runner and app write it).
- `keys`: the browser -> server channel (key-down/up, blur, clicks) and why it exists.
- `frames`: frame encoding and the per-step timing records; `pages`: every page's HTML,
  from the Jinja2 templates in ``templates/``; ``static/``: the page's JS and CSS
  (`assets` reads both with importlib.resources); `feedback`: per-episode feedback.
- `demo`: ``python -m study_app.demo``; `synthetic`: a tiny real-time domain for tests.
"""

from sessions.store.provenance import package_version as _package_version

__version__ = _package_version()
"""From the installed package's metadata: pyproject.toml's version is the one source."""
