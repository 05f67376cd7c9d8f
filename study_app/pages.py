"""HTML of every participant and experimenter page (rendered by viser's ``gui.add_html``).

All participant-facing layout is ours: fixed layers that cover the whole window (viser's 3D
canvas, panel, logo and toasts are hidden under them), so a participant has nothing of
viser's to fiddle with. ``*:has(.ase-layer)`` neutralises the transforms and stacking
contexts of viser's panel around our elements, which would otherwise trap ``position:
fixed`` inside the panel. Buttons talk to the server through ``window.__ase`` (see
``study_app.keys``). Every string from outside (protocol wording, items, pids) is escaped.
"""

from __future__ import annotations

import html
import json
from typing import Any, Sequence

from study_app.keys import boot_html

HEAD_PX = 52

CSS = f"""
*:has(.ase-layer){{transform:none!important;filter:none!important;contain:none!important;
  z-index:auto!important;isolation:auto!important;will-change:auto!important;}}
canvas{{display:none!important;}}
.mantine-Notifications-root{{display:none!important;}}
.ase-layer{{position:fixed;left:0;right:0;z-index:2147483000;box-sizing:border-box;
  font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:#1e2026;font-size:17px;line-height:1.45;}}
.ase-layer *{{box-sizing:border-box;}}
.ase-head{{top:0;height:{HEAD_PX}px;background:#fff;border-bottom:1px solid #dcdde2;display:flex;
  align-items:center;gap:18px;padding:0 22px;}}
.ase-head .title{{font-weight:600;white-space:nowrap;}}
.ase-head .prog{{flex:1;display:flex;align-items:center;gap:12px;justify-content:flex-end;}}
.ase-head .bar{{width:min(360px,40vw);height:10px;background:#e6e8ee;border-radius:5px;overflow:hidden;}}
.ase-head .bar>div{{height:100%;background:#2e8b57;}}
.ase-head .lbl{{font-size:14px;color:#555;white-space:nowrap;}}
.ase-page{{top:{HEAD_PX}px;bottom:0;background:#f4f4f1;overflow:auto;}}
.ase-task{{display:flex;flex-direction:column;height:100%;}}
.ase-statusbar{{text-align:center;padding:6px 12px;font-size:18px;font-weight:600;min-height:38px;}}
.ase-stage{{flex:1;min-height:0;position:relative;display:flex;align-items:center;justify-content:center;padding:0 12px;}}
#ase-screen{{width:100%;height:100%;object-fit:contain;image-rendering:pixelated;display:block;}}
.ase-banner{{position:absolute;left:50%;top:50%;transform:translate(-50%,-50%)!important;background:rgba(20,22,28,.82);
  color:#fff;padding:18px 30px;border-radius:12px;font-size:22px;font-weight:600;text-align:center;}}
.ase-legend{{display:flex;flex-wrap:wrap;gap:10px 26px;justify-content:center;padding:8px 12px 14px;font-size:16px;}}
.ase-legend span{{white-space:nowrap;}}
.ase-legend .ase-keyhint{{display:none;font-weight:600;color:#7a4b00;}}
.ase-legend.ase-flash{{background:#fff3c4;outline:2px solid #e0a800;border-radius:8px;}}
.ase-legend.ase-flash .ase-keyhint{{display:inline;}}
kbd{{display:inline-block;min-width:1.8em;padding:2px 7px;margin-right:6px;border:1px solid #aab;border-bottom-width:3px;
  border-radius:6px;background:#fff;font-family:ui-monospace,monospace;font-size:15px;text-align:center;}}
.ase-card{{max-width:820px;margin:36px auto;background:#fff;border-radius:12px;padding:28px 38px;
  box-shadow:0 1px 3px rgba(0,0,0,.12);}}
.ase-card h2{{margin:0 0 14px;font-size:24px;}}
.ase-card p{{margin:0 0 12px;}}
.ase-actions{{display:flex;gap:14px;justify-content:flex-end;margin-top:24px;}}
.ase-btn{{font-size:17px;padding:10px 30px;border-radius:8px;border:none;background:#2a64c8;color:#fff;cursor:pointer;}}
.ase-btn:hover{{background:#1f51a8;}}
.ase-btn:disabled{{opacity:.45;cursor:default;}}
.ase-btn.secondary{{background:#e3e6ec;color:#222;}}
.ase-btn.danger{{background:#c0392b;}}
.ase-btn.small{{font-size:14px;padding:4px 12px;}}
.ase-err{{color:#b3261e;font-weight:600;margin-top:14px;}}
table.ase-likert{{width:100%;border-collapse:collapse;margin-top:8px;}}
table.ase-likert th{{font-weight:500;font-size:14px;color:#555;padding:4px 2px;text-align:center;vertical-align:bottom;}}
table.ase-likert td{{padding:10px 4px;border-top:1px solid #eceef2;text-align:center;}}
table.ase-likert td.item{{text-align:left;padding-right:16px;width:46%;}}
table.ase-likert label{{display:block;cursor:pointer;padding:6px 0;}}
table.ase-likert input{{width:20px;height:20px;cursor:pointer;}}
tr.ase-missing td{{background:#fff1f0;}}
.ase-choices label{{display:flex;align-items:center;gap:12px;padding:12px 16px;margin:8px 0;border:1px solid #d5d8df;
  border-radius:8px;cursor:pointer;}}
.ase-choices label:hover{{background:#f1f4fa;}}
.ase-choices input{{width:20px;height:20px;}}
.ase-choices.ase-missing label{{border-color:#e57373;}}
.ase-summary td{{padding:4px 14px 4px 0;vertical-align:top;}}
.ase-summary td.v{{font-weight:600;}}
.ase-pid input{{font-size:20px;padding:8px 12px;width:100%;border:1px solid #aab;border-radius:8px;margin:10px 0;}}
table.ase-grid{{border-collapse:collapse;width:100%;font-size:15px;}}
table.ase-grid th,table.ase-grid td{{border-bottom:1px solid #e4e6ea;padding:6px 8px;text-align:left;white-space:nowrap;}}
.ase-state-connected{{color:#1e7d3c;font-weight:600;}}
.ase-state-disconnected{{color:#b3261e;font-weight:600;}}
.ase-state-hidden{{color:#b36b00;font-weight:600;}}
.ase-wide{{max-width:1240px;width:calc(100% - 40px);margin:22px auto;padding:22px 26px;}}
.ase-scroll{{overflow-x:auto;}}
.ase-code{{font-family:ui-monospace,monospace;font-size:26px;font-weight:700;letter-spacing:2px;background:#f1f4fa;
  padding:10px 16px;border-radius:8px;display:inline-block;user-select:all;}}
.ase-btn.small:disabled{{opacity:.35;}}
"""


