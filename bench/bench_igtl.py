#!/usr/bin/env python3
"""The OpenIGTLink path's latency, printed (and a section of bench/RESULTS.md, bench/run_all.py): `usvs serve` (the
simulated scanner and robot, lock-step) and `usvs run --igtl` over loopback, each pinned to
a core of its own, against the same loop in process (`usvs bench`), at 256² and 1024² over the
same field of view (51.2 mm: 0.2 and 0.05 mm pixels).

- reply: from the frame in usvs's hands to its command issued (the measurement and the
  control; over OpenIGTLink, with the TRANSFORM and STRING sent), usvs's clock;
- round trip: from the IMAGE sent to the command for it received, serve's clock: the
  latency a scanner and robot see, the message coding and both TCP hops included.

The network path's cost is the round trip less the in-process reply. Frames are counted
from the servo's start; the loop is held from converging so that every size runs as many.

    PYTHONPATH=python .venv/bin/python bench/bench_igtl.py --usvs build/usvs
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from run_all import image_sets  # noqa: E402

CONFIG = ROOT / "config" / "egg_simulation.yaml"
TARGET_MS = 1.0  # what the network path may add at 256²


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def settings(width: int, frames: int, cache: Path) -> list[str]:
    """--set arguments: the image size over the default field, frames servo iterations held from converging."""
    sets = [
        *image_sets(None, width),
        f"servo.max_iterations={frames}",
        f"servo.convergence.hold_frames={frames + 1}",
        f"volume.cache_dir={cache}",
    ]
    return [a for s in sets for a in ("--set", s)]


def in_process(usvs: Path, width: int, frames: int, cache: Path) -> dict[str, Any]:
    """`usvs bench` on core 1: its reply and iteration figures [ms]."""
    cmd = ["taskset", "-c", "1", str(usvs), "bench", str(CONFIG), "--iterations", str(frames), "--skip-build"]
    r = subprocess.run(cmd + settings(width, frames, cache), capture_output=True, text=True, check=True)
    return dict(json.loads(r.stdout))


def over_igtl(usvs: Path, width: int, frames: int, cache: Path, out: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """serve on core 0, run --igtl on core 1: serve's round trips and the run's summary."""
    port = free_port()
    sets = settings(width, frames, cache)
    server = subprocess.Popen(
        ["taskset", "-c", "0", str(usvs), "serve", str(CONFIG), "--port", str(port), *sets],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert server.stderr is not None
    for line in server.stderr:
        if "serving on port" in line:
            break
    else:
        raise SystemExit(f"bench_igtl: usvs serve did not start (exit {server.wait()})")
    run = ["taskset", "-c", "1", str(usvs), "run", str(CONFIG), "--igtl", f"127.0.0.1:{port}"]
    subprocess.run(run + ["--out", str(out), "--no-plots", *sets], capture_output=True, text=True, timeout=600)
    stdout, _ = server.communicate(timeout=60)
    summary = json.loads((out / "summary.json").read_text())
    if summary["iterations"] < frames:
        raise SystemExit(f"bench_igtl: the run over OpenIGTLink stopped early: {summary['message']}")
    return json.loads(stdout.strip().splitlines()[-1]), summary


def measure(
    usvs: Path, frames: int, cache: Path, scratch: Path, repeat: int = 3, widths: tuple[int, ...] = (256, 1024)
) -> list[list[str]]:
    """One table row per image size of `widths` (the first 256): each figure the least over
    `repeat` rounds [ms] (another process sharing a core slows a run down, never speeds one up),
    formatted."""
    rows = []
    for width in widths:
        figures = []
        for k in range(repeat):
            local = in_process(usvs, width, frames, cache)
            timing, summary = over_igtl(usvs, width, frames, cache, scratch / f"run{width}_{k}")
            reply, round_trip = local["reply"], timing["round_trip_ms"]
            figures.append(
                [
                    local["stages"]["iteration"]["median_ms"],
                    reply["median_ms"],
                    reply["p99_ms"],
                    summary["reply_ms"]["median"],
                    summary["reply_ms"]["p99"],
                    round_trip["median"],
                    round_trip["p99"],
                ]
            )
        f = [min(column) for column in zip(*figures, strict=True)]
        rows.append(
            [
                f"{width}²",
                f"{f[0]:.3f}",
                f"{f[1]:.3f} / {f[2]:.3f}",
                f"{f[3]:.3f} / {f[4]:.3f}",
                f"{f[5]:.3f} / {f[6]:.3f}",
                f"{f[5] - f[1]:.3f} / {f[6] - f[2]:.3f}",
            ]
        )
    return rows


def section(rows: list[list[str]], frames: int, repeat: int) -> list[str]:
    """The Markdown section of bench/RESULTS.md (bench/run_all.py) from measure()'s rows."""
    added_256 = float(rows[0][5].split(" / ")[0])
    header = [
        "image",
        "in-process iteration, median ms",
        "in-process reply, median / p99 ms",
        "reply over OpenIGTLink, median / p99 ms",
        "round trip, median / p99 ms",
        "network path adds, median / p99 ms",
    ]
    return [
        "## OpenIGTLink latency",
        "",
        f"`bench/bench_igtl.py --frames {frames} --repeat {repeat}`, each figure the least of the rounds: `usvs serve` "
        "(lock-step) on core 0 and `usvs run --igtl` on core 1 over loopback, against `usvs bench` in process on core "
        "1; the egg's default config at each image size over "
        "the same 51.2 mm field. *Reply*: from the frame in usvs's hands to its command issued (over OpenIGTLink, the "
        "TRANSFORM and the STRING sent), usvs's clock. *Round trip*: from the IMAGE sent to the command for it "
        "received, serve's clock, coding, CRC and both TCP hops included. The network path adds the round trip less "
        "the in-process reply.",
        "",
        "| " + " | ".join(header) + " |",
        "| " + " | ".join("---" for _ in header) + " |",
        *("| " + " | ".join(r) + " |" for r in rows),
        "",
        f"Target: the network path adds ≤ {TARGET_MS:g} ms at 256² (median): {added_256:.3f} ms, "
        + ("met." if added_256 <= TARGET_MS else "not met."),
        "",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--usvs", type=Path, default=ROOT / "build" / "usvs")
    parser.add_argument("--frames", type=int, default=600, help="servo frames per run (default 600)")
    parser.add_argument("--repeat", type=int, default=3, help="rounds, each figure the least of them (default 3)")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} before the run", flush=True)
    with tempfile.TemporaryDirectory() as scratch:
        rows = measure(args.usvs, args.frames, Path(scratch) / "cache", Path(scratch), args.repeat)
    print("\n".join(section(rows, args.frames, args.repeat)))


if __name__ == "__main__":
    main()
