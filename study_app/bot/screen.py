"""What a tab shows, read from the HTML our server sends (`study_app.web.pages` and
``templates/``), the way ``static/study.js`` reads it in a browser.

A page layer carries ``data-ase-page`` and a hidden ``<img onload="__ase.boot(cfg)">``;
the frame layer an ``<img onload="__ase.frame(this,id,ack,status,speech)">`` (or
``__ase.probe(this,id,ack)`` while screening); buttons call ``__ase.ui({...})``,
``__ase.submitForm(rid, n)`` or ``__ase.sendPid()``. The calls' arguments are JSON (the
server writes them with ``json.dumps`` / ``tojson``), so they are parsed, never evaluated.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from html.parser import HTMLParser
from typing import Any

TERMINAL_PAGES = frozenset({"closing", "declined", "refused", "screening_refused", "aborted", "invalid", "replaced", "full"})
"""Pages after which nothing more happens for this tab (besides any page drawn with the closing
card); "full" (the study is full, try again later) ends a bot too: a load test wants to know."""


@dataclass(frozen=True)
class Button:
    """A button of a page: what its click sends (``ui``: the ``__ase.ui`` payload; ``form``:
    the (rid, item count) of ``__ase.submitForm``), whether it is the page's main one."""

    id: str
    primary: bool
    ui: dict | None = None
    form: tuple[str, int] | None = None


@dataclass
class Layer:
    """One viser HTML element's content, read: a page, a frame, a probe, or nothing of ours."""

    page_id: str | None = None  # set on a page layer ("" for a page without an id)
    boot: dict | None = None  # the page's config (nonce n, task keys, ack a, dwell ms, ...)
    frame: tuple[int, int] | None = None  # (frame id, ack)
    probe: tuple[int, int] | None = None  # (probe id, ack)
    buttons: list[Button] = field(default_factory=list)
    closing: bool = False  # drawn with the closing card (the last page, or a refusal)
    asks_pid: bool = False  # the page asks for a participant id
    text: str = ""  # the words on it (the title first)
    banner: str | None = None  # the task's banner, when one is up (press to start or continue, paused)

    @property
    def terminal(self) -> bool:
        return self.page_id is not None and (self.closing or self.page_id in TERMINAL_PAGES)

    def main_button(self) -> Button | None:
        """What a willing participant clicks: agree on the consent page, else the main button, else the first."""
        by_id = {b.id: b for b in self.buttons}
        if "ase-agree" in by_id:
            return by_id["ase-agree"]
        return next((b for b in self.buttons if b.primary), self.buttons[0] if self.buttons else None)


def _call_args(code: str, name: str) -> str | None:
    """The text between ``name(`` and the last ``)`` of an inline handler, or None."""
    at = code.find(f"__ase.{name}(")
    end = code.rfind(")")
    if at < 0 or end < at:
        return None
    return code[at + len(name) + 7 : end]


def _json(text: str | None) -> Any:
    if text is None:
        return None
    try:
        return json.loads(text)
    except ValueError:
        return None


class _Reader(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.layer = Layer()
        self._in_banner = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: (v or "") for k, v in attrs}
        layer = self.layer
        if "data-ase-page" in a:
            layer.page_id = a["data-ase-page"]
        if "ase-closing" in a.get("class", "").split():
            layer.closing = True
        if a.get("id") == "ase-banner":
            layer.banner = ""
            self._in_banner = True
        if tag == "img" and "onload" in a:
            self._img(a["onload"])
        elif tag == "button" and "onclick" in a:
            self._button(a)
        elif tag == "input" and a.get("id") == "ase-pid":
            layer.asks_pid = True

    def handle_endtag(self, tag: str) -> None:
        self._in_banner = False
        if tag == "h2" and self.layer.text:  # the title, then the text
            self.layer.text += ":"

    def handle_data(self, data: str) -> None:
        words = " ".join(data.split())
        if words and self._in_banner:
            self.layer.banner = f"{self.layer.banner} {words}".strip()
        if words:
            self.layer.text = f"{self.layer.text} {words}" if self.layer.text else words

    def _img(self, code: str) -> None:
        layer = self.layer
        boot = _json(_call_args(code, "boot"))
        if isinstance(boot, dict):
            layer.boot = boot
            return
        for name in ("frame", "probe"):
            args = _call_args(code, name)
            if args is not None and args.startswith("this,"):
                values = _json("[" + args[5:] + "]")
                if isinstance(values, list) and len(values) >= 2 and all(isinstance(v, int) for v in values[:2]):
                    setattr(layer, name, (values[0], values[1]))

    def _button(self, a: dict[str, str]) -> None:
        code = a["onclick"]
        ui = _json(_call_args(code, "ui"))
        form = _json("[" + (_call_args(code, "submitForm") or "") + "]")
        button = Button(
            id=a.get("id", ""),
            primary="data-primary" in a,
            ui=ui if isinstance(ui, dict) else None,
            form=(form[0], form[1]) if isinstance(form, list) and len(form) == 2 and isinstance(form[1], int) else None,
        )
        if button.ui is not None or button.form is not None:
            self.layer.buttons.append(button)


def read_layer(html: str) -> Layer:
    """Read one HTML element's content (`Layer`); malformed HTML gives what could be read."""
    reader = _Reader()
    reader.feed(html)
    reader.close()
    return reader.layer
