"""Writing files so that a reader (or a resumed run) never sees half of one."""

from __future__ import annotations

import csv
import io
import os
import stat
from pathlib import Path


class NotARegularFile(ValueError):
    """An output path that exists and is not a regular file (a device, a FIFO, a socket): renaming a new file
    onto it would replace it (as root, ``/dev/null`` became an 82 kB file), so it is refused and left as it is."""


def special_file_kind(path: str | Path) -> str | None:
    """What ``path`` is if it exists and is neither a regular file nor a folder (following links), else None."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    for test, name in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def refuse_special(path: str | Path) -> None:
    """Raise :class:`NotARegularFile` if ``path`` exists and is not a regular file (or a folder)."""
    if (kind := special_file_kind(path)) is not None:
        raise NotARegularFile(f"{path}: is {kind}, not a regular file; left as it is (give a file path)")


def write_atomic(path: str | Path, data: bytes) -> Path:
    """``data`` into ``path``: written to a temporary file beside it, flushed to disk, renamed onto ``path``
    (a kill at any instant leaves the old file or the new one, and at worst a stray ``.*.tmp``; a write
    that fails removes its temporary). A ``path`` that is a device, FIFO or socket is refused
    (:class:`NotARegularFile`), never replaced; a failed write names the file."""
    path = Path(path)
    refuse_special(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:  # a failed write (disk full) leaves the old file and no temporary, and names the file
        tmp.unlink(missing_ok=True)
        raise OSError(exc.errno, f"{path}: cannot write ({exc.strerror or exc})") from None
    except BaseException:  # Ctrl-C, SIGTERM: the same, re-raised as it came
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