def esc(text: Any) -> str:
    return html.escape(str(text), quote=True)


def text_to_html(text: str) -> str:
    """Plain text to paragraphs: blank lines split paragraphs, single newlines break lines."""
    paras = [p.strip() for p in str(text).replace("\r\n", "\n").split("\n\n")]
    return "".join(f"<p>{esc(p).replace(chr(10), '<br>')}</p>" for p in paras if p)


def _js_call(obj: dict) -> str:
    """An onclick attribute that sends ``obj`` as a ui event."""
    return f'onclick="{esc("window.__ase&&__ase.ui(" + json.dumps(obj) + ")")}"'


def base_html(nonce: str, title: str) -> str:
    """Once per tab: the stylesheet and the first boot of the channel (sends hello)."""
    return f"<style>{CSS}</style>" + boot_html(nonce, title=title)


def header_html(title: str, done: int | None = None, total: int | None = None, label: str = "") -> str:
    prog = ""
    if total:
        frac = max(0.0, min(1.0, (done or 0) / total))
        text = label or f"{done} of {total} done"
        prog = (f'<div class="prog"><span class="lbl" id="ase-progress-label">{esc(text)}</span>'
                f'<div class="bar" id="ase-progress" data-done="{int(done or 0)}" data-total="{int(total)}">'
                f'<div style="width:{frac * 100:.1f}%"></div></div></div>')
    return f'<div class="ase-layer ase-head"><span class="title">{esc(title)}</span>{prog}</div>'


