"""Atomic file writes for the figure commands: a uniquely named temporary in the target's
folder, renamed over the target when complete, removed on any failure (so an interrupted run,
or two at once, leave neither a truncated file nor a temporary)."""

from __future__ import annotations

import os
import secrets
from typing import Callable


def write_atomic(path: str, write: Callable[[str], None]) -> str:
    """Calls ``write(tmp)`` to fill a temporary next to `path`, then renames it to `path`."""
    folder, name = os.path.split(os.path.abspath(path))
    # Created exclusively under a random name (so two runs never share one), with the mode a
    # plain `open` would give (mkstemp's 0600 would carry over to the figure).
    tmp = os.path.join(folder, f".{name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path
