"""HTML of every participant and experimenter page (rendered by viser's ``gui.add_html``).

The participant pages are Jinja2 templates in ``study_app/templates/`` (autoescaped), their
style is ``static/study.css`` and their behaviour ``static/study.js`` (both put into the
page's ``<head>`` by `study_app.web.client`). Our layers cover the whole window, so a
participant has nothing of viser's to fiddle with. Buttons talk to the server through
``window.__ase`` (see ``study_app.web.keys``). Every string from outside (protocol wording,
items, pids) is escaped.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

from study_app.web.assets import paragraphs, render
from study_app.web.keys import GIF_1PX, boot_html


def esc(text: Any) -> str:
    return html.escape(str(text), quote=True)


def text_to_html(text: str) -> str:
    """Plain text to paragraphs (`study_app.web.assets.paragraphs`)."""
    return str(paragraphs(text))


def base_html(nonce: str, title: str) -> str:
    """Once per tab: the first boot of the channel (sends hello)."""
    return boot_html(nonce, title=title)


def header_html(title: str, done: int | None = None, total: int | None = None, label: str = "") -> str:
    frac = max(0.0, min(1.0, (done or 0) / total)) if total else 0.0
    return render(
        "header.html",
        title=title,
        done=int(done or 0),
        total=int(total or 0),
        label=label or (f"{done} of {total} done" if total else ""),
        percent=frac * 100,
    )


def page(
    nonce: str,
    ack: int,
    body: str,
    *,
    keys: Sequence[str] = (),
    url: str | None = None,
    page_id: str = "",
    dwell_ms: int = 0,
    go: tuple[str, float] | None = None,
) -> str:
    """The page layer: ``body`` plus a boot that tells the channel this page's task keys and
    enables its buttons (rendered disabled, ``data-dwell``) after ``dwell_ms``, then gives the
    page's main button (``data-primary``) the focus; ``go``: (URL, seconds) sends the browser on."""
    from markupsafe import Markup

    return render(
        "page.html", page_id=page_id, body=Markup(body), boot=Markup(boot_html(nonce, keys, ack, url=url, dwell_ms=dwell_ms, go=go))
    )


def closing_body(title: str, text: str, code: str | None = None, url: str | None = None, after_s: float = 5.0) -> str:
    """A last page: the text, a completion code to copy, and a link the browser follows by itself."""
    return render("closing.html", title=title, text=text, code=code, url=url, after_s=after_s)


def full_body(title: str, text: str, url: str | None = None, link: str = "") -> str:
    """The study is full: try again later; ``url``: where a crowdsourced participant may go
    instead of waiting (``link``: its words). No redirect: the participant chooses."""
    return render("full.html", title=title, text=text, url=url, link=link)


def consent_body(rid: str, title: str, text: str, agree: str, decline: str) -> str:
    return render("consent.html", rid=rid, title=title, text=text, agree=agree, decline=decline)


def decline_body(rid: str) -> str:
    return render("decline.html", rid=rid)


def probe_body() -> str:
    return render("probe.html", gif=GIF_1PX)


def screening_result_body(title: str, text: str, rid: str | None = None) -> str:
    return render("screening_result.html", title=title, text=text, rid=rid)


def _elapsed(seconds: float) -> str:
    s = max(0, int(seconds))
    return f"{s // 60}:{s % 60:02d}"


def message_body(title: str, text: str, *, busy: bool = False, estimate: str = "", fraction: float | None = None) -> str:
    """A page without buttons; ``busy``: with a spinner, an ``estimate`` ("about 8 s") and a
    measured ``fraction`` done, when there is one."""
    return render(
        "message.html",
        title=title,
        text=text,
        busy=busy,
        estimate=estimate,
        fraction=None if fraction is None else max(0.0, min(1.0, float(fraction))),
    )


def instructions_body(rid: str, title: str, text: str, button: str) -> str:
    return render("instructions.html", rid=rid, title=title, text=text, button=button)


