#!/usr/bin/env python3
"""Volume files and tracked sweeps, timed (issue 17's speed targets), printed and written to
bench/VOLUMES.md: reading a 100 MB volume (uncompressed .mhd, compressed .mha) with
`usvs slice` (process start, config, read, one slice), and reconstructing the real liver
sweep of ../shared/data/real (140 frames, written as a PLUS sequence here) at 0.5 and 0.8 mm
with `usvs reconstruct`; wall time and peak memory (max RSS, /usr/bin/time) of each.

    PYTHONPATH=python .venv/bin/python bench/bench_volumes.py --usvs build/usvs
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import SimpleITK as sitk

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python_tests"))

from conftest import LIVER  # noqa: E402
from usvs_tools.imf_sweep import read_sweep, write_plus_sequence  # noqa: E402


def timed(argv: list[str]) -> tuple[float, float, str]:
    """Wall time [s], peak memory [MiB] and stdout of one command."""
    proc = subprocess.run(["/usr/bin/time", "-f", "%e %M", *argv], capture_output=True, text=True, check=True)
    wall, kib = proc.stderr.strip().splitlines()[-1].split()
    return float(wall), float(kib) / 1024.0, proc.stdout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--usvs", type=Path, default=ROOT / "build" / "usvs")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "VOLUMES.md")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    lines = ["# Volume files and tracked sweeps: speed", ""]
    lines.append(
        f"Written by `bench/bench_volumes.py` on {os.cpu_count()} cores, load average {load:.2f} before the run "
        "(wall times grow with the load of other jobs); peak memory is the process's maximum resident set."
    )
    lines += ["", "| what | wall [s] | peak memory [MiB] | target | met |", "| --- | --- | --- | --- | --- |"]
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        rng = np.random.default_rng(0)
        z, y, x = np.indices((400, 512, 512), dtype=np.int16)
        a = ((x // 8 + y // 8 + z // 8) % 64 * 3 + rng.integers(0, 60, size=x.shape)).astype(np.uint8)
        image = sitk.GetImageFromArray(a)
        image.SetSpacing((0.2, 0.2, 0.2))
        for name, compressed, limit in (("v.mhd", False, 1.0), ("v.mha", True, 3.0)):
            sitk.WriteImage(image, str(d / name), useCompression=compressed)
            slice_argv = [str(args.usvs), "slice", "--no-noise", "--set", "volume.source=file"]
            slice_argv += ["--set", f"volume.path={d / name}", "--pose", "0,0,0,0,0,0", "--out", str(d / "s.png")]
            wall, mib, _ = min(timed(slice_argv) for _ in range(3))
            kind = "compressed" if compressed else "uncompressed"
            lines.append(
                f"| read 100 MiB of 8-bit voxels, {kind} `{name}` (+ start, one slice) "
                f"| {wall:.2f} | {mib:.0f} | ≤ {limit:g} s | {'yes' if wall <= limit else 'no'} |"
            )
        if (LIVER / "liver_sweep.imf").is_file():
            frames, rMi = read_sweep(LIVER)
            write_plus_sequence(d / "liver.seq.mha", frames, rMi, ["OK"] * len(frames))
            for spacing in ("0.5", "0.8"):
                argv = [str(args.usvs), "reconstruct", str(d / "liver.seq.mha"), "--out", str(d / "liver.nrrd")]
                wall, mib, out = timed([*argv, "--spacing-mm", spacing])
                voxels = [int(v) for v in re.search(r"(\d+)×(\d+)×(\d+) voxels", out).groups()]  # type: ignore[union-attr]
                bound = 3 * (np.prod(voxels) + frames.nbytes) / 2**20
                met = mib <= bound and (spacing != "0.5" or wall <= 5.0)
                lines.append(
                    f"| reconstruct the liver sweep (140 frames, {frames.nbytes / 2**20:.0f} MiB) at {spacing} mm, "
                    f"{'×'.join(map(str, voxels))} voxels | {wall:.2f} | {mib:.0f} | "
                    f"{'≤ 5 s; ' if spacing == '0.5' else ''}memory ≤ 3 × (output + frames) = {bound:.0f} MiB "
                    f"| {'yes' if met else 'no'} |"
                )
    text = "\n".join(lines) + "\n"
    print(text)
    args.out.write_text(text)


if __name__ == "__main__":
    main()
