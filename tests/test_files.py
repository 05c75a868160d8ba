"""Result files are written whole or not at all (``attitude_rl.files``)."""

from __future__ import annotations

import csv
import os

import pytest

from attitude_rl.files import savefig_atomic, write_atomic, write_csv_atomic


def test_csv_is_the_bytes_of_the_file_writer_and_leaves_no_temporary(tmp_path):
    rows = [{"controller": "pd", "rms_post_deg": 0.07, "note": "a,b"}, {"controller": "td3hd", "rms_post_deg": 1e-5,
                                                                       "note": 'say "hi"'}]
    ref = tmp_path / "ref.csv"
    with ref.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    got = write_csv_atomic(tmp_path / "sub" / "got.csv", rows)
    assert got.read_bytes() == ref.read_bytes()
    assert sorted(p.name for p in got.parent.iterdir()) == ["got.csv"]


def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    """The rename is the only step that touches the target: a write that dies before it (here: the disk is
    full) leaves the previous file as it was."""
    target = write_atomic(tmp_path / "metrics.csv", b"old,complete\n")

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space"):
        write_atomic(target, b"new,but cut")
    assert target.read_bytes() == b"old,complete\n"
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.csv"]  # and no temporary left behind


def test_figure_is_written_whole(tmp_path):
    from attitude_rl.analysis.plots import plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    path = savefig_atomic(fig, tmp_path / "f.png", dpi=50)
    plt.close(fig)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]