def task_body(status: str, legend: dict[str, str], screen_src: str, banner: str | None = None, caption: str | None = None) -> str:
    return render("task.html", status=status, legend=list(legend.items()), screen_src=screen_src, banner=banner, caption=caption)


def form_body(
    rid: str,
    title: str,
    intro: str,
    items: Sequence[str],
    options: Sequence[str],
    values: Sequence[int | None],
    missing: Sequence[int],
    *,
    kind: str,
    anchors: tuple[str, str] | None = None,
    button: str = "Continue",
) -> str:
    """A form where every item needs an answer. ``kind``: "likert" (a row of radios per item,
    value = option index, equal columns) or "choice" (one item, options as a vertical list)."""
    if kind not in ("likert", "choice"):
        raise ValueError(f"unknown form kind {kind!r}")
    return render(
        "form.html",
        rid=rid,
        title=title,
        intro=intro,
        items=list(items),
        options=list(options),
        values=list(values),
        missing=list(missing),
        kind=kind,
        anchors=anchors,
        button=button,
    )


def confirm_body(rid: str, title: str, rows: Sequence[tuple[str, str]]) -> str:
    return render("confirm.html", rid=rid, title=title, rows=list(rows))


def pid_body(error: str = "") -> str:
    return render("pid.html", error=error)


def experimenter_body(
    statuses,
    training,
    params,
    *,
    download: bool,
    message: str = "",
    alert: str = "",
    capacity: tuple[str, bool] = ("", False),
    summary: dict | None = None,
    report: bool = False,
    belief: dict | None = None,
    watched: str | None = None,
    show_start: bool = True,
    now: float | None = None,
) -> str:
    """The experimenter's page (``templates/experimenter.html``): live participant list with
    commands, retraining, parameters; ``alert``: something that stopped the study (shown
    first, in red); ``capacity``: (how many play of the limit and any overload, whether to
    warn: full or overloaded). A finished participant's controls are disabled; an aborted one's offer
    "Resume session" (un-abort); Start only with ``show_start`` (``--require-start``).
    Elapsed times tick in the browser."""
    import time as _time

    now = _time.time() if now is None else now
    rows = []
    for st in statuses:
        if st.started is None:
            elapsed, since = None, None
        elif st.ended is not None:
            elapsed, since = _elapsed(st.ended - st.started), None
        else:
            elapsed, since = _elapsed(now - st.started), st.started
        rows.append(
            {
                "s": st,
                "done": st.state == "finished",
                "elapsed": elapsed,
                "since": since,
                "connection": st.connection + (" (paused)" if st.paused else ""),
                "lag": "" if st.lag_steps is None else f"{st.lag_steps:g}",
                "behind": "" if st.frames_behind is None else str(st.frames_behind),
                "fps": "" if st.browser_fps is None else str(st.browser_fps),
            }
        )
    kl_last = kl_top = kl_points = ""
    if belief and belief.get("png_b64") is not None:
        kl = [k for k in belief["kl"] if k is not None]
        top = max(kl + [1e-9])
        n = len(belief["kl"])
        kl_points = " ".join(
            f"{4 + 292 * i / max(1, n - 1):.1f},{56 - 52 * (k if k is not None else top) / top:.1f}" for i, k in enumerate(belief["kl"])
        )
        kl_last, kl_top = _fmt(belief["kl"][-1]), _fmt(top)
    since = getattr(training, "since", None)
    return render(
        "experimenter.html",
        rows=rows,
        now=now,
        show_start=show_start,
        message=message,
        alert=alert,
        capacity=capacity[0],
        capacity_warn=capacity[1],
        watched=watched,
        belief=belief,
        kl_last=kl_last,
        kl_top=kl_top,
        kl_points=kl_points,
        summary=summary,
        training=training,
        training_elapsed=_elapsed(now - since) if since is not None else "",
        params=params,
        param_names=sorted({k for p in params for k in p.params}) if params else [],
        download=download,
        report=report,
        fmt=_fmt,
    )


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
