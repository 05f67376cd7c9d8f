"""`Interludes`: the protocol's pages between a participant's episodes and at the end.

Before each episode: the last episode's feedback (when its block asks for it), a break
every ``break_every`` episodes, a new block's intro. At the end: the feedback, the
debrief (blocking until Continue), then the closing page with the completion code and the
redirect (crowdsourcing). `SessionsHost` sets them from the protocol.
"""

from __future__ import annotations

from collections.abc import Callable

from study_app.participation import forms
from study_app.participation.tab import TabController
from study_app.web import pages


class Interludes:
    def __init__(self, tab: TabController):
        self.tab = tab
        self.block_intros: dict[str, str] = {}  # block name -> text shown before its first episode
        self.break_every = 0
        self.break_text = "Take a short break if you like. Continue when you are ready."
        self.feedback: Callable[[], str | None] | None = None  # after each episode: a text to show, or None
        self.debrief: str | None = None
        self.completion_code: str | None = None
        self.redirect_url: str | None = None
        self.redirect_after_s = 5.0
        self._block: str | None = None
        self._since_break = 0
        self._episodes = 0

    def page(self, text: str, *, title: str, button: str, page_id: str) -> None:
        forms.continue_page(self.tab, text, title=title, button=button, page_id=page_id)

    def before_episode(self, block: str | None) -> None:
        if self._episodes and self.feedback is not None:
            self.show_feedback()
        new_block = block is not None and block != self._block
        if self.break_every and self._since_break >= self.break_every and not new_block:
            self.page(self.break_text, title="Time for a break", button="Continue", page_id="break")
            self._since_break = 0
        if new_block:
            intro = self.block_intros.get(block)
            if intro:
                self.page(intro, title="Next part" if self._block is not None else "Before you start", button="Start", page_id="transition")
            self._block = block
            self._since_break = 0
        self._episodes += 1
        self._since_break += 1

    def show_feedback(self) -> None:
        """The last episode's outcome (the protocol's per-episode feedback), if there is one."""
        text = self.feedback() if self.feedback is not None else None
        if text:
            self.page(text, title="How it went", button="Next", page_id="feedback")

    def closing(self, text: str, title: str) -> None:
        """The last feedback, the debrief (blocking until Continue), then `done`."""
        if self._episodes and self.feedback is not None:
            self.show_feedback()
        if self.debrief:
            self.page(self.debrief, title="About this study", button="Continue", page_id="debrief")
        self.done(text, title)

    def done(self, text: str, title: str) -> None:
        """The closing page (with the completion code and redirect, if any); does not block."""
        code, url, after = self.completion_code, self.redirect_url, self.redirect_after_s
        with self.tab.cv:
            self.tab.show("closing", lambda: pages.closing_body(title, text, code, url, after), redirect=(url, after))
