"""What every exported column means: written as ``codebook.csv`` beside the tables and
printed in the analysis report. A test checks that every column export writes is here."""

from __future__ import annotations

ISO = "the same time as ISO 8601 in UTC"

SESSION_EVENTS = ("reload", "back_forward", "takeover", "hidden", "disconnected", "reconnected")
"""The kinds of ``participant_events`` a served session's life writes (one row per event):
what `analyze` counts per participant for exclusion rules."""

CODEBOOK: dict[str, dict[str, str]] = {
    "studies": {
        "id": "study id (referenced as study_id)",
        "name": "the protocol's name (or the --study name of a dry run)",
        "domain": "the domain (task) of the study",
        "seed": "the protocol's seed; every episode's seeds derive from it",
        "protocol_yaml": "the protocol as it ran (flags applied)",
        "created": "when the study was first started (seconds since 1970, UTC)",
        "created_iso": ISO,
    },
    "participants": {
        "id": "participant row id (referenced as participant_id)",
        "study_id": "the study (studies.id)",
        "pid": "the participant id as typed or linked",
        "idx": "arrival index among participants of the same kind; drives counterbalancing",
        "status": "active (not finished) or finished",
        "created": "when the participant's first episode started (seconds since 1970, UTC)",
        "created_iso": ISO,
        "finished": "when the participant finished the schedule (empty: not finished)",
        "finished_iso": ISO,
        "simulated": "1 for a simulated participant of a dry run, 0 for a person",
    },
    "model_versions": {
        "id": "user-model version id (referenced by episodes.model_version_id)",
        "study_id": "the study (studies.id)",
        "for_participant": "the participant whose learning conditions use it (participants.id)",
        "params": "the fitted parameters (JSON)",
        "trained_on": "ids of the episodes the fit was trained on (JSON list)",
        "losses": "the fit's loss per iteration (JSON list)",
        "artifact": "the fitted network's weights (base64), when the model has any",
        "artifact_sha256": "SHA-256 of the artifact",
        "fit_seconds": "how long the fit took",
        "started": "when the fit started (seconds since 1970, UTC)",
        "started_iso": ISO,
        "finished": "when the fit finished and was stored",
        "finished_iso": ISO,
    },
    "episodes": {
        "id": "episode id (referenced as episode_id)",
        "participant_id": "the participant (participants.id)",
        "pid": "the participant id as typed or linked (participants.pid; added by export)",
        "schedule_index": "position of the episode in the participant's schedule",
        "attempt": "0 for the first try of this schedule item, 1 after an interruption, ...",
        "block": "the protocol block",
        "condition": "the assistance condition (unassisted, random, naive_ase, ase, ...)",
        "practice": "1 for a practice episode (not analysed, never trained on)",
        "options": "the domain options of the episode (JSON)",
        "env_seed": "seed of the task (start, goal, digit, terrain)",
        "assistant_seed": "seed of the assistant's random choices",
        "user_seed": "seed of a simulated user's random choices",
        "model_version_id": "the user-model version the assistant used (model_versions.id; empty: the initial model)",
        "task": "the task as set by the environment (JSON)",
        "question": "the end-of-episode question's options (JSON)",
        "answer": "the participant's answer to it (index of the option)",
        "answer_task": "the task the answer names (JSON)",
        "status": "running, finished, or aborted (cut short: its steps are kept)",
        "started": "when the episode started (seconds since 1970, UTC)",
        "started_iso": ISO,
        "ended": "when it finished or was aborted",
        "ended_iso": ISO,
    },
    "steps": {
        "episode_id": "the episode (episodes.id)",
        "pid": "the participant id as typed or linked (participants.pid; added by export)",
        "t": "step number within the episode, from 0",
        "ambient": "the true observation the environment produced (JSON, the domain's stored form)",
        "ambient_name": "a readable name of the true observation, where the domain has one",
        "shown": "the observation the participant was shown (JSON; the assistant's synthesis in assisted conditions)",
        "shown_name": "a readable name of the shown observation, where the domain has one",
        "action": "the participant's action (JSON)",
        "reward": "the environment's reward for the step",
        "measures": "the domain's per-step measures (JSON)",
        "frame_sent": "when the frame was sent to the browser (seconds since 1970, UTC)",
        "frame_sent_iso": ISO,
        "action_at": "when the action was handed to the step loop",
        "action_at_iso": ISO,
        "lag_steps": "how many steps late the deciding key event landed (0: on the current frame)",
        "logged": "when the step was committed to the store",
        "logged_iso": ISO,
        "frame": "id of the frame shown for the step",
        "encode_ms": "time to encode the frame (ms)",
        "frame_bytes": "size of the encoded frame (bytes)",
        "key_events": "key events that landed on this step",
        "stale_presses": "presses made on an older frame, ignored (turn-based)",
        "wait_ms": "how long the step waited for the participant (turn-based response time, ms)",
        "paused_s": "seconds of the step spent paused (tab hidden, connection lost, experimenter)",
    },
    "questionnaire_answers": {
        "id": "answer row id",
        "participant_id": "the participant (participants.id)",
        "pid": "the participant id as typed or linked (participants.pid; added by export)",
        "schedule_index": "position of the questionnaire in the participant's schedule",
        "block": "the block it followed",
        "condition": "the condition it was about (empty: an interleaved block as a whole)",
        "item_index": "position of the item in the questionnaire",
        "item": "the item's text",
        "answer": "the answer on the scale (1 = strongly disagree ... 7 = strongly agree)",
        "answered": "when it was answered (seconds since 1970, UTC)",
        "answered_iso": ISO,
    },
    "participant_events": {
        "id": "event row id",
        "study_id": "the study (studies.id)",
        "pid": "the participant id the event belongs to (it may have no participants row: a refusal writes none)",
        "kind": "consent (given), consent_declined, screening (passed or warned), screening_refused, "
        "crowdsourcing (platform ids), resumed (an aborted session un-aborted); "
        "the session's life: reload (the same tab loaded the page again), takeover (another tab took the session), "
        "hidden (the page was hidden, then visible again), disconnected (the connection dropped mid-session), "
        "reconnected (the same page came back after its connection dropped), back_forward (the page came back "
        "by the browser's back or forward button); a reload, back/forward or closed tab is a disconnected row, then "
        "the row saying how the participant came back",
        "data": "the event's figures (JSON): screening rtt_ms, fps, frames, width, height, touch, keyboard; "
        "crowdsourcing PROLIFIC_PID, STUDY_ID, SESSION_ID or workerId, assignmentId, hitId; "
        "hidden hidden_s (how long the page was hidden); reload, back_forward, takeover, reconnected away_s "
        "(how long no tab was attached); disconnected hidden_s (when the page was hidden as it went); "
        "all of the session's life: page (the page on screen: task, questionnaire, instructions, ...)",
        "at": "when it happened (seconds since 1970, UTC)",
        "at_iso": ISO,
    },
    "provenance": {
        "study_id": "the study (studies.id)",
        "study": "the study's name",
        "run": "the run's id: one row per run of the study (a serve, a dry run, a resume), oldest first",
        "started": "when the run started (seconds since 1970, UTC)",
        "started_iso": ISO,
        "ase_study": "the version of ase-study that ran it",
        "git_commit": "the git commit of the checkout it ran from (empty: an installed package)",
        "git_dirty": "True when the checkout had uncommitted changes to tracked files",
        "python": "the Python version",
        "numpy": "the numpy version",
        "torch": "the torch version",
        "gymnasium": "the gymnasium version",
        "viser": "the viser version",
        "platform": "the operating system and machine (Python's platform.platform())",
        "domain": "the study's domain",
        "domain_distribution": "the installed distribution its code came from (ase-study for a shipped domain)",
        "domain_version": "that distribution's version",
        "command": "the command that ran it (ase-study serve, ase-study simulate-study, ...)",
        "other": "fields recorded by another version of ase-study (JSON), if any",
    },
    "manifest": {
        "rows": "manifest.json: rows written per table (written last: an export without it is incomplete)",
    },
}

