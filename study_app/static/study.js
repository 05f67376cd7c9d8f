/* The study's browser side: the channel to the server, key capture, frames, forms.

   study_app/client.py puts this file in a <script> at the top of viser's index.html, so it
   runs once per page load, before viser's client. Our HTML (viser's gui.add_html, where
   <script> never runs) then calls it from inline onload handlers of hidden 1x1 images:
   __ase.boot(cfg) once per page the server draws, __ase.frame(...) per frame,
   __ase.probe(...) per screening frame. See study_app/keys.py for why the channel is built
   this way. __CONST__ is replaced by client.py: camera (viser's camera key codes), prefix
   (the channel input's value prefix), pixelated_from (unused, kept for older pages). */
(function (C) {
  if (window.__ase) return;
  var A = window.__ase = {seq: 0, out: [], held: {}, f: -1, nf: 0, ft: [], fl: [], cfg: {keys: []}, el: null,
                          nonce: null, timer: null};
  var CAM = C.camera;
  var IGNORE = ['shift', 'control', 'alt', 'meta', 'tab', 'capslock', 'escape', 'enter', 'f5', 'f11', 'f12'];
  var tk = function (e) { var k = e.key; if (k === ' ' || k === 'Spacebar') return 'space'; return (k || '').toLowerCase(); };
  var isForm = function (t) {
    return !!t && t !== A.el && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT' || t.isContentEditable);
  };

  /* -- the channel: a hidden viser text input carrying every unacknowledged event -- */
  A.find = function () {
    if (A.el && document.contains(A.el)) return A.el;
    A.el = null;
    var p = C.prefix + A.nonce + ':', ins = document.getElementsByTagName('input');
    for (var i = 0; i < ins.length; i++) {
      if (ins[i].value.indexOf(p) === 0) { A.el = ins[i]; A.el.tabIndex = -1; A.el.setAttribute('aria-hidden', 'true'); break; }
    }
    return A.el;
  };
  A.flush = function () {
    var el = A.find();
    if (!el) { if (!A.timer) A.timer = setTimeout(function () { A.timer = null; A.flush(); }, 100); return; }
    var set = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
    set.call(el, C.prefix + A.nonce + ':' + JSON.stringify(A.out));
    el.dispatchEvent(new Event('input', {bubbles: true}));
  };
  A.send = function (ev) {
    if (ev.e === 'hb') A.out = A.out.filter(function (o) { return o.e !== 'hb'; });
    ev.s = ++A.seq; ev.t = Math.round(performance.now()); A.out.push(ev);
    if (A.out.length > 256) A.out.splice(0, A.out.length - 256);
    A.flush();
  };
  A.ack = function (a) { if (a > 0) A.out = A.out.filter(function (o) { return o.s > a; }); };
  A.ui = function (ev) { ev.e = 'ui'; A.send(ev); };
  A.releaseAll = function (why) {
    for (var k in A.held) { A.send({k: k, d: 0, f: A.f}); }
    A.held = {}; A.send({e: why});
  };
  A.info = function () {
    var fine = !!(window.matchMedia && matchMedia('(any-pointer: fine)').matches);
    var touch = (navigator.maxTouchPoints > 0 || 'ontouchstart' in window) && !fine;
    return {w: window.innerWidth, h: window.innerHeight, touch: touch, fine: fine};
  };

  /* -- a key that is not a task key: point at the legend instead of doing nothing -- */
  A.wrongKey = function () {
    var L = document.getElementById('ase-legend'); if (!L) return;
    L.classList.add('ase-flash'); clearTimeout(A.wk);
    A.wk = setTimeout(function () { L.classList.remove('ase-flash'); }, 1800);
  };

  /* -- frames -- */
  A.frame = function (img, fid, ack, status, speech) {
    if (speech && fid > (A.said || 0)) {  /* a frame's caption, said aloud once per frame */
      A.said = fid; A.spoken = A.spoken || []; A.spoken.push(speech); if (A.spoken.length > 100) A.spoken.shift();
      var cap = document.getElementById('ase-caption'); if (cap) cap.textContent = speech;
      try { var S = window.speechSynthesis; if (S) { S.cancel(); S.speak(new SpeechSynthesisUtterance(speech)); } } catch (err) {}
    }
    var now = performance.now();
    if (fid !== A.f) {  /* a new frame; the same id again is a redraw (a banner, a reconnect): not counted */
      A.nf++; A.ft.push(now); if (A.ft.length > 600) A.ft.shift();
      A.fl.push([fid, performance.timeOrigin + now]); if (A.fl.length > 2000) A.fl.shift();
    }
    A.f = fid;
    var s = document.getElementById('ase-screen'); if (s && s.src !== img.src) s.src = img.src;
    A.nw = img.naturalWidth; A.nh = img.naturalHeight; A.fit();
    var st = document.getElementById('ase-status'); if (st && status !== null) st.textContent = status;
    A.ack(ack);
  };
  /* The frame's size on screen. Scaled up, it is drawn at a whole number of device pixels
     per frame pixel, nearest neighbour (every pixel and letter stays sharp: a smooth 1.53x
     blurs text); scaled down (a small window), smoothly. */
  A.fit = function () {
    var s = document.getElementById('ase-screen'), box = s && s.parentElement;
    if (!s || !A.nw || !box) return;
    var dpr = window.devicePixelRatio || 1, cs = getComputedStyle(box);
    var bw = box.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight), bh = box.clientHeight;
    var k = Math.min(bw / A.nw, bh / A.nh), dev = k * dpr;
    if (dev >= 1) { k = Math.floor(dev + 1e-6) / dpr; s.style.imageRendering = 'pixelated'; }
    else { s.style.imageRendering = 'auto'; }
    A.scale = k;
    s.style.width = Math.max(1, Math.floor(A.nw * k)) + 'px';
    s.style.height = Math.max(1, Math.floor(A.nh * k)) + 'px';
  };
  A.probe = function (img, i, ack) {  /* a screening frame: answer it as soon as it is shown */
    A.np = (A.np || 0) + 1; A.send({e: 'pong', i: i});
    var s = document.getElementById('ase-probe'); if (s) s.src = img.src; A.ack(ack);
  };
  A.fps = function () { var now = performance.now(), n = 0; for (var i = A.ft.length - 1; i >= 0 && now - A.ft[i] < 1000; i--) n++; return n; };

  /* -- forms -- */
  A.submitForm = function (rid, n) {
    var v = [];
    for (var i = 0; i < n; i++) {
      var c = document.querySelector('input[name="ase-q' + i + '"]:checked');
      v.push(c ? parseInt(c.value, 10) : null);
    }
    A.ui({r: rid, a: 'submit', v: v});
  };

  /* -- listeners, installed once per page load -- */
  window.addEventListener('resize', function () {
    A.fit();
    clearTimeout(A.rs);
    A.rs = setTimeout(function () { if (A.nonce) { var i = A.info(); A.send({e: 'size', w: i.w, h: i.h}); } }, 150);
  });
  setInterval(function () {  /* the experimenter's elapsed times tick without a re-render */
    var t = document.querySelector('[data-ase-now]'); if (!t) return;
    var n = t.getAttribute('data-ase-now');
    if (A.nowKey !== n) { A.nowKey = n; A.nowAt = performance.now(); }
    var now = parseFloat(n) + (performance.now() - A.nowAt) / 1000, els = document.querySelectorAll('[data-since]');
    for (var j = 0; j < els.length; j++) {
      var d = Math.max(0, now - parseFloat(els[j].getAttribute('data-since')));
      var m = Math.floor(d / 60), sec = Math.floor(d % 60);
      els[j].textContent = m + ':' + (sec < 10 ? '0' : '') + sec;
    }
  }, 1000);
  window.addEventListener('keydown', function (e) {
    if (isForm(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
    var k = tk(e), task = A.cfg.keys.indexOf(k) >= 0;
    if (task || (A.cfg.keys.length > 0 && CAM.indexOf(e.code) >= 0)) { e.preventDefault(); e.stopImmediatePropagation(); }
    if (!task && A.cfg.keys.length > 0 && !e.repeat && IGNORE.indexOf(k) < 0) A.wrongKey();
    if (!task || e.repeat || A.held[k]) return;
    A.held[k] = 1; A.send({k: k, d: 1, f: A.f});
  }, true);
  window.addEventListener('keyup', function (e) {
    var k = tk(e);
    if (A.held[k]) { delete A.held[k]; A.send({k: k, d: 0, f: A.f}); }
    if (A.cfg.keys.indexOf(k) >= 0) { e.preventDefault(); e.stopImmediatePropagation(); }
  }, true);
  window.addEventListener('blur', function () { if (A.nonce) A.releaseAll('blur'); });
  window.addEventListener('focus', function () { if (A.nonce) A.send({e: 'focus'}); });
  document.addEventListener('visibilitychange', function () {
    if (!A.nonce) return;
    if (document.hidden) A.releaseAll('hidden'); else A.send({e: 'visible'});
  });
  window.addEventListener('pagehide', function () { if (A.nonce) A.releaseAll('hidden'); });
  setInterval(function () { if (A.nonce) A.send({e: 'hb', f: A.f, fps: A.fps()}); }, 1000);

  /* -- a page the server drew: its config (cfg.n nonce, keys task keys, a ack, dwell ms
        before its buttons can be clicked, url for replaceState, title, go/goMs redirect) -- */
  A.boot = function (cfg) {
    if (A.nonce !== cfg.n) {  /* a new connection: a fresh sequence, then hello */
      A.nonce = cfg.n; A.seq = 0; A.out = []; A.el = null; A.held = {}; A.f = -1;
      var inf = A.info();
      /* nav: how this page was loaded (reload, back_forward, navigate), on its first hello
         only; a later hello of the same page (its connection came back) says same_page */
      var nv = (performance.getEntriesByType && performance.getEntriesByType('navigation')[0]) || {};
      var nav = A.helloed ? 'same_page' : (nv.type || 'navigate'); A.helloed = 1;
      A.send({e: 'hello', q: location.search, vis: !document.hidden, foc: document.hasFocus(),
              w: inf.w, h: inf.h, touch: inf.touch, fine: inf.fine, nav: nav});
    }
    clearTimeout(A.goT);
    if (cfg.go) { A.goT = setTimeout(function () { window.location.href = cfg.go; }, cfg.goMs || 0); }
    A.cfg = cfg; A.ack(cfg.a || 0);
    clearTimeout(A.dwT);
    A.dwT = setTimeout(function () {
      var b = document.querySelectorAll('button[data-dwell]');
      for (var i = 0; i < b.length; i++) b[i].disabled = false;
      /* the page's main button takes the keyboard focus, so Enter presses it */
      var p = document.querySelector('[data-primary]'), a = document.activeElement;
      if (p && !(a && a !== document.body && (a.tagName === 'INPUT' || a.tagName === 'BUTTON'))) p.focus();
    }, cfg.dwell || 0);
    if (cfg.url) { history.replaceState(null, '', cfg.url); }
    if (cfg.title) { document.title = cfg.title; }
    A.fit();
  };
})(__CONST__);
