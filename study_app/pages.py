"""HTML of every participant and experimenter page (rendered by viser's ``gui.add_html``).

The participant pages are Jinja2 templates in ``study_app/templates/`` (autoescaped), their
style is ``static/study.css`` and their behaviour ``static/study.js`` (both put into the
page's ``<head>`` by `study_app.client`). Our layers cover the whole window, so a
participant has nothing of viser's to fiddle with. Buttons talk to the server through
``window.__ase`` (see ``study_app.keys``). Every string from outside (protocol wording,
items, pids) is escaped.
"""

from __future__ import annotations

import html
import json
from typing import Any, Sequence

from study_app.assets import paragraphs, render
from study_app.keys import GIF_1PX, boot_html


def esc(text: Any) -> str:
    return html.escape(str(text), quote=True)


def text_to_html(text: str) -> str:
    """Plain text to paragraphs (`study_app.assets.paragraphs`)."""
    return str(paragraphs(text))


def base_html(nonce: str, title: str) -> str:
    """Once per tab: the first boot of the channel (sends hello)."""
    return boot_html(nonce, title=title)


def header_html(title: str, done: int | None = None, total: int | None = None, label: str = "") -> str:
    frac = max(0.0, min(1.0, (done or 0) / total)) if total else 0.0
    return render("header.html", title=title, done=int(done or 0), total=int(total or 0),
                  label=label or (f"{done} of {total} done" if total else ""), percent=frac * 100)


def page(nonce: str, ack: int, body: str, *, keys: Sequence[str] = (), url: str | None = None,
         page_id: str = "", dwell_ms: int = 0, go: tuple[str, float] | None = None) -> str:
    """The page layer: ``body`` plus a boot that tells the channel this page's task keys and
    enables its buttons (rendered disabled, ``data-dwell``) after ``dwell_ms``, then gives the
    page's main button (``data-primary``) the focus; ``go``: (URL, seconds) sends the browser on."""
    from markupsafe import Markup

    return render("page.html", page_id=page_id, body=Markup(body),
                  boot=Markup(boot_html(nonce, keys, ack, url=url, dwell_ms=dwell_ms, go=go)))


def closing_body(title: str, text: str, code: str | None = None, url: str | None = None, after_s: float = 5.0) -> str:
    """A last page: the text, a completion code to copy, and a link the browser follows by itself."""
    return render("closing.html", title=title, text=text, code=code, url=url, after_s=after_s)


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
    return render("message.html", title=title, text=text, busy=busy, estimate=estimate,
                  fraction=None if fraction is None else max(0.0, min(1.0, float(fraction))))


def instructions_body(rid: str, title: str, text: str, button: str) -> str:
    return render("instructions.html", rid=rid, title=title, text=text, button=button)


def task_body(status: str, legend: dict[str, str], screen_src: str, banner: str | None = None,
              caption: str | None = None) -> str:
    return render("task.html", status=status, legend=list(legend.items()), screen_src=screen_src, banner=banner,
                  caption=caption)


def form_body(rid: str, title: str, intro: str, items: Sequence[str], options: Sequence[str],
              values: Sequence[int | None], missing: Sequence[int], *, kind: str,
              anchors: tuple[str, str] | None = None, button: str = "Continue") -> str:
    """A form where every item needs an answer. ``kind``: "likert" (a row of radios per item,
    value = option index, equal columns) or "choice" (one item, options as a vertical list)."""
    if kind not in ("likert", "choice"):
        raise ValueError(f"unknown form kind {kind!r}")
    return render("form.html", rid=rid, title=title, intro=intro, items=list(items), options=list(options),
                  values=list(values), missing=list(missing), kind=kind, anchors=anchors, button=button)


def confirm_body(rid: str, title: str, rows: Sequence[tuple[str, str]]) -> str:
    return render("confirm.html", rid=rid, title=title, rows=list(rows))


def pid_body(error: str = "") -> str:
    return render("pid.html", error=error)


