"""`hsl lsp`: the language server for editors, speaking LSP on stdin/stdout."""

from __future__ import annotations

from ..errors import UsageError


def add_parser(sub) -> None:
    p = sub.add_parser("lsp",
                       description="Run the hsl language server on stdin/stdout for an editor: "
                       "diagnostics as you type, hover, go to definition, references, outline, "
                       "completion, formatting and quick fixes. Needs the lsp extra: pip "
                       "install 'hsl[lsp]'.")
    p.add_argument("--stdio", action="store_true",
                   help="talk over stdin/stdout (the default and only transport; accepted "
                   "because editors' clients often pass it)")
    p.add_argument("--robot", metavar="DIR", help="use the robot in DIR instead of the bundled one")
    p.set_defaults(func=run)


def run(args) -> int:
    try:
        from ..lsp.server import serve
    except ModuleNotFoundError as e:
        if (e.name or "").split(".")[0] not in ("pygls", "lsprotocol"):
            raise
        raise UsageError("hsl lsp needs the lsp extra: pip install 'hsl[lsp]'") from None
    serve(args.robot)
    return 0
