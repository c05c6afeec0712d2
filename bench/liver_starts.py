"""Random starts of config/liver_sweep.yaml (docs/liver.md's results table).

Runs the config from ``--count`` starts of each ``--seeds`` seed (uniform within ±3 mm and ±5° of
the desired pose, as python_tests/test_liver_servo.py draws them) and prints, per start, the
status, the iterations, the final feature errors and the NCC of the final B-scan against the
desired one over the taught contour's box, as a Markdown table. Needs ../shared/data/real.

    PYTHONPATH=python .venv/bin/python bench/liver_starts.py --out /tmp/liver [--set KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from usvs_tools import cli
from usvs_tools.imf_sweep import read_sweep, write_plus_sequence

sys.path.insert(0, str(cli.SOURCE_ROOT / "python_tests"))
import test_liver_servo as liver  # noqa: E402  (the test's starts, B-scans and NCC)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, required=True, help="scratch folder (sequence, cache, runs)")
    p.add_argument("--seeds", type=int, nargs="+", default=[2026, 7])
    p.add_argument("--count", type=int, default=10, help="starts per seed")
    p.add_argument("--set", action="append", default=[], help="config override for the runs")
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    sequence = args.out / "liver_sweep.seq.mha"
    if not sequence.exists():
        frames, rMi = read_sweep(liver.LIVER)
        write_plus_sequence(sequence, frames, rMi, ["OK"] * len(frames))
    sweep = ["--set", f"volume.path={sequence}", "--set", f"volume.cache_dir={args.out / 'cache'}"]
    overrides = [a for kv in args.set for a in ("--set", kv)]

    def usvs(*a: object) -> cli.UsvsResult:
        return cli.run_usvs(*[str(x) for x in a])

    desired = liver.desired_pose()
    desired_image = liver.bscan(usvs, sweep, desired, args.out / "desired.png")
    box = liver.taught_box(usvs, args.out / "desired.png", args.out / "taught")
    jobs = [(s, k, pose) for s in args.seeds for k, pose in enumerate(liver.random_starts(desired, args.count, s))]

    def run(job: tuple[int, int, liver.ProbePose]) -> str:
        seed, k, pose = job
        d = args.out / f"s{seed}_{k}"
        usvs(
            "run",
            liver.CONFIG,
            *sweep,
            *overrides,
            "--out",
            d,
            "--no-plots",
            "--set",
            f"probe.initial={pose.as_config()}",
        )
        s = json.loads((d / "summary.json").read_text())
        final = liver.bscan(usvs, sweep, liver.pose_of(s["final_pose"]), d / "final.png")
        e = s["final_error"]
        score = liver.ncc(final[box], desired_image[box])
        errors = [1e3 * e[0], 1e3 * e[1], np.degrees(e[2]), 1e6 * e[3], 1e3 * e[4]]
        cells = [str(seed), str(k), s["status"], str(s["iterations"]), *(f"{x:.3f}" for x in errors), f"{score:.3f}"]
        return "| " + " | ".join(cells) + " |"

    columns = ["seed", "start", "status", "iterations", "xg err (mm)", "yg err (mm)", "α err (°)"]
    columns += ["area err (mm²)", "l1 err (mm)", "NCC"]
    print("| " + " | ".join(columns) + " |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with ThreadPoolExecutor(max_workers=2) as pool:
        for row in pool.map(run, jobs):
            print(row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