def page(nonce: str, ack: int, body: str, *, keys: Sequence[str] = (), url: str | None = None,
         page_id: str = "", dwell_ms: int = 0, go: tuple[str, float] | None = None) -> str:
    """The page layer: ``body`` plus a boot that tells the channel this page's task keys and
    enables its buttons (rendered disabled, ``data-dwell``) after ``dwell_ms``; ``go``:
    (URL, seconds) sends the browser on."""
    return (f'<div class="ase-layer ase-page" data-ase-page="{esc(page_id)}">{body}'
            f'{boot_html(nonce, keys, ack, url=url, dwell_ms=dwell_ms, go=go)}</div>')


def closing_body(title: str, text: str, code: str | None = None, url: str | None = None, after_s: float = 5.0) -> str:
    """A last page: the text, a completion code to copy, and a link the browser follows by itself."""
    code_html = (f'<p>Your completion code:</p><p class="ase-code" id="ase-code">{esc(code)}</p>' if code else "")
    go = ""
    if url:
        when = "now" if after_s <= 0 else f"in {after_s:g} seconds"
        go = (f'<p id="ase-redirect">You will be taken back {esc(when)}. If nothing happens, '
              f'<a id="ase-redirect-link" href="{esc(url)}">continue here</a>.</p>')
    return f'<div class="ase-card"><h2>{esc(title)}</h2>{text_to_html(text)}{code_html}{go}</div>'


def consent_body(rid: str, title: str, text: str, agree: str, decline: str) -> str:
    return (f'<div class="ase-card ase-consent"><h2>{esc(title)}</h2>{text_to_html(text)}'
            f'<div class="ase-actions">'
            f'<button class="ase-btn secondary" id="ase-decline" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "decline"})}>{esc(decline)}</button>'
            f'<button class="ase-btn" id="ase-agree" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "agree"})}>{esc(agree)}</button></div></div>')


def decline_body(rid: str) -> str:
    return ('<div class="ase-card"><h2>Not taking part?</h2>'
            '<p>If you do not agree, the study ends here. Nothing about you is kept except that you declined.</p>'
            f'<div class="ase-actions"><button class="ase-btn secondary" id="ase-back" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "back"})}>Go back</button>'
            f'<button class="ase-btn" id="ase-confirm" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "confirm"})}>I do not take part</button></div></div>')


def probe_body() -> str:
    return ('<div class="ase-card"><h2>Checking your connection</h2>'
            '<p>This takes a few seconds. Please keep this window open and in front.</p>'
            '<img id="ase-probe" alt="" src="data:image/gif;base64,R0lGODlhAQABAIAAAAAAAP///yH5BAEAAAAALAAAAAABAAEAAAIBRAA7" '
            'style="width:240px;height:180px;display:block;margin:12px auto;background:#eee"></div>')


def screening_result_body(title: str, text: str, rid: str | None = None) -> str:
    button = (f'<div class="ase-actions"><button class="ase-btn" id="ase-continue" type="button" disabled data-dwell '
              f'{_js_call({"r": rid, "a": "continue"})}>Continue anyway</button></div>') if rid else ""
    return f'<div class="ase-card"><h2>{esc(title)}</h2>{text_to_html(text)}{button}</div>'


def _elapsed(seconds: float) -> str:
    s = max(0, int(seconds))
    return f"{s // 60}:{s % 60:02d}"


def message_body(title: str, text: str) -> str:
    return f'<div class="ase-card"><h2>{esc(title)}</h2>{text_to_html(text)}</div>'


def instructions_body(rid: str, title: str, text: str, button: str) -> str:
    return (f'<div class="ase-card"><h2>{esc(title)}</h2>{text_to_html(text)}'
            f'<div class="ase-actions"><button class="ase-btn" id="ase-continue" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "continue"})}>{esc(button)}</button></div></div>')


def task_body(status: str, legend: dict[str, str], screen_src: str, banner: str | None = None) -> str:
    keys = '<span class="ase-keyhint" id="ase-keyhint">That key does nothing here. Use:</span>'
    keys += "".join(f"<span><kbd>{esc(k)}</kbd>{esc(v)}</span>" for k, v in legend.items())
    ban = f'<div class="ase-banner" id="ase-banner">{esc(banner)}</div>' if banner else ""
    return (f'<div class="ase-task"><div class="ase-statusbar" id="ase-status">{esc(status)}</div>'
            f'<div class="ase-stage"><img id="ase-screen" alt="task" src="{screen_src}">{ban}</div>'
            f'<div class="ase-legend" id="ase-legend">{keys}</div></div>')


