"""A contact sheet of the B-scans around a config's desired pose: how a structure's section
changes as the probe plane moves along its own normal (elevation) and tilts.

``python -m usvs_tools.slices_figure CONFIG --out FIG.png [--elevation-mm -6,-3,0,3,6]
[--tilt-deg 0] [--set KEY=VALUE ...]`` slices (``usvs slice --no-noise``) at ``probe.desired``
moved by each elevation offset [mm] along the probe's z and turned by each tilt [deg] about the
probe's x (rows: tilts, columns: elevations) and draws them, each titled by its offset. The
``--set`` overrides go to every ``usvs slice`` (e.g. ``volume.path=...``).

Exit status: 0 drawn; 1 a slice failed (its message on stderr); 2 bad arguments.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import yaml
from PIL import Image

from usvs_tools.cli import run_usvs
from usvs_tools.poses import ProbePose, perturbed, rotation_from_thetau


def offsets(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m usvs_tools.slices_figure",
        description="draw the B-scans at a config's probe.desired moved in elevation and tilted",
    )
    p.add_argument("config", type=Path)
    p.add_argument("--out", type=Path, required=True, help="the PNG to write")
    p.add_argument("--elevation-mm", type=offsets, default=[-6.0, -3.0, 0.0, 3.0, 6.0])
    p.add_argument("--tilt-deg", type=offsets, default=[0.0], help="about the probe's x axis")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="passed to usvs slice")
    return p


def moved(desired: ProbePose, elevation_mm: float, tilt_deg: float) -> ProbePose:
    """``desired`` moved by ``elevation_mm`` along its own z and turned by ``tilt_deg`` about its x."""
    z = rotation_from_thetau(np.radians(desired.rotation_deg))[:, 2]
    return perturbed(desired, elevation_mm * z, np.array([tilt_deg, 0.0, 0.0]))


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if not args.config.is_file():
        print(f"usvs_tools.slices_figure: {args.config}: no such config", file=sys.stderr)
        return 2
    d = yaml.safe_load(args.config.read_text())["probe"]["desired"]
    desired = ProbePose(tuple(d["position_mm"]), tuple(d["rotation_deg"]))
    overrides = [a for kv in args.set for a in ("--set", kv)]
    rows, cols = len(args.tilt_deg), len(args.elevation_mm)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.4 * rows), squeeze=False)
    with tempfile.TemporaryDirectory() as tmp:
        for i, tilt in enumerate(args.tilt_deg):
            for j, dz in enumerate(args.elevation_mm):
                png = Path(tmp) / f"s{i}_{j}.png"
                pose = moved(desired, dz, tilt)
                r = run_usvs("slice", args.config, *overrides, "--pose", pose.as_argument(), "--no-noise", "--out", png)
                if r.returncode != 0:
                    print(r.stderr, file=sys.stderr, end="")
                    return 1
                ax = axes[i][j]
                ax.imshow(np.asarray(Image.open(png)), cmap="gray", vmin=0, vmax=255)
                ax.set_title(f"z {dz:+.1f} mm, tilt {tilt:+.1f}°", fontsize=8)
                ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    plt.close(fig)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
