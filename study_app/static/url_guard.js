/* Runs first in the page, before viser's client boots (study_app/client.py puts it at the
   top of <head>). viser's client obeys ?websocket=URL (it connects there instead of to
   this server) and ?playbackPath=URL (it fetches and plays a recording from there): a
   crafted link could run someone else's page on the study's address. So every query
   parameter but ours is removed from the address before anything reads it. */
(function () {
  var keep = __KEEP__;
  var q = new URLSearchParams(window.location.search), out = new URLSearchParams(), dropped = [];
  q.forEach(function (v, k) { if (keep.indexOf(k) >= 0) out.append(k, v); else dropped.push(k); });
  window.__aseDropped = dropped;
  if (dropped.length) {
    var s = out.toString();
    window.history.replaceState(null, "", window.location.pathname + (s ? "?" + s : "") + window.location.hash);
  }
})();
