"""Runs one `pip install` and shows its progress as short lines, so a first build never looks hung.

Usage: python scripts/pip_progress.py LOG -- PIP-ARGUMENTS...

pip runs verbosely (so that the build backend's CMake and Ninja output reaches us); every line
goes to LOG, and only the lines that tell where the install is stand on the terminal: the
packages being collected or installed, CMake's configure steps and Ninja's "[N/M]" compile lines.
If pip fails, the last lines of LOG follow, with the path of the whole log.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

# What the terminal shows of pip's verbose output.
SHOWN = re.compile(
    r"^(Collecting |Installing collected packages|Successfully installed|Successfully built"
    r"|\s*\[\d+/\d+\] |\s*-- (Configuring done|Generating done|Build files)|\s*\*\*\* "
    r"|ERROR|error:|.*: error: )"
)
TAIL_LINES = 80


def main(argv: list[str]) -> int:
    if len(argv) < 3 or argv[1] != "--":
        print(__doc__, file=sys.stderr)
        return 2
    log_path = Path(argv[0])
    log_path.parent.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "pip", "install", "-v", *argv[2:]]
    tail: list[str] = []
    with log_path.open("w") as log, subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1
    ) as pip:
        assert pip.stdout is not None
        for line in pip.stdout:
            log.write(line)
            tail.append(line)
            del tail[:-TAIL_LINES]
            if SHOWN.match(line):
                print("   " + line.strip()[:160], flush=True)
    if pip.returncode != 0:
        print(f"pip install failed (exit {pip.returncode}); its last lines:", file=sys.stderr)
        sys.stderr.writelines(tail)
        print(f"the whole log: {log_path}", file=sys.stderr)
    return pip.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
