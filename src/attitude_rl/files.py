"""Writing files so that a reader (or a resumed run) never sees half of one."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path


def write_atomic(path: str | Path, data: bytes) -> Path:
    """``data`` into ``path``: written to a temporary file beside it, flushed to disk, renamed onto ``path``
    (a kill at any instant leaves the old file or the new one, and at worst a stray ``.*.tmp``; a write
    that fails removes its temporary)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:  # a failed write (disk full, Ctrl-C) leaves the old file and no temporary
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: str | Path, text: str) -> Path:
    """:func:`write_atomic` of ``text`` as UTF-8."""
    return write_atomic(path, text.encode("utf-8"))


def write_csv_atomic(path: str | Path, rows: list[dict], fieldnames: list[str] | None = None) -> Path:
    """A CSV of ``rows`` (header: ``fieldnames``, else the first row's keys), written atomically; the bytes of
    ``csv.DictWriter`` on a file opened with ``newline=""``."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fieldnames if fieldnames is not None else list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    return write_text_atomic(path, buf.getvalue())


def savefig_atomic(fig, path: str | Path, **kwargs) -> Path:
    """``fig.savefig`` into memory, then :func:`write_atomic` (a kill mid-write leaves no half figure)."""
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lstrip(".") or "png", **kwargs)
    return write_atomic(path, buf.getvalue())
