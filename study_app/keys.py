"""Keyboard (and every other browser -> server signal) over one hidden viser text input.

Why this module exists
----------------------
viser 1.1.1 gives hotkeys that fire on key *down* only, with the browser's auto-repeat
unfiltered, and no key-up event (``../shared/notes/viser-findings.md``). Real-time domains
need held keys (press starts, release stops, auto-repeat ignored, everything released when
the window loses focus), and the study pages need answers back from plain HTML forms. So we
build a small channel of our own, from two things viser does render:

1. ``gui.add_html`` sets its content with ``dangerouslySetInnerHTML``: ``<script>`` never
   runs, but inline event handlers do. A hidden 1x1 ``<img onload=...>`` in our HTML runs
   :data:`BOOT_JS` once per page, which installs capture-phase ``keydown``/``keyup``/
   ``blur``/``visibilitychange`` listeners on ``window`` (capture on ``window`` runs before
   viser's camera listeners on ``document``; we stop propagation of task keys there, so they
   move nothing else on the page).
2. ``gui.add_text`` renders a React-controlled ``<input>``. The JS writes into it with the
   native value setter and dispatches an ``input`` event, React's ``onChange`` sends a
   ``GuiUpdateMessage`` and viser calls our ``on_update`` on the server.

viser throttles those updates (one message per 50 ms, *the latest value wins*, and the
throttle is shared by every input of the panel). So the input never carries one event: it
carries the JSON list of every event the server has not acknowledged yet, each with a
sequence number. Coalescing then loses nothing, and callbacks that viser runs concurrently
and out of order on its thread pool are harmless: the server keeps, under a lock, only events
with a sequence number above the last one it processed. The server acknowledges through the
next page or frame it sends (``ack``), and the browser prunes its outbox. The input's value
starts with ``ase-chan:<nonce>:`` so the JS finds it without relying on viser's DOM classes;
a new connection (viser reconnects the same page on its own) gets a new nonce and a fresh
sequence.

Each key event carries the id of the frame on screen when it happened; the participant
turns that into the lag in steps of every action (see ``study_app.participant``).

This reaches below viser's public API (its DOM and React internals), so viser is pinned in
``pyproject.toml`` and ``tests/browser`` exercises every path in Debian Chromium.
"""

from __future__ import annotations

import html
import json
import secrets
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

PREFIX = "ase-chan:"

# A 1x1 transparent GIF: the carrier of inline handlers (its onload runs our JS).
GIF_1PX = "data:image/gif;base64,R0lGODlhAQABAIAAAAAAAP///yH5BAEAAAAALAAAAAABAAEAAAIBRAA7"

# viser's camera moves with these (event.code); we swallow them while a task view is up.
CAMERA_CODES = ("KeyW", "KeyA", "KeyS", "KeyD", "KeyQ", "KeyE",
                "ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", "Space")

# Frames shown at least this many times their size are drawn with `image-rendering: pixelated`
# (crisp blocks); below it a pixelated non-integer scale makes uneven pixels and jagged text,
# so the browser's smooth scaling is used.
PIXELATED_FROM = 1.75

_KEY_ALIASES = {" ": "space", "spacebar": "space", "up": "arrowup", "down": "arrowdown",
                "left": "arrowleft", "right": "arrowright", "esc": "escape", "return": "enter"}


def normalize_key(name: str) -> str:
    """The channel's name for a key: ``KeyboardEvent.key`` lower-cased, space as "space".

    Domains may write "W", "w", "ArrowLeft", "left" or " "; all map to what the browser sends.
    """
    if name == " ":
        return "space"
    k = name.strip().lower()
    return _KEY_ALIASES.get(k, k)


