"""Shared fixtures: the usvs binary, and one volume cache for the whole session so a
synthetic volume is built once."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from usvs_tools import cli

DEFAULT_CONFIG = cli.SOURCE_ROOT / "config" / "egg_simulation.yaml"

#: The tracked liver sweep of ../shared/data/real (read in place, never copied), its config, and the
#: frames a vessel is followed along with a circle [u, v, r px] inside it on the first (739 × 593 px of
#: 0.315 mm), where it is a dark lens between two bright walls (docs/liver.md).
LIVER = cli.SOURCE_ROOT.parent / "shared" / "data" / "real" / "liver_sweep_imfusion"
LIVER_CONFIG = cli.SOURCE_ROOT / "config" / "liver_sweep.yaml"
LIVER_FRAMES = (26, 35)
LIVER_SEED = (470, 314, 9)
#: Skips a test where the liver sweep is absent, saying so.
needs_liver = pytest.mark.skipif(
    not (LIVER / "liver_sweep.imf").is_file(), reason=f"no liver sweep at {LIVER} (../shared/data/real)"
)


def simulated(config: Path) -> bool:
    """Whether a shipped config servos in a synthetic volume (no volume.source, or synthetic)."""
    volume = yaml.safe_load(config.read_text()).get("volume") or {}
    return bool(volume.get("source", "synthetic") == "synthetic")


#: The shipped configs of simulated scenes by name; each must converge (config/liver_sweep.yaml
#: servos on real data and has its own test, test_liver_servo.py).
CONFIGS = {p.stem: p for p in sorted((cli.SOURCE_ROOT / "config").glob("*.yaml")) if simulated(p)}


@pytest.fixture(scope="session")
def cache_dir() -> Path:
    path = cli.SOURCE_ROOT / "build" / "test_volume_cache"  # shared with ctest (tests/CMakeLists.txt)
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="session")
def usvs(cache_dir: Path) -> Callable[..., cli.UsvsResult]:
    """Runs usvs with the session's volume cache appended to every command that takes a config."""

    def run(*args: object, cache: bool = True, **kwargs: Any) -> cli.UsvsResult:
        argv = [str(a) for a in args]
        if cache and argv and argv[0] in {"run", "slice", "features", "bench", "volume", "segment"}:
            argv += ["--set", f"volume.cache_dir={cache_dir}"]
        return cli.run_usvs(*argv, **kwargs)

    return run


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Prints the tables that tests fill with record_property("summary_row", {"table": TITLE, "row":
    {COLUMN: TEXT}}), one row per test (under pytest-xdist too: user properties travel with the reports)."""
    tables: dict[str, list[dict[str, str]]] = {}
    for status in ("passed", "failed"):
        for report in terminalreporter.stats.get(status, []):
            if getattr(report, "when", None) != "call":
                continue
            for name, value in getattr(report, "user_properties", []):
                if name == "summary_row":
                    tables.setdefault(value["table"], []).append(value["row"])
    for title, rows in tables.items():
        columns = list(rows[0])
        widths = [max(len(c), *(len(r.get(c, "")) for r in rows)) for c in columns]
        terminalreporter.write_sep("-", title)
        terminalreporter.write_line("  ".join(c.ljust(w) for c, w in zip(columns, widths, strict=True)))
        for row in sorted(rows, key=lambda r: r[columns[0]]):
            terminalreporter.write_line(
                "  ".join(row.get(c, "").ljust(w) for c, w in zip(columns, widths, strict=True))
            )
