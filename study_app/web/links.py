"""Who a tab is: participant links, crowdsourcing parameters, and the query a page may keep.

- **Signed links** (protocol ``links: signed``, the default): ``?pid=P07&k=SIG`` where SIG
  is HMAC-SHA256 over the study name and the pid with the study's key (kept in the store,
  `sessions.store.Store.link_key`), 128 bits, compared in constant time. Ids cannot be
  guessed into, and the link is the secret that a takeover of a live session needs.
  ``ase-study links PROTOCOL --participants N`` prints them.
- **Typed ids** (``links: typed``): the participant types the id (or opens ``?pid=``); the
  server gives the tab a random session secret (written into its URL as ``k``), and a
  second tab may take over the live session only with that secret.
- **Prolific** (``links: prolific``): ``PROLIFIC_PID`` is the participant id, ``STUDY_ID``
  and ``SESSION_ID`` are stored with it; ``SESSION_ID`` is the secret of a live session.
- **MTurk** (``links: mturk``): ``workerId`` is the id, ``assignmentId`` (the secret) and
  ``hitId`` are stored; a HIT preview (``ASSIGNMENT_ID_NOT_AVAILABLE``) is asked to accept first.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
from dataclasses import dataclass, field
from urllib.parse import parse_qs, quote, urlencode

PROLIFIC = ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID")
MTURK = ("workerId", "assignmentId", "hitId")
OURS = ("pid", "k", "token")
KEPT_PARAMS = OURS + PROLIFIC + MTURK
"""The only query parameters a page keeps: `study_app.web.client`'s guard removes every other
one before viser's client reads the URL (``websocket``, ``playbackPath``, ...)."""

MAX_QUERY = 4096  # characters of a query we look at; longer is refused with a message


class LinkSigner:
    """HMAC-SHA256 of (study, pid) with the study's key; ``sign`` gives the link's ``k``."""

    def __init__(self, key: bytes, study: str):
        if len(key) < 16:
            raise ValueError("a link key needs at least 16 bytes")
        self._key, self._study = bytes(key), study.encode("utf-8")

    def sign(self, pid: str) -> str:
        mac = hmac.new(self._key, b"ase-link\0" + self._study + b"\0" + pid.encode("utf-8"), hashlib.sha256).digest()
        return base64.urlsafe_b64encode(mac[:16]).decode("ascii").rstrip("=")

    def verify(self, pid: str, k: str | None) -> bool:
        if not isinstance(k, str) or not k:
            return False
        return hmac.compare_digest(self.sign(pid).encode("ascii"), k.encode("utf-8", "replace"))

    def url(self, base: str, pid: str) -> str:
        return f"{base}?pid={quote(pid, safe='')}&k={self.sign(pid)}"


@dataclass
class Arrival:
    """What a tab's query says about who it is. ``problem``: why it cannot take part ("" when
    it can); ``secret``: what a takeover of this pid's live session must match."""

    pid: str | None = None
    secret: str | None = None
    ids: dict = field(default_factory=dict)  # crowdsourcing ids, stored with the participant
    problem: str = ""
    ask_id: bool = False  # typed ids: show the form


def query_of(q: str) -> dict[str, str]:
    """First value of each parameter (``parse_qs``, blank values kept)."""
    return {k: v[0] for k, v in parse_qs(str(q).lstrip("?"), keep_blank_values=True).items() if v}


def arrival(query: dict[str, str], mode: str, signer: LinkSigner | None) -> Arrival:
    """Who the query names under the protocol's ``links`` mode (ids are checked elsewhere)."""
    if mode == "prolific":
        pid = query.get("PROLIFIC_PID")
        if not pid:
            return Arrival(problem="Please open this study from Prolific: the link has no Prolific ID.")
        ids = {k: query[k] for k in PROLIFIC if k in query}
        return Arrival(pid=pid, secret=query.get("SESSION_ID") or None, ids={"platform": "prolific", **ids})
    if mode == "mturk":
        if query.get("assignmentId") == "ASSIGNMENT_ID_NOT_AVAILABLE":
            return Arrival(problem="This is a preview. Please accept the HIT to start the study.")
        pid = query.get("workerId")
        if not pid or not query.get("assignmentId"):
            return Arrival(problem="Please open this study from Mechanical Turk: the link has no worker or assignment ID.")
        ids = {k: query[k] for k in MTURK if k in query}
        return Arrival(pid=pid, secret=query["assignmentId"], ids={"platform": "mturk", **ids})
    pid = query.get("pid")
    if mode == "signed":
        if pid is None:
            return Arrival(problem="Please open the personal link you were given (this address alone is not enough).")
        if signer is None or not signer.verify(pid, query.get("k")):
            return Arrival(problem="This link is not valid. Please check that you opened the whole link you were given.")
        return Arrival(pid=pid, secret=query.get("k"))
    if pid is None:
        return Arrival(ask_id=True)
    return Arrival(pid=pid, secret=query.get("k") or None)


def completion_url(template: str, pid: str, ids: dict) -> str:
    """A protocol's completion URL with its ``{placeholders}`` filled in, URL-encoded."""
    values = {k: quote(str(v), safe="") for k, v in {"pid": pid, **ids}.items() if k != "platform"}
    return template.format_map(_Missing(values))


class _Missing(dict):
    def __missing__(self, key):  # a placeholder the tab did not bring: empty
        return ""


def link_query(pid: str, k: str | None) -> str:
    return "?" + urlencode({"pid": pid, **({"k": k} if k else {})})