# The browser side. Runs from an inline onload handler; idempotent (listeners installed once
# per page, the rest re-run with each page's config). `cfg`: n nonce, keys task keys to
# capture (lower-case), a ack (last seq the server processed), url optional replaceState,
# dwell ms before the page's buttons (rendered disabled) can be clicked.
BOOT_JS = r"""
(function(cfg){
var A=window.__ase;
if(!A){
  A=window.__ase={seq:0,out:[],held:{},f:-1,nf:0,ft:[],fl:[],cfg:{keys:[]},el:null,nonce:null,timer:null};
  var CAM=%(camera)s;
  var tk=function(e){var k=e.key;if(k===' '||k==='Spacebar')return 'space';return (k||'').toLowerCase();};
  var isForm=function(t){return !!t&&t!==A.el&&(t.tagName==='INPUT'||t.tagName==='TEXTAREA'||t.tagName==='SELECT'||t.isContentEditable);};
  A.find=function(){
    if(A.el&&document.contains(A.el))return A.el;
    A.el=null;var p='%(prefix)s'+A.nonce+':';var ins=document.getElementsByTagName('input');
    for(var i=0;i<ins.length;i++){if(ins[i].value.indexOf(p)===0){A.el=ins[i];A.el.tabIndex=-1;A.el.setAttribute('aria-hidden','true');break;}}
    return A.el;
  };
  A.flush=function(){
    var el=A.find();
    if(!el){if(!A.timer)A.timer=setTimeout(function(){A.timer=null;A.flush();},100);return;}
    var set=Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set;
    set.call(el,'%(prefix)s'+A.nonce+':'+JSON.stringify(A.out));
    el.dispatchEvent(new Event('input',{bubbles:true}));
  };
  A.send=function(ev){
    if(ev.e==='hb')A.out=A.out.filter(function(o){return o.e!=='hb';});
    ev.s=++A.seq;ev.t=Math.round(performance.now());A.out.push(ev);
    if(A.out.length>256)A.out.splice(0,A.out.length-256);
    A.flush();
  };
  A.ack=function(a){if(a>0)A.out=A.out.filter(function(o){return o.s>a;});};
  var IGNORE=['shift','control','alt','meta','tab','capslock','escape','f5','f11','f12'];
  A.wrongKey=function(){  /* a key that is not a task key: point at the legend instead of doing nothing */
    var L=document.getElementById('ase-legend');if(!L)return;
    L.classList.add('ase-flash');clearTimeout(A.wk);A.wk=setTimeout(function(){L.classList.remove('ase-flash');},1800);
  };
  A.ui=function(ev){ev.e='ui';A.send(ev);};
  A.releaseAll=function(why){
    for(var k in A.held){A.send({k:k,d:0,f:A.f});}
    A.held={};A.send({e:why});
  };
  A.frame=function(img,fid,ack,status,speech){
    if(speech&&fid>(A.said||0)){  /* a frame's caption to say aloud, once per frame */
      A.said=fid;A.spoken=A.spoken||[];A.spoken.push(speech);if(A.spoken.length>100)A.spoken.shift();
      try{var S=window.speechSynthesis;if(S){S.cancel();S.speak(new SpeechSynthesisUtterance(speech));}}catch(err){}
    }
    var now=performance.now();
    if(fid!==A.f){  /* a new frame; the same id again is a redraw (a banner, a reconnect): not counted */
      A.nf++;A.ft.push(now);if(A.ft.length>600)A.ft.shift();
      A.fl.push([fid,performance.timeOrigin+now]);if(A.fl.length>2000)A.fl.shift();
    }
    A.f=fid;
    var s=document.getElementById('ase-screen');if(s&&s.src!==img.src)s.src=img.src;
    A.nw=img.naturalWidth;A.nh=img.naturalHeight;A.fit();
    var st=document.getElementById('ase-status');if(st&&status!==null)st.textContent=status;
    A.ack(ack);
  };
  A.probe=function(img,i,ack){  /* a screening frame: answer it as soon as it is shown */
    A.np=(A.np||0)+1;A.send({e:'pong',i:i});
    var s=document.getElementById('ase-probe');if(s)s.src=img.src;A.ack(ack);
  };
  A.info=function(){
    var fine=!!(window.matchMedia&&matchMedia('(any-pointer: fine)').matches);
    var touch=(navigator.maxTouchPoints>0||'ontouchstart' in window)&&!fine;
    return {w:window.innerWidth,h:window.innerHeight,touch:touch,fine:fine};
  };
  window.addEventListener('resize',function(){
    clearTimeout(A.rs);A.rs=setTimeout(function(){if(A.nonce){var i=A.info();A.send({e:'size',w:i.w,h:i.h});}},150);
  });
  setInterval(function(){  /* the experimenter's elapsed times tick without a re-render */
    var t=document.querySelector('[data-ase-now]');if(!t)return;var n=t.getAttribute('data-ase-now');
    if(A.nowKey!==n){A.nowKey=n;A.nowAt=performance.now();}
    var now=parseFloat(n)+(performance.now()-A.nowAt)/1000,els=document.querySelectorAll('[data-since]');
    for(var j=0;j<els.length;j++){var d=Math.max(0,now-parseFloat(els[j].getAttribute('data-since')));
      var m=Math.floor(d/60),sec=Math.floor(d%%60);els[j].textContent=m+':'+(sec<10?'0':'')+sec;}
  },1000);
  A.fit=function(){
    var s=document.getElementById('ase-screen');if(!s||!A.nw)return;
    var k=Math.min(s.clientWidth/A.nw,s.clientHeight/A.nh);
    s.style.imageRendering=k>=%(pixelated_from)s?'pixelated':'auto';
  };
  window.addEventListener('resize',function(){A.fit();});
  A.fps=function(){var now=performance.now(),n=0;for(var i=A.ft.length-1;i>=0&&now-A.ft[i]<1000;i--)n++;return n;};
  A.submitForm=function(rid,n){
    var v=[];for(var i=0;i<n;i++){var c=document.querySelector('input[name="ase-q'+i+'"]:checked');v.push(c?parseInt(c.value,10):null);}
    A.ui({r:rid,a:'submit',v:v});
  };
  window.addEventListener('keydown',function(e){
    if(isForm(e.target)||e.ctrlKey||e.metaKey||e.altKey)return;
    var k=tk(e),task=A.cfg.keys.indexOf(k)>=0;
    if(task||(A.cfg.keys.length>0&&CAM.indexOf(e.code)>=0)){e.preventDefault();e.stopImmediatePropagation();}
    if(!task&&A.cfg.keys.length>0&&!e.repeat&&IGNORE.indexOf(k)<0)A.wrongKey();
    if(!task||e.repeat||A.held[k])return;
    A.held[k]=1;A.send({k:k,d:1,f:A.f});
  },true);
  window.addEventListener('keyup',function(e){
    var k=tk(e);
    if(A.held[k]){delete A.held[k];A.send({k:k,d:0,f:A.f});}
    if(A.cfg.keys.indexOf(k)>=0){e.preventDefault();e.stopImmediatePropagation();}
  },true);
  window.addEventListener('blur',function(){A.releaseAll('blur');});
  window.addEventListener('focus',function(){A.send({e:'focus'});});
  document.addEventListener('visibilitychange',function(){if(document.hidden)A.releaseAll('hidden');else A.send({e:'visible'});});
  window.addEventListener('pagehide',function(){A.releaseAll('hidden');});
  setInterval(function(){if(A.nonce)A.send({e:'hb',f:A.f,fps:A.fps()});},1000);
}
if(A.nonce!==cfg.n){
  A.nonce=cfg.n;A.seq=0;A.out=[];A.el=null;A.held={};A.f=-1;
  var inf=A.info();
  A.send({e:'hello',q:location.search,vis:!document.hidden,foc:document.hasFocus(),w:inf.w,h:inf.h,touch:inf.touch,fine:inf.fine});
}
clearTimeout(A.goT);
if(cfg.go){A.goT=setTimeout(function(){window.location.href=cfg.go;},cfg.goMs||0);}
A.cfg=cfg;A.ack(cfg.a||0);
setTimeout(function(){var b=document.querySelectorAll('button[data-dwell]');for(var i=0;i<b.length;i++)b[i].disabled=false;},cfg.dwell||0);
if(cfg.url){history.replaceState(null,'',cfg.url);}
if(cfg.title){document.title=cfg.title;}
})(%(cfg)s);
"""


