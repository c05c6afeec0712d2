"""The model comparison: the same seeded campaigns of ``usvs_tools.sweep``
for every shipped scene, each with the exact normals, the config's own model, a wrong model
and no model.

``python -m usvs_tools.campaigns --out DIR [--runs 200] [--seed 7] [--workers N |
--scheduler ADDRESS] [--only egg_simulation:wrong,...] [--features five,six,search,...] [--config-dir DIR]``
runs, for each cell of :data:`SCENES` × :data:`MODELS` × :data:`FEATURES`, the campaign
``DIR/<scene>/<model>`` (five features), ``DIR/<scene>/<model>_six`` or
``DIR/<scene>/<model>_search`` (``_search_mean``, ``_search_secant``, ``_search_six``,
``_search_six_secant``, ``_search_six_refined``, ``_search_six_refined_secant``) (resumable, as every
sweep), then writes ``DIR/table.md``: per cell the runs, the successes, the runs that end at
the learned plane, the final pose error, the convergence time and the final Dice, and the
commit each cell's binary was built from (``--commit``, kept in the cell's ``commit.txt``).
Every cell of one scene draws the same initial poses (the draws of a run depend on (seed, run
index) only, in separate streams for the start and the model error), so the models and the
feature sets are compared on the same starts.

A run succeeds when it converges and, for the egg and the ellipsoid, its final true section
overlaps the desired one with Dice ≥ 0.98. The lobed heart is not symmetric about the
probe's unconstrained sixth degree of freedom, so the five features can be met by sections
of another shape: for it a converged run succeeds, and its final Dice is reported.

A run ends at the learned plane when it succeeds and its final pose is within
:data:`PLANE_MM` and :data:`PLANE_DEG` of ``probe.desired`` with a final Dice of at least
:data:`sweep.SUCCESS_DICE` (issue 19's criterion for six features).

Exit status: 0 every run of every cell has its row; 1 some runs raised (run again to retry
them); 2 bad arguments.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from usvs_tools import sweep
from usvs_tools.cli import SOURCE_ROOT

WRONG_MODEL = ("--model-axes-pct", "20", "--model-centre-mm", "3", "--model-rotation-deg", "10")


@dataclass(frozen=True)
class Scene:
    config: str  #: the config's file name in config/
    label: str  #: its name in the table
    own_model: str  #: what the config's own model is
    min_dice: float  #: a converged run succeeds when its final Dice is at least this


@dataclass(frozen=True)
class Model:
    label: str
    args: tuple[str, ...]


SCENES = {
    "egg_simulation": Scene("egg_simulation.yaml", "egg", "fitted ellipsoid", sweep.SUCCESS_DICE),
    "ellipsoid_exact": Scene("ellipsoid_exact.yaml", "ellipsoid", "exact ellipsoid", sweep.SUCCESS_DICE),
    "heart_exvivo": Scene("heart_exvivo.yaml", "lobed heart", "fitted ellipsoid", 0.0),
}
MODELS = {
    "true": Model("exact: the simulated object's true normals", ("--set", "model.kind=ground_truth")),
    "own": Model("the config's model", ()),
    "wrong": Model("wrong model (axes ±20 %, centre ±3 mm, turn ±10°)", WRONG_MODEL),
    "online": Model("no model: online normals", ("--set", "model.kind=online")),
}


class FeatureSet(NamedTuple):
    """A feature set of the cells: its ``--set``, the suffix of its cells' folders, its name in the tables."""

    args: tuple[str, ...]
    suffix: str
    label: str