def experimenter_body(statuses, training, params, *, download: bool, message: str = "", alert: str = "",
                      summary: dict | None = None, report: bool = False, belief: dict | None = None,
                      watched: str | None = None, show_start: bool = True, now: float | None = None) -> str:
    """The experimenter's page: live participant list with commands, retraining, parameters;
    ``alert``: something that stopped the study (shown first, in red). A finished
    participant's controls are disabled; an aborted one's offer "Resume session" (un-abort);
    Start only with ``show_start`` (``--require-start``). Elapsed times tick in the browser."""
    import time as _time

    now = _time.time() if now is None else now
    rows = []
    for s in statuses:
        pid = s.pid
        done = s.state == "finished"

        def btn(cmd: str, label: str, cls: str = "secondary", confirm: str | None = None) -> str:
            call = "window.__ase&&__ase.ui(" + json.dumps({"r": "exp", "a": cmd, "pid": pid}) + ")"
            if confirm:
                call = f"if(confirm({json.dumps(confirm)})){{{call}}}"
            off = " disabled" if done and cmd != "watch" else ""
            return (f'<button class="ase-btn small {cls}" data-cmd="{esc(cmd)}" data-pid="{esc(pid)}" '
                    f'type="button"{off} onclick="{esc(call)}">{esc(label)}</button>')

        if s.state == "aborted":
            controls = btn("unabort", "Resume session", "secondary", f"Let participant {pid} continue where they stopped?")
        else:
            controls = (btn("start", "Start") + " " if show_start else "")
            controls += btn("resume", "Resume") if s.paused else btn("pause", "Pause")
            controls += " " + btn("abort", "Abort", "danger", f"Abort participant {pid}?")
        controls += " " + btn("watch", "Beliefs", "secondary")
        lag = "" if s.lag_steps is None else f"{s.lag_steps:g}"
        behind = "" if s.frames_behind is None else str(s.frames_behind)
        fps = "" if s.browser_fps is None else str(s.browser_fps)
        state = s.connection + (" (paused)" if s.paused else "")
        if s.started is None:
            elapsed = "<td></td>"
        elif s.ended is not None:
            elapsed = f'<td class="ase-elapsed">{_elapsed(s.ended - s.started)}</td>'
        else:
            elapsed = f'<td class="ase-elapsed" data-since="{s.started:.3f}">{_elapsed(now - s.started)}</td>'
        rows.append(
            f'<tr data-pid="{esc(pid)}"><td>{esc(pid)}</td><td>{controls}</td>{elapsed}<td>{esc(s.position)}</td>'
            f'<td>{esc(s.block)}</td><td>{esc(s.condition)}</td>'
            f'<td>{esc(s.episode)}</td><td>{esc(s.step)}</td><td>{esc(s.state)}</td><td>{esc(s.page)}</td>'
            f'<td class="ase-state-{esc(s.connection)}">{esc(state)}</td><td>{esc(lag)}</td>'
            f'<td>{esc(behind)}</td><td>{esc(fps)}</td><td>{esc(s.note)}</td></tr>')
    table = (f'<div class="ase-scroll"><table class="ase-grid" id="ase-participants" data-ase-now="{now:.3f}"><thead><tr>'
             '<th>pid</th><th></th><th>elapsed</th><th>position</th><th>block</th>'
             '<th>condition</th><th>episode</th><th>step</th><th>state</th><th>page</th><th>connection</th>'
             '<th>lag (steps)</th><th>frames behind</th><th>fps</th><th>note</th></tr></thead>'
             f'<tbody>{"".join(rows) or "<tr><td colspan=15>No participants yet.</td></tr>"}</tbody></table></div>')
    if training.fraction is None and training.since is not None:
        train = (f'<p id="ase-training">{esc(training.label or "Retraining the user model")}: running for '
                 f'{_elapsed(now - training.since)} (this domain reports no progress)</p>')
    elif training.fraction is None:
        train = f'<p id="ase-training">Not training. {esc(training.label)}</p>'
    else:
        train = (f'<div id="ase-training"><p>{esc(training.label or "Retraining the user model")}: '
                 f'{training.fraction * 100:.0f}%</p><div class="ase-head" style="position:static;border:0;padding:0;height:auto">'
                 f'<div class="bar" style="width:100%"><div style="width:{training.fraction * 100:.1f}%"></div></div></div></div>')
    if params:
        names = sorted({k for p in params for k in p.params})
        head = "".join(f"<th>{esc(n)}</th>" for n in names)
        body = "".join(
            f"<tr><td>{p.version}</td>" + "".join(f"<td>{esc(_fmt(p.params.get(n, '')))}</td>" for n in names)
            + f"<td>{esc(p.note)}</td></tr>" for p in params)
        hist = (f'<table class="ase-grid" id="ase-params"><thead><tr><th>version</th>{head}<th>note</th></tr></thead>'
                f'<tbody>{body}</tbody></table>')
    else:
        hist = '<p id="ase-params">No user-model versions yet.</p>'
    dl_call = "window.__ase&&__ase.ui({r:'exp',a:'download'})"
    dl = (f'<button class="ase-btn small" id="ase-download" type="button" onclick="{esc(dl_call)}">Download the data</button>'
          if download else '<span id="ase-download" style="color:#777">Download: not available yet (no store attached).</span>')
    if report:
        rep_call = "window.__ase&&__ase.ui({r:'exp',a:'report'})"
        dl += (f' <button class="ase-btn small" id="ase-report" type="button" onclick="{esc(rep_call)}">'
               'Download the analysis report</button>')
    msg = f'<p class="ase-err">{esc(message)}</p>' if message else ""
    view = ""
    if watched:
        stop = "window.__ase&&__ase.ui({r:'exp',a:'watch',pid:''})"
        head = (f'<h2>Belief view: {esc(watched)}</h2><button class="ase-btn small secondary" id="ase-unwatch" type="button" '
                f'onclick="{esc(stop)}">Stop watching</button>')
        if not belief:
            inner = "<p>Waiting for this participant's next step.</p>"
        elif belief.get("png_b64") is None:
            inner = f'<p id="ase-belief-note">{esc(belief.get("note", ""))}</p>'
        else:
            kl = [k for k in belief["kl"] if k is not None]
            top = max(kl + [1e-9])
            pts = " ".join(f"{4 + 292 * i / max(1, len(belief['kl']) - 1):.1f},{56 - 52 * (k if k is not None else top) / top:.1f}"
                           for i, k in enumerate(belief["kl"]))
            inner = (f'<p id="ase-belief-step">{esc(belief["condition"])}, step {belief["t"] + 1}: '
                     f'KL(assistant ‖ predicted participant) = {esc(_fmt(belief["kl"][-1]))}</p>'
                     f'<img id="ase-belief" alt="beliefs" src="data:image/png;base64,{belief["png_b64"]}" style="max-width:100%">'
                     f'<p>KL over the episode (max {esc(_fmt(top))}):</p><svg id="ase-kl" width="300" height="60" '
                     f'style="border:1px solid #ddd"><polyline fill="none" stroke="#1f77b4" stroke-width="2" points="{pts}"/></svg>')
        view = f'<div class="ase-card ase-wide" id="ase-belief-view">{head}{inner}</div>'
    results = ""
    if summary:
        conds = summary["conditions"]
        head = "".join(f"<th>{esc(c)}</th>" for c in conds)
        body = "".join(f"<tr><td>{esc(label)}</td>" + "".join(f"<td>{esc(_fmt(v.get(c, '')))}</td>" for c in conds) + "</tr>"
                       for label, v in summary["measures"].items())
        results = (f'<div class="ase-card ase-wide"><h2>Results so far</h2><p id="ase-done">{summary["done"]} of '
                   f'{summary["participants"]} participants done; {summary["episodes"]} episodes analysed.</p>'
                   f'<table class="ase-grid" id="ase-summary"><thead><tr><th>mean per participant</th>{head}</tr></thead>'
                   f'<tbody>{body}</tbody></table></div>')
    top = f'<div class="ase-card ase-wide"><p class="ase-err" id="ase-alert">{esc(alert)}</p></div>' if alert else ""
    return (f'{top}<div class="ase-card ase-wide"><h2>Participants</h2>{table}{msg}</div>'
            f'{view}{results}<div class="ase-card ase-wide"><h2>User model</h2>{train}<h3>Parameter history</h3>{hist}</div>'
            f'<div class="ase-card ase-wide"><h2>Data</h2>{dl}</div>')


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
