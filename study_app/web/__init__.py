"""The page layer over viser: what a browser loads and sends.

`client` (viser's client, served so a page connects only to its own server; `viser_events`
makes its message events safe to set from stepping threads), `keys` (the browser -> server
channel: key-down/up, blur, clicks), `pages` (every page's HTML from the Jinja2 templates
in ``study_app/templates``), `assets` (those templates and ``study_app/static``), `view`
(one tab's private view), `links` (who a tab is: signed links, crowdsourcing ids), `door`
(what every request and connection passes before viser), `gate` (the study's policy there: who
may open a websocket, the pages shown instead of viser's, security headers).
`inbound`: per-connection limits on what a client sends (size, rate, malformed messages).

Imports nothing of `study_app` outside this room.
"""
