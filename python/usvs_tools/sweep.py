"""Campaigns of many ``usvs run``s from one base config.

``python -m usvs_tools.sweep BASE_CONFIG --runs N --out DIR [options]`` draws, for every
run index, a random initial pose around ``probe.desired`` (within ±max mm and ±max deg,
the true section wholly inside the image, as :func:`usvs_tools.poses.random_starts`), a
random error of the ``model`` ellipsoid, a frame-noise level and a gain, runs the closed
loop, and appends one row per finished run to ``DIR/runs.csv`` (columns: :data:`COLUMNS`).
Each run keeps its outputs in ``DIR/runs/<run_id>/``. At the end it draws
``DIR/success_vs_start_error.png`` and ``DIR/convergence_time.png``.

Everything a run does is a deterministic function of (seed, index): a campaign that was
stopped resumes where it stopped (runs with a row, or with a summary.json in their folder,
are not redone), and one that is extended with a larger ``--runs`` keeps its first runs.
The task sent to the workers, :func:`run_one`, is a pure top-level function of the
campaign settings and the run index; it needs only the usvs binary (``$USVS_BIN`` or the
source tree's ``build/usvs`` on the worker) and the config path, so the same campaign runs
on the local cores or, through ``--scheduler``, on any Dask cluster that sees those paths.

Exit status: 0 every run has its row; 1 some runs raised (rerun to retry them); 2 bad
arguments (a message on stderr).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import yaml
from matplotlib.axes import Axes

from usvs_tools.cli import run_usvs
from usvs_tools.logs import read_log, read_summary
from usvs_tools.poses import (
    ProbePose,
    perturbed,
    rotation_from_thetau,
    section_in_image,
    thetau_from_rotation,
)

XYZ = ("x", "y", "z")
#: The final pose's distance [mm] and angle [deg] from probe.desired: the last columns.
POSE_COLUMNS = ("final_pose_error_mm", "final_pose_error_deg")
#: The columns of runs.csv, in order: the run, its inputs, its outputs, where and how long it ran.
COLUMNS = tuple(
    ["run_id", "seed"]
    + [f"initial_{a}_mm" for a in XYZ]
    + [f"initial_r{a}_deg" for a in XYZ]
    + [f"start_offset_{a}_mm" for a in XYZ]
    + [f"start_turn_{a}_deg" for a in XYZ]
    + ["start_offset_mm", "start_turn_deg"]
    + [f"model_center_{a}_mm" for a in XYZ]
    + [f"model_semi_axis_{a}_mm" for a in "abc"]
    + [f"model_rotation_{a}_deg" for a in XYZ]
    + ["model_shift_mm", "model_axes_error_pct", "model_turn_deg"]
    + ["frame_noise_gray", "gain"]
    + ["status", "exit_code", "message", "iterations", "dice_final_vs_desired"]
    + [
        "final_error_xg_mm",
        "final_error_yg_mm",
        "final_error_alpha_deg",
        "final_error_area_pct",
        "final_error_l1_mm",
        "converged_time_s",
    ]
    + ["wall_time_s", "host"]
    + list(POSE_COLUMNS)
)
#: Config keys the sweep draws itself; a --set of them would be silently overridden.
DRAWN_KEYS = (
    "probe.initial",
    "model.center_mm",
    "model.semi_axes_mm",
    "model.rotation_deg",
    "servo.gain",
    "ultrasound.frame_noise_gray",
)
#: A run succeeds when it converges in the image and its final true section overlaps the
#: desired one at least this much (the threshold of python_tests/test_random_starts.py).
SUCCESS_DICE = 0.98
MAX_DRAWS = 1000  # initial poses tried before a run gives up finding one that shows the object


class UsageError(Exception):
    """A bad argument or setting: the CLI prints it and exits with status 2."""


Vec3 = tuple[float, float, float]


def _vec3(values: Iterable[float]) -> Vec3:
    """Three floats rounded to the 6 decimals that are passed to usvs, so rows match the runs."""
    x, y, z = (round(float(v), 6) for v in values)
    return (x, y, z)


def _yaml_list(values: Iterable[float]) -> str:
    return "[" + ", ".join(f"{v:.6f}" for v in values) + "]"


@dataclass(frozen=True)
class Ellipsoid:
    """The ``model`` ellipsoid of a config: centre [mm], semi-axes [mm], θu rotation [deg]."""

    center_mm: Vec3
    semi_axes_mm: Vec3
    rotation_deg: Vec3

    def as_sets(self) -> tuple[str, ...]:
        """The ``--set`` overrides that give a run this model."""
        return (
            f"model.center_mm={_yaml_list(self.center_mm)}",
            f"model.semi_axes_mm={_yaml_list(self.semi_axes_mm)}",
            f"model.rotation_deg={_yaml_list(self.rotation_deg)}",
        )


@dataclass(frozen=True)
class Ranges:
    """Half-widths of the uniform draws: start offset [mm] and turn [deg] about the desired
    pose; model semi-axes scale [%], centre shift [mm] and turn [deg] (0: exact)."""

    max_mm: float = 8.0
    max_deg: float = 15.0
    model_axes_pct: float = 0.0
    model_centre_mm: float = 0.0
    model_rotation_deg: float = 0.0


@dataclass(frozen=True)
class Campaign:
    """Everything a run of the campaign depends on; picklable, sent to the workers."""

    config: str  # absolute path of the base config
    sets: tuple[str, ...]  # the user's KEY=VALUE overrides, applied to every command
    seed: int
    ranges: Ranges
    noise_gray: tuple[float, ...]  # frame_noise_gray levels to draw from
    gains: tuple[float, ...]  # servo gains to draw from
    desired: ProbePose  # probe.desired of the effective config
    model: Ellipsoid | None  # the config's model ellipsoid, or the prior of kind refined (None: online)
    runs_dir: str  # DIR/runs
    keep_logs: bool = True

    def set_args(self, extra: Iterable[str] = ()) -> tuple[str, ...]:
        """``--set`` arguments of the user's overrides followed by ``extra``."""
        return tuple(arg for s in (*self.sets, *extra) for arg in ("--set", s))

    def drawing_settings(self) -> dict[str, Any]:
        """What the runs depend on (the volume cache aside); a resumed campaign must keep these."""
        sets = [s for s in self.sets if not s.startswith("volume.cache_dir=")]
        return {
            "config": self.config,
            "sets": sets,
            "seed": self.seed,
            "ranges": asdict(self.ranges),
            "noise_gray": list(self.noise_gray),
            "gains": list(self.gains),
        }


