/* Runs first in the page, before viser's client boots (study_app/web/client.py puts it at the
   top of <head>). viser's client obeys ?websocket=URL (it connects there instead of to
   this server) and ?playbackPath=URL (it fetches and plays a recording from there): a
   crafted link could run someone else's page on the study's address. So every query
   parameter but ours is removed from the address before anything reads it.

   Then the websocket carries who the tab is (study_app/web/gate.py refuses a handshake that
   names no one). viser's client opens ws://host/ with no query, from a worker: the page tells
   the worker its server ({type: "set_server", server: "ws://host"}). So every websocket URL to
   this page's own host, whether the page constructs the socket or hands the URL to a worker,
   gets the page's current (filtered) query at that moment. */
(function () {
  var keep = __KEEP__;
  var q = new URLSearchParams(window.location.search), out = new URLSearchParams(), dropped = [];
  q.forEach(function (v, k) { if (keep.indexOf(k) >= 0) out.append(k, v); else dropped.push(k); });
  window.__aseDropped = dropped;
  if (dropped.length) {
    var s = out.toString();
    window.history.replaceState(null, "", window.location.pathname + (s ? "?" + s : "") + window.location.hash);
  }

  var sameHostWs = function (url) {
    try {
      var u = new URL(String(url), window.location.href);
      return (u.protocol === "ws:" || u.protocol === "wss:") && u.host === window.location.host ? u : null;
    } catch (e) { return null; }  /* not a URL: let the browser say so */
  };
  var withIdentity = function (url) {
    var u = sameHostWs(url);
    if (!u) return url;
    u.search = window.location.search;
    return u.toString();
  };

  if (window.Worker) {  /* viser's worker is told the server's URL in a message */
    var post = window.Worker.prototype.postMessage;
    window.Worker.prototype.postMessage = function (m) {
      if (m && typeof m === "object" && !Array.isArray(m) && typeof m.server === "string" && sameHostWs(m.server)) {
        var copy = {};
        for (var k in m) if (Object.prototype.hasOwnProperty.call(m, k)) copy[k] = m[k];
        copy.server = withIdentity(m.server);
        arguments[0] = copy;
      }
      return post.apply(this, arguments);
    };
  }

  var Native = window.WebSocket;
  if (!Native) return;
  var Guarded = function WebSocket(url, protocols) {
    return arguments.length > 1 ? new Native(withIdentity(url), protocols) : new Native(withIdentity(url));
  };
  Guarded.prototype = Native.prototype;
  ["CONNECTING", "OPEN", "CLOSING", "CLOSED"].forEach(function (k) {
    Object.defineProperty(Guarded, k, {value: Native[k], enumerable: true});
  });
  window.WebSocket = Guarded;
})();
