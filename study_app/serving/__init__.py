"""A served study (``ase-study serve``): the pieces `app.StudyApp` builds, starts and stops.

`server.StudyServer` (the viser server, its tabs, participants by pid), `sessions_host`
(a session thread per participant: reattach, grace, commands) with `admission` (consent,
crowdsourcing ids, screening), `experimenter` (the experimenter's page and its refresh
thread), `preparation` (the domain's one-off preparation), `fit_progress` (the
retrainer's fits as people see them), `status_feed` (what the experimenter's page reads
from the store), `lifetime` (closing, a vanished store); `demo` (``python -m
study_app.serving.demo``) and `synthetic` (a tiny real-time domain for tests).

Imports `study_app.participation` and `study_app.web`, never `study_app.cli`.
"""
