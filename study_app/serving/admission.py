"""`Admission`: what a participant passes before the first instructions.

Consent (declining stores only the refusal), the crowdsourcing ids of their link, then
screening (device and connection, its figures stored). Each is asked once per participant:
a participant who comes back is not asked again, and one who declined or was screened out
is told so.
"""

from __future__ import annotations

import time

from study_app.participation.status import StatusRegistry
from study_app.web.links import completion_url


class Admission:
    def __init__(self, study, registry: StatusRegistry):
        self.protocol = study.protocol
        self.store = study.store
        self.study_id = study.study_id
        self.registry = registry

    def admit(self, participant) -> bool:
        """False when the session ends here (declined, screened out)."""
        events = self.store.read.participant_events(self.study_id, participant.pid)
        kinds = {e["kind"] for e in events}
        if not self._consent(participant, kinds):
            return False
        ids = participant.ids
        if ids and not any(e["kind"] == "crowdsourcing" and e["data"] == ids for e in events):
            self.store.add_participant_event(self.study_id, participant.pid, "crowdsourcing", ids)
        sc = self.protocol.screening
        if sc is None or "screening" in kinds:  # passed (or warned and went on) before: not again
            return True
        return self._screening(participant, sc)

    def _consent(self, participant, kinds: set[str]) -> bool:
        consent, pid = self.protocol.consent, participant.pid
        if consent is None:
            return True
        declined_url = completion_url(consent.declined_url, pid, participant.ids) if consent.declined_url else None
        if "consent_declined" in kinds:
            participant.show_refusal(
                "Not taking part", "You chose not to take part in this study. Thank you.", page_id="declined", url=declined_url
            )
            return False
        if "consent" in kinds:
            return True
        self.registry.update(pid, state="consent")
        if not participant.ask_consent(consent.text, title=consent.title, agree=consent.agree, decline=consent.decline):
            self.store.add_participant_event(self.study_id, pid, "consent_declined")
            self.registry.update(pid, state="declined consent", ended=time.time())
            participant.show_refusal(
                "Thank you",
                "You chose not to take part. Nothing about you was kept except that you declined. You may close this window.",
                page_id="declined",
                url=declined_url,
            )
            return False
        self.store.add_participant_event(self.study_id, pid, "consent", {"text": consent.text})
        return True

    def _screening(self, participant, sc) -> bool:
        pid = participant.pid
        self.registry.update(pid, state="screening")
        figures = participant.check_device(keyboard=sc.keyboard, min_width=sc.min_width, min_height=sc.min_height)
        problems = [figures["problem"]] if not figures["ok"] else []
        if figures["ok"]:
            figures.update(participant.check_connection(seconds=sc.seconds, rate_hz=sc.rate_hz))
            rtt, fps = figures["rtt_ms"], figures["fps"]
            if sc.max_rtt_ms is not None and (rtt is None or rtt > sc.max_rtt_ms):
                problems.append(
                    "Messages between your browser and the study took "
                    + ("too long to arrive" if rtt is None else f"{rtt:.0f} ms to go and come back")
                    + f"; this study needs at most {sc.max_rtt_ms:g} ms."
                )
            if sc.min_fps is not None and fps < sc.min_fps:
                problems.append(f"Your browser showed {fps:.0f} pictures per second; this study needs at least {sc.min_fps:g}.")
        refused = bool(problems) and (not figures["ok"] or sc.on_fail == "refuse")
        figures.update(passed=not problems, problems=problems, on_fail=sc.on_fail)
        figures.pop("problem", None)
        figures.pop("ok", None)
        self.store.add_participant_event(self.study_id, pid, "screening_refused" if refused else "screening", figures)
        rtt_note = "-" if figures.get("rtt_ms") is None else f"{figures['rtt_ms']:.0f} ms"
        self.registry.update(
            pid,
            note=f"screening: round trip {rtt_note}, {figures.get('fps', '-')} frames/s"
            + ("" if not problems else f" ({'refused' if refused else 'warned'})"),
        )
        if refused:
            self.registry.update(pid, state="screened out", ended=time.time())
            participant.show_refusal(
                "Sorry, this study cannot run here",
                "\n\n".join(problems) + "\n\nPlease try again later on a faster connection or another computer, or tell the experimenter.",
                page_id="screening_refused",
            )
            return False
        if problems:
            participant.show_instructions(
                "\n\n".join(problems) + "\n\nYou may go on, but the study may respond "
                "slowly. If you can, close other programs and downloads first.",
                title="Your connection is slow",
                button="Continue anyway",
                page_id="screening_warning",
            )
        return True
