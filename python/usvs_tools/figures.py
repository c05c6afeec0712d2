"""Figures of a ``usvs run`` in the spirit of the paper's Fig. 2(b)-(e).

``python -m usvs_tools.figures DIR`` reads DIR/log.csv, DIR/summary.json and the
B-scans DIR/figures/{initial,final}.png that ``usvs run`` drew (current contour green,
desired red) and writes into DIR/figures/:

- ``errors.png``: the five feature errors s - s* against time, in mm, deg and % of a*, and
  the sixth, the skew invariant, in thousandths when the run has it (servo.features: six);
- ``velocities.png``: the six velocity components sent to the probe, in mm/s and deg/s;
- ``run.png``: initial and final B-scans beside both plots, the page to read first.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from usvs_tools.logs import read_log, read_summary

# (column, label) of the five feature errors, drawn in mm, deg and % of a*.
ERRORS = [
    ("xg", "x_g (mm)"),
    ("yg", "y_g (mm)"),
    ("alpha", "α (deg)"),
    ("area", "a (% of a*)"),
    ("l1", "l_1 (mm)"),
]
#: The sixth feature's column and label, plotted when log.csv has it (servo.features: six).
SKEW = ("skew", "skew ς (×10⁻³)")
LINEAR = [("vx", "v_x"), ("vy", "v_y"), ("vz", "v_z")]
ANGULAR = [("wx", "ω_x"), ("wy", "ω_y"), ("wz", "ω_z")]


def error_columns(log: dict[str, np.ndarray]) -> list[tuple[str, str]]:
    """(column, label) of the features the log has: ERRORS, and SKEW with six features."""
    return ERRORS + ([SKEW] if SKEW[0] in log else [])


def feature_errors(log: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """s - s* per feature in the units of error_columns(), α wrapped into (-90°, 90°]."""
    e = {name: log[name] - log[name + "_d"] for name, _ in error_columns(log)}
    errors = {
        "xg": e["xg"] * 1e3,
        "yg": e["yg"] * 1e3,
        "alpha": np.degrees((e["alpha"] + np.pi / 2) % np.pi - np.pi / 2),
        "area": 100 * e["area"] / log["area_d"],
        "l1": e["l1"] * 1e3,
    }
    if SKEW[0] in e:
        errors[SKEW[0]] = e[SKEW[0]] * 1e3
    return errors


def plot_errors(ax: Axes, log: dict[str, np.ndarray]) -> None:
    errors = feature_errors(log)
    for name, label in error_columns(log):
        ax.plot(log["time_s"], errors[name], label=label)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("feature error s − s*")
    ax.set_title("feature errors")
    ax.legend(fontsize=8)


def plot_velocities(ax: Axes, log: dict[str, np.ndarray]) -> None:
    for name, label in LINEAR:
        ax.plot(log["time_s"], log[name] * 1e3, label=f"{label} (mm/s)")
    for name, label in ANGULAR:
        ax.plot(log["time_s"], np.degrees(log[name]), "--", label=f"{label} (deg/s)")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("probe velocity")
    ax.set_title("velocity sent to the probe (probe frame)")
    ax.legend(fontsize=8, ncol=2)


def show_bscan(ax: Axes, path: Path, title: str) -> None:
    if path.is_file():
        ax.imshow(mpimg.imread(path))
    ax.set_title(title)
    ax.set_axis_off()


def draw(run_dir: str | Path) -> list[Path]:
    """Draws the figures of the run in ``run_dir``; returns the files written."""
    run_dir = Path(run_dir)
    figures = run_dir / "figures"
    figures.mkdir(exist_ok=True)
    log = read_log(run_dir / "log.csv")
    summary = read_summary(run_dir / "summary.json")
    written = []

    for name, plot in [("errors.png", plot_errors), ("velocities.png", plot_velocities)]:
        fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
        plot(ax, log)
        fig.savefig(figures / name, dpi=110)
        plt.close(fig)
        written.append(figures / name)

    fig, axes = plt.subplots(2, 2, figsize=(11, 9), layout="constrained")
    show_bscan(axes[0, 0], figures / "initial.png", "initial B-scan (green: current, red: desired)")
    show_bscan(axes[0, 1], figures / "final.png", "final B-scan")
    plot_errors(axes[1, 0], log)
    plot_velocities(axes[1, 1], log)
    dice = summary.get("dice_final_vs_desired")
    fig.suptitle(
        f"{summary['status']} after {summary['iterations']} iterations"
        + (f", Dice final vs desired section {dice:.3f}" if dice is not None else "")
    )
    fig.savefig(figures / "run.png", dpi=90)
    plt.close(fig)
    written.append(figures / "run.png")
    return written


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m usvs_tools.figures RUN_DIR", file=sys.stderr)
        return 2
    draw(argv[0])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