TIDY_CODEBOOK: dict[str, dict[str, str]] = {
    "tidy_episodes": {
        "pid": "the participant id as typed or linked (participants.pid)",
        "simulated": "1 for a simulated participant of a dry run, 0 for a person",
        "study": "the study's name (studies.name)",
        "domain": "the study's domain",
        "episode_id": "the episode (episodes.id)",
        "trial_index": "position of the episode among the participant's episodes (tries included), from 0",
        "schedule_index": "position of the episode in the participant's schedule",
        "attempt": "0 for the first try of this schedule item, 1 after an interruption, ...",
        "block": "the protocol block",
        "condition": "the assistance condition's name",
        "condition_label": "the condition's readable label from the domain (its description where it has no label)",
        "condition_index": "position of the episode among the participant's episodes of this condition in this block, from 0",
        "practice": "1 for a practice episode (not analysed), 0 otherwise",
        "status": "running, finished, or aborted (cut short)",
        "steps": "how many steps the episode stored",
        "paused_s": "seconds of the episode spent paused (sum over its steps)",
        "answer": "the participant's answer to the end-of-episode question (index of the option)",
        "started_iso": "when the episode started (ISO 8601, UTC)",
        "ended_iso": "when it finished or was aborted (ISO 8601, UTC)",
        "duration_s": "seconds from start to end",
        "measure_<name>": "each of the domain's episode measures (what analyze reports), one numeric column each",
    },
    "tidy_answers": {
        "pid": "the participant id as typed or linked (participants.pid)",
        "simulated": "1 for a simulated participant of a dry run, 0 for a person",
        "study": "the study's name (studies.name)",
        "schedule_index": "position of the questionnaire in the participant's schedule",
        "block": "the block it followed (join to tidy_episodes on pid and block)",
        "condition": "the condition it was about (empty: the block as a whole)",
        "condition_label": "that condition's readable label from the domain",
        "item_index": "position of the item in the questionnaire",
        "item": "the item's text",
        "answer": "the answer on the scale (1 = strongly disagree ... 7 = strongly agree)",
        "answered_iso": "when it was answered (ISO 8601, UTC)",
    },
}
"""The tidy files' columns (`sessions.store.tidy`): one row per episode, and one per questionnaire item."""

EPOCH_COLUMNS = {table: tuple(c.removesuffix("_iso") for c in cols if c.endswith("_iso")) for table, cols in CODEBOOK.items()}
"""Per table, the time columns that get an ``_iso`` twin in exports."""