#: The plane search along the five features' free motion (servo.plane_search; docs/sixth_feature.md),
#: whose sweeps take more frames than the scenes' servo.max_iterations allow.
SEARCH = (
    "--set",
    "servo.plane_search.method=ncc",
    "--set",
    "servo.plane_search.mirror_hops=2",
    "--set",
    "servo.max_iterations=20000",
)
#: The secant correction of L̂ along the sweep (SecantUpdate.h), at the gain the heart's cell ran.
SECANT = "servo.plane_search.secant_gain=0.3"
#: The cell's model ellipsoid as the prior of one refitted to the contours (RefinedEllipsoidModel.h).
REFINED = "model.kind=refined"
#: The feature sets: five (the paper's), six (and the skew invariant), and the search after five,
#: after five on L̂ = (L + L*)/2 (not with online normals), after five with L̂ corrected along the
#: sweep by secants (SecantUpdate.h), or after six, which leave the probe anywhere along the curve
#: through the plane and so sweep it further, with the secants or with the cell's model refined
#: online (docs/sixth_feature.md).
FEATURES = {
    "five": FeatureSet((), "", "five"),
    "six": FeatureSet(("--set", "servo.features=six"), "_six", "six"),
    "search": FeatureSet(SEARCH, "_search", "five + plane search"),
    "search_mean": FeatureSet(
        (*SEARCH, "--set", "servo.interaction=mean"), "_search_mean", "five on (L + L*)/2 + plane search"
    ),
    "search_secant": FeatureSet(
        (*SEARCH, "--set", SECANT),
        "_search_secant",
        "five + plane search, L corrected along the sweep",
    ),
    "search_six": FeatureSet(
        (*SEARCH, "--set", "servo.features=six", "--set", "servo.plane_search.range_mm=60"),
        "_search_six",
        "six + plane search over 60 mm",
    ),
    "search_six_secant": FeatureSet(
        (*SEARCH, "--set", "servo.features=six", "--set", "servo.plane_search.range_mm=60", "--set", SECANT),
        "_search_six_secant",
        "six + plane search over 60 mm, L corrected along the sweep",
    ),
    "search_six_refined": FeatureSet(
        (*SEARCH, "--set", "servo.features=six", "--set", "servo.plane_search.range_mm=60", "--set", REFINED),
        "_search_six_refined",
        "six + plane search over 60 mm, the model refined online",
    ),
    "search_six_refined_secant": FeatureSet(
        (*SEARCH, "--set", "servo.features=six", "--set", "servo.plane_search.range_mm=60", "--set", REFINED)
        + ("--set", SECANT),
        "_search_six_refined_secant",
        "six + plane search over 60 mm, the model refined online, L corrected along the sweep",
    ),
}
#: A run ends at the learned plane within this distance [mm] and angle [deg] of probe.desired.
PLANE_MM = 1.0
PLANE_DEG = 1.0


class Cell(NamedTuple):
    scene: str
    model: str
    features: str = "five"


def cell_dir(out: Path, scene: str, model: str, features: str = "five") -> Path:
    return out / scene / (model + FEATURES[features].suffix)


def at_plane(row: dict[str, str], min_dice: float) -> bool:
    """Succeeded, with the final pose within PLANE_MM and PLANE_DEG of probe.desired and the
    final section on the desired one (Dice ≥ SUCCESS_DICE)."""
    return (
        sweep.succeeded(row, max(min_dice, sweep.SUCCESS_DICE))
        and sweep.cell_float(row["final_pose_error_mm"]) <= PLANE_MM
        and sweep.cell_float(row["final_pose_error_deg"]) <= PLANE_DEG
    )


def _median_p90(values: list[float], digits: int = 2) -> str:
    """ "median / p90" of ``values`` (p90: the value at rank ⌊0.9 n⌋ of the sorted values)."""
    ordered = sorted(v for v in values if not math.isnan(v))
    if not ordered:
        return "—"
    p90 = ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]
    return f"{float(np.median(ordered)):.{digits}f} / {p90:.{digits}f}"


def sweep_args(
    cell: Cell,
    runs: int,
    seed: int,
    out: Path,
    executor_args: list[str],
    cache_dir: Path,
    config_dir: Path = SOURCE_ROOT / "config",
) -> list[str]:
    """The ``usvs_tools.sweep`` command line of one cell."""
    s = SCENES[cell.scene]
    return [
        str(config_dir / s.config),
        "--runs",
        str(runs),
        "--seed",
        str(seed),
        "--out",
        str(cell_dir(out, *cell)),
        "--min-dice",
        str(s.min_dice),
        "--no-keep-logs",
        "--set",
        f"volume.cache_dir={cache_dir}",
        *MODELS[cell.model].args,
        *FEATURES[cell.features].args,
        *executor_args,
    ]


def _normals(cell: Cell) -> str:
    """What the cell's L takes its normals from, as the tables name it."""
    return SCENES[cell.scene].own_model if cell.model == "own" else MODELS[cell.model].label


def cell_row(cell: Cell, rows: list[dict[str, str]]) -> str:
    """One markdown row: scene, normals, features, successes, runs at the learned plane, median
    / p90 final pose error and convergence time, median Dice, and how the failures ended."""
    s = SCENES[cell.scene]
    stats = sweep.campaign_stats(rows, s.min_dice)
    times = [float(r["converged_time_s"]) for r in rows if r["status"] == "converged"]
    failures = Counter(
        r["status"] if r["status"] != "converged" else f"Dice < {s.min_dice}"
        for r in rows
        if not sweep.succeeded(r, s.min_dice)
    )
    failed = ", ".join(f"{n} {status}" for status, n in failures.most_common()) or "none"
    normals = _normals(cell)
    rate = 100 * stats["success_rate"]
    if any(r["final_pose_error_mm"] for r in rows):
        plane = sum(at_plane(r, s.min_dice) for r in rows)
        at = f"{plane}/{len(rows)} = {100 * plane / len(rows):.1f} %"
        mm = _median_p90([sweep.cell_float(r["final_pose_error_mm"]) for r in rows])
        deg = _median_p90([sweep.cell_float(r["final_pose_error_deg"]) for r in rows])
        pose = f"{mm} mm, {deg}°"
    else:
        at, pose = "—", "—"
    return (
        f"| {s.label} | {normals} | {FEATURES[cell.features].label} | "
        f"{stats['successes']}/{stats['runs']} = {rate:.1f} % | {at} | "
        f"{pose} | {_median_p90(times, 1)} s | {stats['median_dice']:.3f} | {failed} |"
    )