@dataclass(frozen=True)
class ModelError:
    """A drawn model error: semi-axes scale factors, centre shift [mm], turn θu [deg]."""

    scale: Vec3
    shift_mm: Vec3
    turn_deg: Vec3

    def applied_to(self, model: Ellipsoid) -> Ellipsoid:
        """``model`` scaled, moved, and turned about its own axes."""
        R = rotation_from_thetau(np.radians(model.rotation_deg)) @ rotation_from_thetau(np.radians(self.turn_deg))
        return Ellipsoid(
            _vec3(np.add(model.center_mm, self.shift_mm)),
            _vec3(np.multiply(model.semi_axes_mm, self.scale)),
            _vec3(np.degrees(thetau_from_rotation(R))),
        )


@dataclass(frozen=True)
class RunSpec:
    """The inputs of one run, drawn by :func:`draw_spec`."""

    index: int
    initial: ProbePose
    start_offset_mm: Vec3
    start_turn_deg: Vec3
    model_error: ModelError
    model: Ellipsoid | None
    frame_noise_gray: float
    gain: float

    def set_args(self, campaign: Campaign) -> tuple[str, ...]:
        """The ``--set`` arguments of this run: the campaign's overrides, then the drawn values."""
        model = self.model.as_sets() if self.model else ()
        return campaign.set_args(
            (
                f"probe.initial={self.initial.as_config()}",
                *model,
                f"servo.gain={self.gain}",
                f"ultrasound.frame_noise_gray={self.frame_noise_gray}",
            )
        )


def run_id(index: int) -> str:
    """The name of run ``index``: its folder under DIR/runs and its ``run_id`` in runs.csv."""
    return f"{index:05d}"


