"""PyBullet, imported once without its build banner.

PyBullet's C module prints "pybullet build time: ..." when it is first imported, which would
land in every command's output and every job's log. The modules of this package import it from
here, with file descriptors 1 and 2 pointed at /dev/null meanwhile (C's stdio buffers flushed
into it before they are restored).
"""

from __future__ import annotations

import ctypes
import os
import sys


def _import_quietly():
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        import pybullet
        ctypes.CDLL(None).fflush(None)
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
    return pybullet


pybullet = _import_quietly()