#: The file of a cell's folder that names the commit its binary was built from.
COMMIT_FILE = "commit.txt"


def record_commit(out: Path, cell: Cell, commit: str) -> None:
    """Writes the cell's commit once its runs are done; a resumed cell whose earlier runs came
    from another build records both, oldest first, so that the table says so."""
    path = cell_dir(out, *cell) / COMMIT_FILE
    commits = path.read_text().split() if path.is_file() else []
    if commit not in commits:
        path.write_text(" ".join([*commits, commit]) + "\n")


def cell_commit(out: Path, cell: Cell, default: str) -> str:
    """The commit (or commits, joined by " + ") of a cell; ``default`` when it recorded none."""
    path = cell_dir(out, *cell) / COMMIT_FILE
    return " + ".join(path.read_text().split()) if path.is_file() else default


def cell_name(cell: Cell) -> str:
    return f"{SCENES[cell.scene].label} {cell.model}" + ("" if cell.features == "five" else f" {cell.features}")


def table(out: Path, cells: Sequence[tuple[str, ...]], commit: str) -> str:
    """The markdown table of the finished cells (those with a runs.csv), with the commit the
    runs were measured at (the cells' own when they recorded one, else ``commit``)."""
    lines = [
        "| scene | normals behind L | features | success | at the learned plane (≤ 1 mm, ≤ 1°) "
        "| final pose error, median / p90 | convergence time, median / p90 | final Dice, median | failures |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    commits: dict[str, list[str]] = {}
    for cell in (Cell(*c) for c in cells):
        path = cell_dir(out, *cell) / "runs.csv"
        if path.is_file():
            lines.append(cell_row(cell, sweep.read_rows(path)))
            commits.setdefault(cell_commit(out, cell, commit), []).append(cell_name(cell))
    if len(commits) <= 1:
        footer = f"Measured with usvs at commit {next(iter(commits), commit)}."
    else:
        footer = (
            "Measured with usvs at commit "
            + "; ".join(f"{c} ({', '.join(names)})" for c, names in commits.items())
            + "."
        )
    return "\n".join(lines) + f"\n\n{footer}\n"


#: A cell drops against a baseline when its success rate falls by more than this [points].
MAX_DROP_POINTS = 2.0
#: The columns that make two runs the same start.
START_COLUMNS = tuple(c for c in sweep.COLUMNS if c.startswith(("initial_", "model_"))) + ("seed",)


def against_table(out: Path, baseline: Path, cells: Sequence[tuple[str, ...]]) -> str:
    """Each finished cell's success against the same cell of ``baseline`` (the campaigns of
    another build), on the starts both ran (same run_id and the same start pose, model and
    seed), with the change in points and whether it drops by more than MAX_DROP_POINTS."""
    lines = [
        "| scene | normals behind L | features | starts in both | success, baseline (commit) | success, now (commit) "
        f"| change | drops by more than {MAX_DROP_POINTS:g} points |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for cell in (Cell(*c) for c in cells):
        now_path, base_path = (cell_dir(d, *cell) / "runs.csv" for d in (out, baseline))
        if not (now_path.is_file() and base_path.is_file()):
            continue
        now = {r["run_id"]: r for r in sweep.read_rows(now_path)}
        base = {r["run_id"]: r for r in sweep.read_rows(base_path)}
        common = sorted(now.keys() & base.keys())
        moved = [i for i in common if any(now[i][c] != base[i][c] for c in START_COLUMNS)]
        if moved:
            raise sweep.UsageError(
                f"{base_path}: run {moved[0]} started elsewhere than in {now_path}: "
                "not the same campaign (seed, ranges)"
            )
        s = SCENES[cell.scene]
        rates = [
            100 * sum(sweep.succeeded(rows[i], s.min_dice) for i in common) / max(len(common), 1)
            for rows in (base, now)
        ]
        change = rates[1] - rates[0]
        lines.append(
            f"| {s.label} | {_normals(cell)} | {FEATURES[cell.features].label} | {len(common)} | {rates[0]:.1f} % "
            f"({cell_commit(baseline, cell, '?')}) | {rates[1]:.1f} % ({cell_commit(out, cell, '?')}) | "
            f"{change:+.1f} | {'**yes**' if change < -MAX_DROP_POINTS else 'no'} |"
        )
    return "\n".join(lines) + "\n"


def _cells(text: str | None, features: list[str]) -> list[Cell]:
    """The cells of ``--only`` (SCENE:MODEL, each with every feature set of ``features``, or
    SCENE:MODEL:FEATURES), all cells by default."""
    if text is None:
        return [Cell(s, m, f) for s in SCENES for m in MODELS for f in features]
    cells = []
    for item in text.split(","):
        parts = item.split(":")
        scene, model, given = parts[0], parts[1] if len(parts) > 1 else "", parts[2:]
        if scene not in SCENES or model not in MODELS or len(given) > 1 or any(f not in FEATURES for f in given):
            raise argparse.ArgumentTypeError(
                f"expected SCENE:MODEL[:FEATURES] with SCENE in {sorted(SCENES)}, MODEL in {sorted(MODELS)} "
                f"and FEATURES in {sorted(FEATURES)}, got {item!r}"
            )
        cells += [Cell(scene, model, f) for f in (given or features)]
    return cells


def _features(text: str) -> list[str]:
    names = text.split(",")
    if not names or any(n not in FEATURES for n in names):
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of {sorted(FEATURES)}, got {text!r}")
    return names


def _commit() -> str:
    r = subprocess.run(
        ["git", "-C", str(SOURCE_ROOT), "describe", "--always", "--dirty"], capture_output=True, text=True, check=False
    )
    return r.stdout.strip() or "unknown"


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m usvs_tools.campaigns",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--out", type=Path, required=True, help="folder of the campaigns and of table.md")
    p.add_argument("--runs", type=sweep._positive_int, default=200, help="runs per cell")
    p.add_argument("--seed", type=int, default=7, help="seed of the draws, the same for every cell")
    p.add_argument("--workers", type=sweep._positive_int, default=os.cpu_count() or 1, help="local processes")
    p.add_argument("--scheduler", help="address of a Dask scheduler (tcp://host:port)")
    p.add_argument("--only", help="comma-separated SCENE:MODEL[:FEATURES] cells (default: all)")
    p.add_argument(
        "--features",
        type=_features,
        default=["five"],
        help="feature sets of the cells: five, six (servo.features), or search, search_mean, search_secant, "
        "search_six, search_six_secant, search_six_refined, search_six_refined_secant (five, five on "
        "(L + L*)/2, five with L corrected along the sweep, six, six with L corrected along the sweep, six "
        "with the model refined online (model.kind refined), or both, then servo.plane_search)",
    )
    p.add_argument(
        "--against",
        type=Path,
        help="campaigns folder of another build, same seed: against.md compares each cell's success with its",
    )
    p.add_argument("--cache-dir", type=Path, default=SOURCE_ROOT / ".usvs_cache", help="volume cache")
    p.add_argument(
        "--config-dir",
        type=Path,
        default=SOURCE_ROOT / "config",
        help="where the scenes' configs are (e.g. a copy frozen with the binary of $USVS_BIN)",
    )
    p.add_argument(
        "--commit",
        default=None,
        help="the commit the binary was built from, for the table (default: the source tree's)",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    try:
        cells = _cells(args.only, args.features)
    except argparse.ArgumentTypeError as e:
        p.error(f"--only: {e}")
    executor_args = ["--scheduler", args.scheduler] if args.scheduler else ["--workers", str(args.workers)]
    commit = args.commit or _commit()
    status = 0
    for cell in cells:
        print(f"usvs_tools.campaigns: {cell.scene} with {cell.model} model, {cell.features} features", flush=True)
        code = sweep.main(
            sweep_args(
                cell,
                args.runs,
                args.seed,
                args.out,
                executor_args,
                args.cache_dir.resolve(),
                args.config_dir.resolve(),
            )
        )
        if code == 2:
            return 2
        record_commit(args.out, cell, commit)
        status = max(status, code)
    text = table(args.out, cells, commit)
    (args.out / "table.md").write_text(text)
    print(text)
    if args.against:
        try:
            against = against_table(args.out, args.against, cells)
        except sweep.UsageError as e:
            print(f"usvs_tools.campaigns: --against: {e}", file=sys.stderr)
            return 2
        (args.out / "against.md").write_text(against)
        print(against)
    return status


if __name__ == "__main__":
    sys.exit(main())
