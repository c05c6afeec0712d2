"""Running the ``usvs`` command-line program."""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

SOURCE_ROOT = Path(__file__).resolve().parents[2]
#: A path argument: a string or a path object.
StrPath = str | os.PathLike[str]


def binary() -> Path:
    """Path of the usvs program: ``$USVS_BIN``, else ``build/usvs`` of the source tree."""
    path = Path(os.environ.get("USVS_BIN", SOURCE_ROOT / "build" / "usvs"))
    if not path.is_file():
        raise FileNotFoundError(f"usvs binary not found at {path}: build it with scripts/build.sh or set USVS_BIN")
    return path


@dataclass
class UsvsResult:
    """Exit status and captured output of one usvs command."""

    returncode: int
    stdout: str
    stderr: str


def run_usvs(*args: StrPath, cwd: StrPath | None = None, timeout: float = 600.0) -> UsvsResult:
    """Runs ``usvs ARGS...`` and returns its status and output (never raises on a non-zero status)."""
    proc = subprocess.run(
        [str(binary()), *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
        check=False,
    )
    return UsvsResult(proc.returncode, proc.stdout, proc.stderr)