def boot_html(nonce: str, keys: list[str] | tuple[str, ...] = (), ack: int = 0, *,
              url: str | None = None, title: str | None = None, dwell_ms: int = 0,
              go: tuple[str, float] | None = None) -> str:
    """Hidden ``<img>`` whose onload (re)boots the channel with this page's config. ``go``:
    (URL, seconds) to send the browser on (an http(s) URL from the protocol)."""
    cfg: dict[str, Any] = {"n": nonce, "keys": [normalize_key(k) for k in keys], "a": int(ack),
                           "dwell": int(dwell_ms)}
    if go and go[0]:
        if not go[0].startswith(("http://", "https://")):
            raise ValueError(f"a redirect must be an http(s) URL, got {go[0]!r}")
        cfg["go"], cfg["goMs"] = go[0], int(max(0.0, float(go[1])) * 1000)
    if url:
        cfg["url"] = url
    if title:
        cfg["title"] = title
    js = BOOT_JS % {"camera": json.dumps(list(CAMERA_CODES)), "prefix": PREFIX, "cfg": json.dumps(cfg),
                    "pixelated_from": PIXELATED_FROM}
    return f'<img src="{GIF_1PX}" alt="" style="display:none" onload="{html.escape(js, quote=True)}">'


def frame_html(data_url: str, frame_id: int, ack: int, status: str | None, speech: str | None = None) -> str:
    """Hidden ``<img>`` carrying one frame; its onload swaps it onto ``#ase-screen`` (no flicker)
    and, with ``speech``, says it with the browser's speech synthesis (once per frame id;
    ``window.__ase.spoken`` keeps what was said)."""
    call = f"window.__ase&&__ase.frame(this,{int(frame_id)},{int(ack)},{json.dumps(status)},{json.dumps(speech)})"
    return f'<img src="{data_url}" alt="" style="display:none" onload="{html.escape(call, quote=True)}">'


def probe_html(data_url: str, probe_id: int, ack: int) -> str:
    """Hidden ``<img>`` carrying one screening frame; its onload answers it (``pong``)."""
    call = f"window.__ase&&__ase.probe(this,{int(probe_id)},{int(ack)})"
    return f'<img src="{data_url}" alt="" style="display:none" onload="{html.escape(call, quote=True)}">'


