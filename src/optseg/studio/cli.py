"""``optseg studio`` (serve the page) and ``optseg studio export`` (the database as a demonstration log)."""
from __future__ import annotations

import argparse
import sys

from ..errors import InputError


def register(commands) -> None:
    p = commands.add_parser("studio", help="serve the browser studio where people demonstrate on a virtual tabletop")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765)")
    p.add_argument("--db", default="studio.sqlite", help="SQLite database (created if missing)")
    p.set_defaults(run=_serve)
    sub = p.add_subparsers(title="studio commands", metavar="COMMAND")
    e = sub.add_parser("export", help="write the studio's sessions as a demonstration log")
    e.add_argument("--db", default=argparse.SUPPRESS, help="SQLite database (default studio.sqlite)")
    e.add_argument("--out", required=True, help="log to write (.csv, .jsonl or .parquet)")
    e.add_argument("--kind", choices=("training", "test", "all"), default="training",
                   help="which sessions (default training)")
    e.set_defaults(run=_export)


def _serve(args) -> int:
    import socket

    import uvicorn

    from .app import LOOPBACK, create_app

    if not 0 < args.port < 65536:
        raise InputError(f"--port must lie in 1–65535, got {args.port}")
    try:
        with socket.create_server((args.host, args.port)):
            pass
    except OSError as err:
        raise InputError(f"cannot listen on {args.host}:{args.port} ({err.strerror or err})") from None
    hosts = LOOPBACK if args.host in LOOPBACK else ("*",)
    app = create_app(args.db, allowed_hosts=hosts)
    print(f"optseg studio: http://{args.host}:{args.port}/  (database {args.db})", file=sys.stderr, flush=True)
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning")
    return 0


def _export(args) -> int:
    from pathlib import Path

    from ..logs import log_format, write_log
    from .store import Store

    log_format(args.out)
    if not Path(args.db).is_file():
        raise InputError("no such database", args.db)
    store = Store(args.db)
    try:
        log = store.log(None if args.kind == "all" else args.kind)
    finally:
        store.close()
    write_log(log, args.out)
    print(f"optseg studio export: {len(log)} rows of {len(log.session_ids)} sessions -> {args.out}", file=sys.stderr)
    return 0
