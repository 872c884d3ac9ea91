"""Stopping a child process that serves requests over a pipe (the process collector, the
vectorised env's workers)."""

from __future__ import annotations

import contextlib
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess


def stop_child(process: BaseProcess, connection: Connection, timeout_s: float = 10.0) -> None:
    """Ask the child to close (the ("close", None) message), wait up to `timeout_s` [s] for it,
    then terminate it (SIGTERM) and, if that is not enough within another `timeout_s`, kill it
    (SIGKILL); it has exited when this returns. Closes our end of the pipe."""
    if process.is_alive():
        with contextlib.suppress(BrokenPipeError, OSError):
            connection.send(("close", None))
        process.join(timeout=timeout_s)
        for stop in (process.terminate, process.kill):
            if not process.is_alive():
                break
            stop()
            process.join(timeout=timeout_s)
    connection.close()