@dataclass(frozen=True)
class KeyEvent:
    """A key went down or up in the browser.

    ``frame``: id of the frame on screen when it happened (-1: none yet). ``browser_ms``: the
    page's ``performance.now()``; ``received``: server ``time.monotonic()``.
    """

    key: str
    down: bool
    frame: int
    browser_ms: float
    received: float


@dataclass(frozen=True)
class BrowserEvent:
    """Anything else: hello, blur, focus, hidden, visible, hb (heartbeat), ui (a click)."""

    kind: str
    data: dict
    received: float


Event = KeyEvent | BrowserEvent


class Channel:
    """The server end of one tab's channel: a hidden text input, decoded into events in order.

    ``handler(events)`` is called with the new events of each update, in sequence order, while
    this channel's lock is held (so one tab's events are never handled concurrently).
    """

    def __init__(self, gui, handler: Callable[[list[Event]], None]):
        self.nonce = secrets.token_hex(8)
        self.last_seq = 0
        self._lock = threading.Lock()
        self._handler = handler
        self._handle = gui.add_text("ase", initial_value=f"{PREFIX}{self.nonce}:[]")
        self._handle.on_update(lambda ev: self.feed(ev.target.value))

    def feed(self, value: str) -> list[Event]:
        """Decode one value of the input and hand the new events on (also used by unit tests)."""
        now = time.monotonic()
        events = parse_value(value, self.nonce)
        with self._lock:
            fresh = [e for e in events if e["s"] > self.last_seq]
            if not fresh:
                return []
            self.last_seq = fresh[-1]["s"]
            decoded = [decode_event(e, now) for e in fresh]
            self._handler(decoded)
            return decoded


def parse_value(value: str, nonce: str) -> list[dict]:
    """Events of an input value, sorted by sequence number; [] for anything malformed."""
    head = f"{PREFIX}{nonce}:"
    if not isinstance(value, str) or not value.startswith(head):
        return []
    try:
        raw = json.loads(value[len(head):])
    except ValueError:
        return []
    if not isinstance(raw, list):
        return []
    out = [e for e in raw if isinstance(e, dict) and isinstance(e.get("s"), int)]
    out.sort(key=lambda e: e["s"])
    return out


def decode_event(e: dict, received: float) -> Event:
    if "k" in e:
        return KeyEvent(key=str(e["k"]), down=bool(e.get("d")), frame=_int(e.get("f"), -1),
                        browser_ms=float(e.get("t") or 0.0), received=received)
    data = {k: v for k, v in e.items() if k not in ("e", "s")}
    return BrowserEvent(kind=str(e.get("e", "")), data=data, received=received)


def _int(v, default: int) -> int:
    try:
        return int(v)
    except (TypeError, ValueError):
        return default


@dataclass
class HeldKeys:
    """Which task keys are down, in the order they went down.

    Down on a key already down (auto-repeat that slipped through) changes nothing; up on a
    key not down changes nothing; ``release_all`` is for blur, hidden tab and disconnect.
    """

    _down: dict[str, int] = field(default_factory=dict)  # key -> frame id when pressed
    _order: list[str] = field(default_factory=list)

    def press(self, key: str, frame: int) -> bool:
        if key in self._down:
            return False
        self._down[key] = frame
        self._order.append(key)
        return True

    def release(self, key: str) -> bool:
        if key not in self._down:
            return False
        del self._down[key]
        self._order.remove(key)
        return True

    def release_all(self) -> bool:
        had = bool(self._down)
        self._down.clear()
        self._order.clear()
        return had

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(self._order)

    def action(self, keymap: dict[str, Any], idle: Any) -> Any:
        """The action of the held keys: a held "+"-combo (e.g. "w+a") beats single keys, the
        largest combo first; otherwise the most recently pressed mapped key; else ``idle``."""
        held = set(self._order)
        combos = [(k, k.split("+")) for k in keymap if "+" in k]
        combos = [(k, parts) for k, parts in combos if all(p in held for p in parts)]
        if combos:
            return keymap[max(combos, key=lambda c: len(c[1]))[0]]
        for k in reversed(self._order):
            if k in keymap:
                return keymap[k]
        return idle


def keymap_of(controls) -> dict[str, Any]:
    """``Controls.keys`` with names normalised the way the browser sends them."""
    return {"+".join(normalize_key(p) for p in k.split("+")) if k != "+" else "+": v
            for k, v in controls.keys.items()}


def capture_keys(keymap: dict[str, Any]) -> list[str]:
    """Single keys the browser must capture for this keymap (combos contribute their parts)."""
    out: list[str] = []
    for k in keymap:
        for p in (k.split("+") if len(k) > 1 else [k]):
            if p and p not in out:
                out.append(p)
    return out
