"""Running the ``usvs`` command-line program."""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

SOURCE_ROOT = Path(__file__).resolve().parents[2]
#: A path argument: a string or a path object.
StrPath = str | os.PathLike[str]


#: Where the program lies relative to SOURCE_ROOT: ``build/usvs`` of a source tree, and
#: ``PREFIX/bin/usvs`` of an installed one, whose Python tools are in ``PREFIX/share/usvs/python``.
CANDIDATES = (Path("build") / "usvs", Path("..") / ".." / "bin" / "usvs")


def binary() -> Path:
    """Path of the usvs program: ``$USVS_BIN``, else the source tree's ``build/usvs``, else the
    installed tree's ``bin/usvs``."""
    if "USVS_BIN" in os.environ:
        path = Path(os.environ["USVS_BIN"])
        if not path.is_file():
            raise FileNotFoundError(f"usvs binary not found at {path} ($USVS_BIN)")
        return path
    for candidate in CANDIDATES:
        path = (SOURCE_ROOT / candidate).resolve()
        if path.is_file():
            return path
    tried = ", ".join(str(SOURCE_ROOT / c) for c in CANDIDATES)
    raise FileNotFoundError(f"usvs binary not found at {tried}: build it with scripts/build.sh or set USVS_BIN")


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
