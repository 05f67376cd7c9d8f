"""Running a study for people: ``serve`` (the study server) and ``links`` (the signed links to
hand out)."""

from __future__ import annotations

import argparse
from typing import Annotated

from pydantic import AfterValidator, Field

from sessions.protocol import protocol_argument
from sessions.run.flags import arg_type
from study_app.cli.common import DEFAULT_DB, between, check, examples, participants, runnable_protocol

_port = arg_type(Annotated[int, Field(ge=0, le=65535)], "a port number 0-65535")
_per_address = arg_type(Annotated[int, Field(ge=1, le=10000)], "a whole number 1-10000")


def _is_base_url(text: str) -> bool:
    from urllib.parse import urlsplit

    parts = urlsplit(text)
    return (
        parts.scheme in ("http", "https")
        and bool(parts.netloc)
        and not parts.query
        and not parts.fragment
        and not any(c.isspace() for c in text)
    )


_base_url = arg_type(
    Annotated[str, check(_is_base_url), AfterValidator(lambda t: t if t.endswith("/") else t + "/")],
    "the study's address, http(s)://HOST[:PORT]/[PATH/] without ? or #",
)


def _cmd_serve(args: argparse.Namespace) -> int:
    from sessions.protocol import shipped_protocol
    from study_app.serving.app import StudyApp, serve_forever

    path = args.protocol or str(shipped_protocol("gridnav"))
    runnable_protocol(path)
    app = StudyApp(
        path,
        args.db,
        host=args.host,
        port=args.port,
        token=args.token,
        require_start=args.require_start,
        reconnect_grace_s=args.reconnect_grace,
        public_url=args.public_url,
        trust_proxy=args.trust_proxy,
        connections_per_address=args.connections_per_address,
        db_outage_limit_s=args.db_outage_limit,
        max_participants=args.max_participants,
    )
    serve_forever(app)  # raises when the database vanished, or stayed away past --db-outage-limit
    _leave_now()
    return 0


def _leave_now() -> None:
    """Everything is stored and the store closed: end the process at once. The interpreter's
    own teardown took 3 to 8 s more on a loaded machine (freeing torch, Box2D and the
    rest, joining threads still busy with a user-model fit or a callback stuck in a
    library), which is not part of a stop that must finish within seconds."""
    import os
    import sys

    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _cmd_links(args: argparse.Namespace) -> int:
    """One signed link per participant, from the study's key in the store (made on first use)."""
    from sessions.protocol import read_protocol_text
    from sessions.store import Store
    from study_app.web.links import LinkSigner

    protocol = runnable_protocol(args.protocol)
    if protocol.links != "signed":
        raise ValueError(
            f"{args.protocol}: links: {protocol.links} gives no links to hand out; signed links need 'links: signed' (the default)"
        )
    ids = list(protocol.participants or [])[: args.participants]
    if len(ids) < args.participants:
        if protocol.participants:
            raise ValueError(
                f"{args.protocol}: participants lists {len(protocol.participants)} ids; --participants {args.participants} asks for more"
            )
        width = max(2, len(str(args.participants)))
        ids = [f"P{i:0{width}d}" for i in range(1, args.participants + 1)]
    store = Store(args.db)
    try:
        study_id = store.ensure_study(protocol.name, protocol.domain, protocol.seed, read_protocol_text(args.protocol))
        signer = LinkSigner(store.link_key(study_id), protocol.name)
    except BaseException:
        store.close()
        store.discard()
        raise
    store.close()
    for pid in ids:
        print(f"{pid}\t{signer.url(args.base_url, pid)}")
    return 0


def add_serve(sub) -> None:
    serve = sub.add_parser(
        "serve",
        help="serve a study to browsers (default: the shipped gridnav study)",
        epilog=examples(
            "ase-study serve gridnav --db study.sqlite",
            "ase-study serve my-study/protocol.yaml --db study.sqlite --host 0.0.0.0 --public-url https://study.example.org/",
        ),
    )
    serve.add_argument(
        "protocol", nargs="?", type=protocol_argument, help="protocol file or a shipped protocol's name (default: the shipped gridnav)"
    )
    serve.add_argument("--db", default=DEFAULT_DB, help=f"SQLite store (default {DEFAULT_DB})")
    serve.add_argument("--port", type=_port, default=8080, help="port (default 8080; 0 picks a free one)")
    serve.add_argument("--host", default="127.0.0.1", help="interface (default 127.0.0.1; 0.0.0.0 for other machines)")
    serve.add_argument("--token", help="experimenter token (default: a random one, printed)")
    serve.add_argument("--require-start", action="store_true", help="participants wait until the experimenter starts them")
    serve.add_argument(
        "--reconnect-grace",
        type=between(float, 0, 86_400, "seconds"),
        default=60.0,
        help="seconds a closed tab may take to come back and continue the same step (default 60)",
    )
    serve.add_argument(
        "--db-outage-limit",
        type=between(float, 1, 86_400, "seconds"),
        default=120.0,
        help="seconds to wait for a database that went away (a PostgreSQL restart) before stopping (default 120)",
    )
    serve.add_argument(
        "--public-url",
        type=_base_url,
        default=None,
        help="the address participants use (e.g. https://study.example.org/ behind a TLS proxy), for the printed links "
        "and the websocket Origin check",
    )
    serve.add_argument(
        "--trust-proxy",
        action="store_true",
        help="the proxy in front is yours: its X-Forwarded-For names each client (for the cap of 8 websockets per "
        "address; without it every connection through a proxy counts as the proxy's)",
    )
    serve.add_argument(
        "--connections-per-address",
        type=_per_address,
        default=8,
        metavar="N",
        help="websockets one client address may hold at once (default 8; more for many participants behind one "
        "address, or to load-test from one machine)",
    )
    serve.add_argument(
        "--max-participants",
        type=participants,
        default=None,
        metavar="N",
        help="at most N participants play at once; more are asked to come back in a few minutes (nothing is stored "
        "about them, so their link works later), as they are while any real-time session steps below 90%% of its "
        "rate. Default: from the measured server CPU per step of the protocol's domain and this machine's cores, "
        "floor(cores x 1000 ms / (CPU ms per step x steps per second) x 0.7); turn-based tasks count 4 steps per "
        "second. The experimenter's page shows the limit",
    )
    serve.set_defaults(func=_cmd_serve)


def add_links(sub) -> None:
    links = sub.add_parser(
        "links",
        help="print one signed participant link per participant (protocols with links: signed)",
        epilog=examples("ase-study links gridnav --participants 12 --db study.sqlite --base-url https://study.example.org/"),
    )
    links.add_argument("protocol", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    links.add_argument("--participants", type=participants, default=12, help="links to print (default 12)")
    links.add_argument(
        "--db",
        default=DEFAULT_DB,
        help=f"SQLite store whose study key signs the links (default {DEFAULT_DB}); serve the study with the same --db",
    )
    links.add_argument(
        "--base-url",
        type=_base_url,
        default="http://localhost:8080/",
        help="the address participants open (default http://localhost:8080/)",
    )
    links.set_defaults(func=_cmd_links)


COMMANDS = {"serve": add_serve, "links": add_links}
