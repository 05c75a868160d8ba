"""Check every tracked text file for what documentation of the software as it is must not hold: references to the
rounds it was made in (``session N``, ``issue N``: a reader has no tracker; history goes in CHANGELOG.md) and
absolute filesystem paths of a build machine (``/home/...``, ``/work/...``, ``/tmp/...``, ``C:\\Users\\...``:
results and manifests name files relative to the repository or the package).

    .venv/bin/python scripts/check_text.py [ROOT]      # exit 1 and one line per finding

Run by ``make lint`` and by the test suite (tests/test_layout.py), so CI fails on a finding.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

NARRATION = re.compile(r"session[ -]?[0-9]+|issue [0-9]+", re.IGNORECASE)
MACHINE_PATH = re.compile(r"(?<![\w.~-])(/(?:home|Users|root|work|tmp|mnt|private|opt|scratch)/[\w.-]+"
                          r"|[A-Za-z]:\\(?:Users|Documents and Settings)\\)")
ALLOWED = {"CHANGELOG.md"}  # the one place for history
# files that must name such paths to test or document the check itself
PATH_EXEMPT = {"scripts/check_text.py", "tests/test_layout.py"}
MAX_BYTES = 2_000_000


def tracked_files(root: Path) -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=True).stdout
        return [root / p for p in out.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):  # not a checkout (an sdist): every file under the root
        return [p for p in root.rglob("*") if p.is_file() and ".venv" not in p.parts and ".git" not in p.parts]


def text_of(path: Path) -> str | None:
    try:
        data = path.read_bytes()[:MAX_BYTES]
    except OSError:
        return None
    if b"\0" in data:  # binary (figures, policy arrays)
        return None
    return data.decode("utf-8", errors="replace")


def findings(root: Path) -> list[str]:
    out = []
    for path in tracked_files(root):
        rel = path.relative_to(root).as_posix()
        text = text_of(path)
        if text is None:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if rel not in ALLOWED and (m := NARRATION.search(line)):
                out.append(f"{rel}:{n}: '{m.group(0)}': say what the software does and the measurement behind it "
                           "(history: CHANGELOG.md)")
            if rel not in PATH_EXEMPT and (m := MACHINE_PATH.search(line)):
                out.append(f"{rel}:{n}: '{m.group(0)}': an absolute path of a build machine (name files relative "
                           "to the repository or the package)")
    return out


def main() -> None:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[1])
    found = findings(root)
    for line in found:
        print(line)
    if found:
        print(f"{len(found)} finding(s)")
        raise SystemExit(1)


if __name__ == "__main__":
    main()
