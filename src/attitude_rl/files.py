"""Writing files so that a reader (or a resumed run) never sees half of one."""

from __future__ import annotations

import os
from pathlib import Path


def write_atomic(path: str | Path, data: bytes) -> Path:
    """``data`` into ``path``: written to a temporary file beside it, flushed to disk, renamed onto ``path``
    (a kill at any instant leaves the old file or the new one, and at worst a stray ``.*.tmp``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path
