"""`hsl serve`: the HIL-MT learning server (FastAPI over SQLite); needs the `server` extra."""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

from ..errors import UsageError
from .store import Limits

__all__ = ["Limits", "create_app", "serve"]


def create_app(*args, **kwargs):
    from .app import create_app as make
    return make(*args, **kwargs)


@contextmanager
def exclusive(db_path):
    """Hold ``DB.lock`` so that a second server cannot share (and corrupt the runs of) one
    database; the kernel releases it when the process dies, however it dies."""
    try:
        import fcntl
    except ImportError:  # not POSIX: nothing to lock with
        yield
        return
    path = Path(f"{db_path}.lock")
    with open(path, "a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise UsageError(f"{db_path}: another 'hsl serve' is using this database") from None
        yield


def serve(db_path, host: str = "127.0.0.1", port: int = 8765, limits: Limits | None = None,
          train_workers: int = 1, log_level: str = "info") -> None:
    """Run the server in the foreground until interrupted."""
    import uvicorn

    from .protocol import protocol
    limits = limits or Limits()
    with exclusive(db_path):
        app = create_app(db_path, limits, train=train_workers > 0,
                         train_workers=max(train_workers, 1))
        uvicorn.run(app, host=host, port=port, log_level=log_level, access_log=False,
                    limit_concurrency=512, timeout_keep_alive=15,
                    h11_max_incomplete_event_size=64 * 1024,
                    http=protocol(limits.header_timeout, limits.max_pending))
