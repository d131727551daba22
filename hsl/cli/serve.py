"""`hsl serve` (the learning server) and `hsl token create|list|revoke` (its API tokens)."""

from __future__ import annotations

import datetime
import os
import socket
import sys

from ..errors import UsageError

DEFAULT_DB = "hsl-server.db"


def add_parser(sub) -> None:
    p = sub.add_parser("serve",
                       description="Store demonstrations, train skills in the background and "
                       "serve learned policies. Needs the server extra: pip install "
                       "'hsl[server]'. Create tokens first with 'hsl token create'.")
    p.add_argument("--db", metavar="PATH", default=DEFAULT_DB,
                   help=f"SQLite database (created if missing; default {DEFAULT_DB})")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default "
                   "127.0.0.1; put a TLS proxy in front before listening elsewhere)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765)")
    p.add_argument("--max-upload", type=float, default=16.0, metavar="MB",
                   help="largest request body, e.g. one demonstration (default 16 MB)")
    p.add_argument("--train-workers", type=int, default=1, metavar="N",
                   help="training runs at once, each a process (default 1; 0 disables "
                   "training)")
    p.add_argument("--log-level", default="info",
                   choices=["critical", "error", "warning", "info", "debug"])
    p.set_defaults(func=run_serve)

    t = sub.add_parser("token",
                       description="Manage API tokens in a server database directly (whoever "
                       "can write the database file is the administrator).")
    tsub = t.add_subparsers(dest="token_command", metavar="ACTION")
    c = tsub.add_parser("create", help="a new token, printed once")
    c.add_argument("--db", metavar="PATH", default=DEFAULT_DB)
    c.add_argument("--project", required=True, help="the project it is bound to (created "
                   "if new)")
    c.add_argument("--scope", choices=["read", "write"], default="read",
                   help="read: status and policies; write: also register and upload "
                   "(default read)")
    c.add_argument("--label", default="", help="a note on what it is for")
    c.set_defaults(func=run_token)
    ls = tsub.add_parser("list", help="every token (never the secret itself)")
    ls.add_argument("--db", metavar="PATH", default=DEFAULT_DB)
    ls.set_defaults(func=run_token)
    r = tsub.add_parser("revoke", help="revoke a token by its id")
    r.add_argument("id", type=int)
    r.add_argument("--db", metavar="PATH", default=DEFAULT_DB)
    r.set_defaults(func=run_token)
    t.set_defaults(func=lambda args: (t.print_help(), 2)[1])


def _need_server_extra():
    try:
        import fastapi  # noqa: F401
        import uvicorn  # noqa: F401
    except ModuleNotFoundError as e:
        raise UsageError(f"hsl serve needs {e.name}: pip install 'hsl[server]'") from None


def run_serve(args) -> int:
    _need_server_extra()
    if not 0 < args.port < 65536:
        raise UsageError(f"--port must be between 1 and 65535, got {args.port}")
    if args.max_upload <= 0:
        raise UsageError("--max-upload must be positive")
    if args.train_workers < 0:
        raise UsageError("--train-workers must be 0 or more")
    _check_address(args.host, args.port)
    from ..server import Limits, db, serve
    db.init(args.db)
    print(f"hsl serve: database {os.path.abspath(args.db)}; listening on "
          f"http://{args.host}:{args.port}", flush=True)
    serve(args.db, args.host, args.port, Limits(max_body=int(args.max_upload * 1024 * 1024)),
          args.train_workers, args.log_level)
    return 0


def _check_address(host: str, port: int) -> None:
    """Fail with a clear message (not uvicorn's log and exit) when we cannot listen there."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
        with socket.socket(infos[0][0], socket.SOCK_STREAM) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as uvicorn does
            s.bind(infos[0][4])
    except OSError as e:
        raise UsageError(f"cannot listen on {host}:{port}: {e.strerror or e}") from None


def run_token(args) -> int:
    from ..server import auth, db
    db.init(args.db)
    con = db.connect(args.db)
    try:
        if args.token_command == "create":
            token, tid = auth.create(con, args.project, args.scope, args.label)
            print(token)
            print(f"token {tid}: {args.scope} access to project {args.project}. It is shown "
                  "only now; the server keeps only its hash.", file=sys.stderr)
        elif args.token_command == "list":
            print(f"{'id':>4}  {'project':<20} {'scope':<6} {'created':<20} {'state':<8} label")
            for t in auth.listing(con):
                when = datetime.datetime.fromtimestamp(t.created).strftime("%Y-%m-%d %H:%M:%S")
                state = "revoked" if t.revoked else "active"
                print(f"{t.id:>4}  {t.project:<20} {t.scope:<6} {when:<20} {state:<8} {t.label}")
        else:
            auth.revoke(con, args.id)
            print(f"token {args.id} revoked")
    finally:
        con.close()
    return 0