def _streams(seed: int, index: int) -> list[np.random.Generator]:
    """Independent generators for the start, the model error, the noise and the gain of a run,
    so that changing one range leaves the other draws unchanged."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence([seed, index]).spawn(4)]


def _draw_start(campaign: Campaign, rng: np.random.Generator) -> tuple[ProbePose, Vec3, Vec3]:
    """A start within the ranges of the desired pose whose true section lies inside the image."""
    r = campaign.ranges
    for _ in range(MAX_DRAWS):
        offset = _vec3(rng.uniform(-r.max_mm, r.max_mm, 3))
        turn = _vec3(rng.uniform(-r.max_deg, r.max_deg, 3))
        pose = perturbed(campaign.desired, np.array(offset), np.array(turn))
        pose = ProbePose(_vec3(pose.position_mm), _vec3(pose.rotation_deg))
        if section_in_image(campaign.config, pose, campaign.set_args()):
            return pose, offset, turn
    raise RuntimeError(f"no start of {MAX_DRAWS} draws shows the whole section: are the ranges too wide?")


def _draw_model_error(ranges: Ranges, rng: np.random.Generator) -> ModelError:
    """Semi-axes scales, centre shift and turn, each uniform within its range."""
    scale = 1 + rng.uniform(-ranges.model_axes_pct, ranges.model_axes_pct, 3) / 100
    shift = rng.uniform(-ranges.model_centre_mm, ranges.model_centre_mm, 3)
    turn = rng.uniform(-ranges.model_rotation_deg, ranges.model_rotation_deg, 3)
    return ModelError(_vec3(scale), _vec3(shift), _vec3(turn))


def draw_spec(campaign: Campaign, index: int) -> RunSpec:
    """The inputs of run ``index``: a deterministic function of (campaign, index)."""
    start_rng, model_rng, noise_rng, gain_rng = _streams(campaign.seed, index)
    initial, offset, turn = _draw_start(campaign, start_rng)
    error = _draw_model_error(campaign.ranges, model_rng)
    model = error.applied_to(campaign.model) if campaign.model else None
    return RunSpec(
        index,
        initial,
        offset,
        turn,
        error,
        model,
        float(noise_rng.choice(campaign.noise_gray)),
        float(gain_rng.choice(campaign.gains)),
    )


def _input_columns(campaign: Campaign, spec: RunSpec) -> dict[str, object]:
    """The run id, the seed and every drawn input of a run (model columns empty without a model)."""
    row: dict[str, object] = {"run_id": run_id(spec.index), "seed": campaign.seed}
    row.update({f"initial_{a}_mm": v for a, v in zip(XYZ, spec.initial.position_mm, strict=True)})
    row.update({f"initial_r{a}_deg": v for a, v in zip(XYZ, spec.initial.rotation_deg, strict=True)})
    row.update({f"start_offset_{a}_mm": v for a, v in zip(XYZ, spec.start_offset_mm, strict=True)})
    row.update({f"start_turn_{a}_deg": v for a, v in zip(XYZ, spec.start_turn_deg, strict=True)})
    row["start_offset_mm"] = round(float(np.linalg.norm(spec.start_offset_mm)), 6)
    row["start_turn_deg"] = round(float(np.linalg.norm(spec.start_turn_deg)), 6)
    if spec.model:
        row.update({f"model_center_{a}_mm": v for a, v in zip(XYZ, spec.model.center_mm, strict=True)})
        row.update({f"model_semi_axis_{a}_mm": v for a, v in zip("abc", spec.model.semi_axes_mm, strict=True)})
        row.update({f"model_rotation_{a}_deg": v for a, v in zip(XYZ, spec.model.rotation_deg, strict=True)})
        error = spec.model_error
        row["model_shift_mm"] = round(float(np.linalg.norm(error.shift_mm)), 6)
        row["model_axes_error_pct"] = round(100 * float(np.max(np.abs(np.subtract(error.scale, 1)))), 6)
        row["model_turn_deg"] = round(float(np.linalg.norm(error.turn_deg)), 6)
    row["frame_noise_gray"] = spec.frame_noise_gray
    row["gain"] = spec.gain
    return row


def pose_error(final: list[float], desired: list[float]) -> tuple[float, float]:
    """Distance [mm] between two poses' positions and angle [deg] of the rotation between
    them (|θu| of wRdᵀ wRf); poses as summary.json gives them, (t [m], θu [rad])."""
    R = rotation_from_thetau(np.asarray(desired[3:])).T @ rotation_from_thetau(np.asarray(final[3:]))
    distance = float(np.linalg.norm(np.subtract(final[:3], desired[:3])))
    return 1e3 * distance, math.degrees(float(np.linalg.norm(thetau_from_rotation(R))))


def _output_columns(run_dir: Path, summary: dict[str, Any]) -> dict[str, object]:
    """Status, final errors (mm, deg, % of a*), the final pose's error from probe.desired and
    the convergence time of a finished run."""
    e = summary["final_error"]
    area_d = summary["s_desired"][3]
    pose_mm, pose_deg = pose_error(summary["final_pose"], summary["desired_pose"])
    row: dict[str, object] = {
        "status": summary["status"],
        "message": summary.get("message", ""),
        "iterations": summary["iterations"],
        "dice_final_vs_desired": summary.get("dice_final_vs_desired"),
        "final_error_xg_mm": 1e3 * e[0],
        "final_error_yg_mm": 1e3 * e[1],
        "final_error_alpha_deg": math.degrees(e[2]),
        "final_error_area_pct": 100 * e[3] / area_d,
        "final_error_l1_mm": 1e3 * e[4],
        "final_pose_error_mm": round(pose_mm, 6),
        "final_pose_error_deg": round(pose_deg, 6),
    }
    log = run_dir / "log.csv"
    if summary["status"] == "converged" and log.is_file():
        row["converged_time_s"] = round(float(read_log(log)["time_s"][-1]), 6)
    return row


def _finished_summary(run_dir: Path) -> dict[str, Any] | None:
    """The summary.json of a run that finished (None if absent or cut short by a kill)."""
    try:
        return read_summary(run_dir / "summary.json")
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def _execute(campaign: Campaign, spec: RunSpec, run_dir: Path) -> dict[str, object]:
    """Runs ``usvs run`` for ``spec`` into ``run_dir``; its exit code, message and wall time."""
    started = time.monotonic()
    try:
        r = run_usvs("run", campaign.config, "--out", run_dir, "--no-plots", *spec.set_args(campaign))
        result: dict[str, object] = {"exit_code": r.returncode}
        if not (run_dir / "summary.json").is_file():
            lines = r.stderr.strip().splitlines()
            result.update(status="no_summary", message=lines[-1] if lines else "")
    except subprocess.TimeoutExpired:
        result = {"status": "timeout", "message": "usvs run timed out"}
    result["wall_time_s"] = round(time.monotonic() - started, 3)
    return result


def run_one(campaign: Campaign, index: int) -> dict[str, object]:
    """The task of the workers: draws run ``index``, runs it unless its folder already holds a
    summary.json (finished before a kill; its exit code is then inferred from the status),
    and returns its runs.csv row."""
    spec = draw_spec(campaign, index)
    run_dir = Path(campaign.runs_dir) / run_id(index)
    row = _input_columns(campaign, spec)
    summary = _finished_summary(run_dir)
    if summary is None:
        row.update(_execute(campaign, spec, run_dir))
        summary = _finished_summary(run_dir)
    if summary is not None:
        row.setdefault("exit_code", 0 if summary["status"] == "converged" else 1)
        row.update(_output_columns(run_dir, summary))
    if not campaign.keep_logs:
        (run_dir / "log.csv").unlink(missing_ok=True)
        shutil.rmtree(run_dir / "figures", ignore_errors=True)
    row["host"] = socket.gethostname()
    return row


# ---- runs.csv ---------------------------------------------------------------------------


def _complete_lines(path: Path) -> str:
    """The text of ``path`` without a last line cut short by a kill (every row ends in a newline)."""
    text = path.read_text() if path.is_file() else ""
    return text[: text.rfind("\n") + 1]


#: The columns of runs.csv before the final pose's error was recorded: such files are read
#: (their pose errors empty) but not extended.
FORMER_COLUMNS = COLUMNS[: -len(POSE_COLUMNS)]


def read_rows(path: Path, extending: bool = False) -> list[dict[str, str]]:
    """The complete rows of a runs.csv (none if absent); UsageError if its header is not
    :data:`COLUMNS` (nor, unless ``extending``, :data:`FORMER_COLUMNS`)."""
    text = _complete_lines(path)
    if not text:
        return []
    reader = csv.DictReader(io.StringIO(text, newline=""))
    header = tuple(reader.fieldnames or ())
    if header != COLUMNS and (extending or header != FORMER_COLUMNS):
        raise UsageError(f"{path}: header differs from this version's columns; use a new --out")
    return [{c: row.get(c, "") for c in COLUMNS} for row in reader]


@contextmanager
def row_writer(path: Path) -> Iterator[Callable[[dict[str, object]], None]]:
    """A function that appends one row to runs.csv and flushes it (header first when new)."""
    text = _complete_lines(path)
    path.write_text(text)
    new = not text
    with path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            writer.writeheader()

        def write(row: dict[str, object]) -> None:
            writer.writerow(row)
            f.flush()

        yield write


# ---- execution --------------------------------------------------------------------------


@contextmanager
def executor_for(scheduler: str | None, workers: int) -> Iterator[Executor]:
    """A process pool of ``workers`` on this machine, or an executor on the Dask cluster whose
    scheduler is at ``scheduler``; queued runs are cancelled on the way out (e.g. Ctrl-C)."""
    if scheduler is None:
        executor: Executor = ProcessPoolExecutor(max_workers=workers)
        try:
            yield executor
        finally:
            executor.shutdown(wait=True, cancel_futures=True)
        return
    from distributed import Client

    try:
        client = Client(scheduler, timeout=10)
    except (OSError, ValueError) as e:
        raise UsageError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({e})") from e
    with client:
        executor = client.get_executor()
        try:
            yield executor
        finally:
            executor.shutdown(wait=True)


def run_campaign(campaign: Campaign, runs: int, csv_path: Path, executor: Executor) -> int:
    """Runs the indices below ``runs`` that have no row yet, appending each row to ``csv_path``
    as it arrives; returns the number of runs that raised (they have no row)."""
    done = {row["run_id"] for row in read_rows(csv_path, extending=True)}
    todo = [i for i in range(runs) if run_id(i) not in done]
    print(f"{len(done)} runs already done, {len(todo)} to run", flush=True)
    failed = 0
    with row_writer(csv_path) as write:
        futures = {executor.submit(run_one, campaign, i): i for i in todo}
        for k, future in enumerate(as_completed(futures), 1):
            try:
                row = future.result()
            except Exception as e:  # noqa: BLE001 - one broken run must not stop the campaign
                failed += 1
                print(f"[{k}/{len(todo)}] run {run_id(futures[future])} raised: {e}", file=sys.stderr, flush=True)
                continue
            write(row)
            print(
                f"[{k}/{len(todo)}] run {row['run_id']}: {row['status']}, {row.get('iterations')} iterations, "
                f"dice {row.get('dice_final_vs_desired')}",
                flush=True,
            )
    return failed


# ---- figures and statistics -------------------------------------------------------------


def cell_float(value: str | None) -> float:
    """A number of a runs.csv cell; NaN for an empty one (a run that never got there)."""
    return float(value) if value not in (None, "") else math.nan


def succeeded(row: dict[str, str], min_dice: float = SUCCESS_DICE) -> bool:
    """Converged in the image with the final true section on the desired one (Dice ≥ min_dice)."""
    return row["status"] == "converged" and cell_float(row["dice_final_vs_desired"]) >= min_dice


def campaign_stats(rows: list[dict[str, str]], min_dice: float = SUCCESS_DICE) -> dict[str, float]:
    """Runs, successes, success rate, and the medians of the convergence time [s] of the
    converged runs and of the final Dice of all runs."""
    ok = [succeeded(r, min_dice) for r in rows]
    times = [cell_float(r["converged_time_s"]) for r in rows if r["status"] == "converged"]
    dice = [cell_float(r["dice_final_vs_desired"]) for r in rows]
    return {
        "runs": len(rows),
        "successes": sum(ok),
        "success_rate": sum(ok) / len(rows) if rows else math.nan,
        "median_converged_time_s": float(np.nanmedian(times)) if times else math.nan,
        "median_dice": float(np.nanmedian(dice)) if rows else math.nan,
    }


def _plot_success(ax: Axes, magnitude: np.ndarray, ok: np.ndarray, label: str, bins: int = 6) -> None:
    """Success rate per bin of ``magnitude``, each bar labelled with its number of runs."""
    edges = np.linspace(0, magnitude.max() if magnitude.size else 1, bins + 1)
    which = np.clip(np.digitize(magnitude, edges) - 1, 0, bins - 1)
    counts = np.bincount(which, minlength=bins)
    rates = np.divide(np.bincount(which, ok, minlength=bins), counts, out=np.full(bins, np.nan), where=counts > 0)
    centres, width = (edges[:-1] + edges[1:]) / 2, edges[1] - edges[0]
    ax.bar(centres, 100 * np.nan_to_num(rates), width=0.9 * width)
    for x, rate, n in zip(centres, rates, counts, strict=True):
        if n:
            ax.text(x, 100 * rate + 1, f"n={n}", ha="center", fontsize=8)
    ax.set_ylim(0, 110)
    ax.set_xlabel(label)
    ax.set_ylabel("success rate (%)")


def draw_figures(rows: list[dict[str, str]], out_dir: Path, min_dice: float = SUCCESS_DICE) -> list[Path]:
    """Success rate against the start's translation and rotation magnitude, and the histogram
    of convergence times; returns the files written."""
    ok = np.array([succeeded(r, min_dice) for r in rows], float)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    _plot_success(
        axes[0], np.array([cell_float(r["start_offset_mm"]) for r in rows]), ok, "initial translation error |Δt| (mm)"
    )
    _plot_success(
        axes[1], np.array([cell_float(r["start_turn_deg"]) for r in rows]), ok, "initial rotation error |θu| (deg)"
    )
    fig.suptitle(f"success (converged, Dice ≥ {min_dice}) of {len(rows)} runs")
    success = out_dir / "success_vs_start_error.png"
    fig.savefig(success, dpi=100)
    plt.close(fig)

    times = [cell_float(r["converged_time_s"]) for r in rows if r["status"] == "converged"]
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    ax.hist(times, bins=20)
    if times:
        ax.axvline(float(np.nanmedian(times)), color="k", ls="--", label=f"median {np.nanmedian(times):.1f} s")
        ax.legend()
    ax.set_xlabel("convergence time (s)")
    ax.set_ylabel("runs")
    ax.set_title(f"{len(times)} of {len(rows)} runs converged")
    histogram = out_dir / "convergence_time.png"
    fig.savefig(histogram, dpi=100)
    plt.close(fig)
    return [success, histogram]


# ---- setting a campaign up --------------------------------------------------------------


def effective_config(config: Path, sets: tuple[str, ...]) -> dict[str, Any]:
    """The configuration ``usvs run`` uses (defaults and overrides applied), from a one-iteration
    run; also checks the config and the overrides (UsageError with usvs's message)."""
    with tempfile.TemporaryDirectory() as tmp:
        args = [a for s in (*sets, "servo.max_iterations=1") for a in ("--set", s)]
        r = run_usvs("run", config, "--out", tmp, "--no-plots", *args)
        if r.returncode not in (0, 1):
            raise UsageError(r.stderr.strip() or f"usvs run {config} failed with status {r.returncode}")
        effective: dict[str, Any] = yaml.safe_load((Path(tmp) / "config.yaml").read_text())
        return effective


def _base_model(config: dict[str, Any], ranges: Ranges) -> Ellipsoid | None:
    model = config["model"]
    if model["kind"] in ("ellipsoid", "refined"):
        return Ellipsoid(_vec3(model["center_mm"]), _vec3(model["semi_axes_mm"]), _vec3(model["rotation_deg"]))
    if ranges.model_axes_pct or ranges.model_centre_mm or ranges.model_rotation_deg:
        raise UsageError(f"model.kind is {model['kind']}: there is no model ellipsoid to perturb")
    return None


def make_campaign(args: argparse.Namespace) -> Campaign:
    """The campaign of the parsed command line, its base values read off the effective config."""
    sets = tuple(args.set)
    config = effective_config(args.config, sets)
    ranges = Ranges(args.max_mm, args.max_deg, args.model_axes_pct, args.model_centre_mm, args.model_rotation_deg)
    desired = config["probe"]["desired"]
    return Campaign(
        config=str(args.config),
        sets=sets,
        seed=args.seed,
        ranges=ranges,
        noise_gray=tuple(args.noise_gray or [float(config["ultrasound"]["frame_noise_gray"])]),
        gains=tuple(args.gains or [float(config["servo"]["gain"])]),
        desired=ProbePose(_vec3(desired["position_mm"]), _vec3(desired["rotation_deg"])),
        model=_base_model(config, ranges),
        runs_dir=str(args.out / "runs"),
        keep_logs=args.keep_logs,
    )


def check_resumable(campaign: Campaign, path: Path) -> None:
    """Records the drawing settings in ``path`` (DIR/campaign.json), or checks that a resumed
    campaign keeps them, since its runs would otherwise not be the ones already done."""
    settings = campaign.drawing_settings()
    if path.is_file():
        before = json.loads(path.read_text())
        changed = sorted(k for k in settings if before.get(k) != settings[k])
        if changed:
            raise UsageError(
                f"{path.parent} holds a campaign drawn with other {', '.join(changed)} "
                f"(see {path}); resume it with the same settings or use a new --out"
            )
    else:
        path.write_text(json.dumps(settings, indent=2) + "\n")


# ---- command line -----------------------------------------------------------------------


def _number_list(kind: str, minimum: float) -> Callable[[str], list[float]]:
    def parse(text: str) -> list[float]:
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected comma-separated {kind}s, got {text!r}") from None
        if not all(v >= minimum and math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"expected {kind}s ≥ {minimum}, got {text!r}")
        return values

    return parse


def _non_negative(text: str) -> float:
    value = float(text)
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 1, got {text!r}")
    return value


def _override(text: str) -> str:
    key = text.split("=", 1)[0]
    if "=" not in text or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    if any(key == k or key.startswith(k + ".") or k.startswith(key + ".") for k in DRAWN_KEYS):
        raise argparse.ArgumentTypeError(f"{key} is drawn by the sweep: use its ranges or lists instead")
    return text


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m usvs_tools.sweep",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("config", type=Path, help="base config of every run")
    p.add_argument("--runs", type=_positive_int, required=True, help="number of runs of the campaign")
    p.add_argument("--out", type=Path, required=True, help="campaign folder: runs.csv, figures, runs/<id>/")
    p.add_argument("--seed", type=int, default=1, help="seed of the draws (with the run index)")
    p.add_argument("--scheduler", help="address of a Dask scheduler (tcp://host:port); default: local processes")
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=os.cpu_count() or 1,
        help="local worker processes (ignored with --scheduler)",
    )
    p.add_argument("--max-mm", type=_non_negative, default=8.0, help="start offset: ± this per world axis")
    p.add_argument("--max-deg", type=_non_negative, default=15.0, help="start turn: ± this per θu component")
    p.add_argument("--model-axes-pct", type=_non_negative, default=0.0, help="model semi-axes scaled by ± this %%")
    p.add_argument("--model-centre-mm", type=_non_negative, default=0.0, help="model centre moved ± this per axis")
    p.add_argument(
        "--model-rotation-deg",
        type=_non_negative,
        default=0.0,
        help="model turned ± this per θu component, about its own axes",
    )
    p.add_argument(
        "--noise-gray",
        type=_number_list("noise level", 0.0),
        help="frame_noise_gray levels to draw from (default: the config's)",
    )
    p.add_argument("--gains", type=_number_list("gain", 1e-9), help="servo gains to draw from (default: the config's)")
    p.add_argument(
        "--set",
        type=_override,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config key of every run, as usvs --set (repeatable)",
    )
    p.add_argument(
        "--no-keep-logs",
        dest="keep_logs",
        action="store_false",
        help="delete each run's log.csv and figures/ once its row is written (summary.json stays)",
    )
    p.add_argument(
        "--min-dice",
        type=_non_negative,
        default=SUCCESS_DICE,
        help="a converged run succeeds when its final Dice is at least this",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        if not args.config.is_file():
            raise UsageError(f"{args.config}: no such config file")
        args.config = args.config.resolve()
        campaign = make_campaign(args)
        csv_path = args.out / "runs.csv"
        with executor_for(args.scheduler, args.workers) as executor:
            args.out.mkdir(parents=True, exist_ok=True)
            check_resumable(campaign, args.out / "campaign.json")
            failed = run_campaign(campaign, args.runs, csv_path, executor)
    except UsageError as e:
        print(f"usvs_tools.sweep: {e}", file=sys.stderr)
        return 2
    rows = read_rows(csv_path)
    draw_figures(rows, args.out, args.min_dice)
    stats = campaign_stats(rows, args.min_dice)
    print(
        f"{stats['successes']}/{stats['runs']} runs succeeded ({100 * stats['success_rate']:.1f} %), "
        f"median convergence time {stats['median_converged_time_s']:.2f} s, "
        f"median Dice {stats['median_dice']:.4f}; {args.out}/runs.csv"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