def form_body(rid: str, title: str, intro: str, items: Sequence[str], options: Sequence[str],
              values: Sequence[int | None], missing: Sequence[int], *, kind: str,
              anchors: tuple[str, str] | None = None, button: str = "Continue") -> str:
    """A form where every item needs an answer. ``kind``: "likert" (a row of radios per item,
    value = option index) or "choice" (one item, options as a vertical list)."""
    n = len(items)
    err = (f'<div class="ase-err" id="ase-error">Please answer every question: '
           f'{len(missing)} still without an answer (highlighted).</div>') if missing else ""
    if kind == "likert":
        head = "".join(f"<th>{esc(o)}</th>" for o in options)
        if anchors:
            cols = len(options)
            head = "".join(
                f"<th>{esc(o)}" + (f"<br><small>{esc(anchors[0])}</small>" if j == 0 else "")
                + (f"<br><small>{esc(anchors[1])}</small>" if j == cols - 1 else "") + "</th>"
                for j, o in enumerate(options))
        rows = []
        for i, item in enumerate(items):
            cells = "".join(
                f'<td><label><input type="radio" name="ase-q{i}" value="{j}" aria-label="{esc(o)}"'
                f'{" checked" if values[i] == j else ""}></label></td>' for j, o in enumerate(options))
            cls = ' class="ase-missing"' if i in missing else ""
            rows.append(f'<tr data-item="{i}"{cls}><td class="item">{esc(item)}</td>{cells}</tr>')
        inner = f'<table class="ase-likert"><thead><tr><th></th>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table>'
    elif kind == "choice":
        opts = "".join(
            f'<label><input type="radio" name="ase-q0" value="{j}"{" checked" if values[0] == j else ""}>'
            f'<span>{esc(o)}</span></label>' for j, o in enumerate(options))
        cls = " ase-missing" if 0 in missing else ""
        inner = f'<p><b>{esc(items[0])}</b></p><div class="ase-choices{cls}">{opts}</div>'
    else:
        raise ValueError(f"unknown form kind {kind!r}")
    submit = f'onclick="{esc(f"window.__ase&&__ase.submitForm({json.dumps(rid)},{n})")}"'
    return (f'<div class="ase-card ase-form"><h2>{esc(title)}</h2>{text_to_html(intro)}'
            f'<form onsubmit="return false">{inner}</form>{err}'
            f'<div class="ase-actions"><button class="ase-btn" id="ase-submit" type="button" disabled data-dwell {submit}>'
            f'{esc(button)}</button></div></div>')


def confirm_body(rid: str, title: str, rows: Sequence[tuple[str, str]]) -> str:
    table = "".join(f"<tr><td>{esc(q)}</td><td class='v'>{esc(a)}</td></tr>" for q, a in rows)
    return (f'<div class="ase-card ase-confirm"><h2>{esc(title)}</h2>'
            f'<p>Please check your answers. You cannot change them after you submit.</p>'
            f'<table class="ase-summary">{table}</table>'
            f'<div class="ase-actions">'
            f'<button class="ase-btn secondary" id="ase-back" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "back"})}>Go back</button>'
            f'<button class="ase-btn" id="ase-confirm" type="button" disabled data-dwell '
            f'{_js_call({"r": rid, "a": "confirm"})}>Submit</button>'
            f'</div></div>')


def pid_body(error: str = "") -> str:
    err = f'<div class="ase-err">{esc(error)}</div>' if error else ""
    send = "window.__ase&&__ase.ui({r:'pid',a:'pid',v:document.getElementById('ase-pid').value})"
    return (f'<div class="ase-card ase-pid"><h2>Welcome</h2>'
            f'<p>Please type the participant ID you were given.</p>'
            f'<input id="ase-pid" type="text" autocomplete="off" autofocus '
            f'onkeydown="{esc("if(event.key===" + chr(39) + "Enter" + chr(39) + "){" + send + "}")}">{err}'
            f'<div class="ase-actions"><button class="ase-btn" id="ase-pid-go" type="button" '
            f'onclick="{esc(send)}">Start</button></div></div>')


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
