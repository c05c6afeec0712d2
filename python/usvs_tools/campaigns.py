"""The model comparison: the same seeded campaigns of ``usvs_tools.sweep``
for every shipped scene, each with the exact normals, the config's own model, a wrong model
and no model.

``python -m usvs_tools.campaigns --out DIR [--runs 200] [--seed 7] [--workers N |
--scheduler ADDRESS] [--only egg_simulation:wrong,...] [--config-dir DIR]`` runs, for each cell of
:data:`SCENES` × :data:`MODELS`, the campaign ``DIR/<scene>/<model>`` (resumable, as every
sweep), then writes ``DIR/table.md``: per cell the runs, the successes, the convergence time
and the final Dice, and the commit each cell's binary was built from (``--commit``, kept in
the cell's ``commit.txt``). Every cell of one scene draws the same initial poses (the draws of a
run depend on (seed, run index) only, in separate streams for the start and the model
error), so the models are compared on the same starts.

A run succeeds when it converges and, for the egg and the ellipsoid, its final true section
overlaps the desired one with Dice ≥ 0.98. The lobed heart is not symmetric about the
probe's unconstrained sixth degree of freedom, so the five features can be met by sections
of another shape: for it a converged run succeeds, and its final Dice is reported.

Exit status: 0 every run of every cell has its row; 1 some runs raised (run again to retry
them); 2 bad arguments.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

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


def cell_dir(out: Path, scene: str, model: str) -> Path:
    return out / scene / model


def sweep_args(
    scene: str,
    model: str,
    runs: int,
    seed: int,
    out: Path,
    executor_args: list[str],
    cache_dir: Path,
    config_dir: Path = SOURCE_ROOT / "config",
) -> list[str]:
    """The ``usvs_tools.sweep`` command line of one cell."""
    s = SCENES[scene]
    return [
        str(config_dir / s.config),
        "--runs",
        str(runs),
        "--seed",
        str(seed),
        "--out",
        str(cell_dir(out, scene, model)),
        "--min-dice",
        str(s.min_dice),
        "--no-keep-logs",
        "--set",
        f"volume.cache_dir={cache_dir}",
        *MODELS[model].args,
        *executor_args,
    ]


def cell_row(scene: str, model: str, rows: list[dict[str, str]]) -> str:
    """One markdown row: scene, normals, successes, median / p90 convergence time, median Dice,
    and how the failures ended."""
    s = SCENES[scene]
    stats = sweep.campaign_stats(rows, s.min_dice)
    times = sorted(float(r["converged_time_s"]) for r in rows if r["status"] == "converged")
    p90 = times[min(len(times) - 1, int(0.9 * len(times)))] if times else float("nan")
    failures = Counter(
        r["status"] if r["status"] != "converged" else f"Dice < {s.min_dice}"
        for r in rows
        if not sweep.succeeded(r, s.min_dice)
    )
    failed = ", ".join(f"{n} {status}" for status, n in failures.most_common()) or "none"
    normals = s.own_model if model == "own" else MODELS[model].label
    rate = 100 * stats["success_rate"]
    return (
        f"| {s.label} | {normals} | {stats['successes']}/{stats['runs']} = {rate:.1f} % | "
        f"{stats['median_converged_time_s']:.1f} s / {p90:.1f} s | {stats['median_dice']:.3f} | {failed} |"
    )


#: The file of a cell's folder that names the commit its binary was built from.
COMMIT_FILE = "commit.txt"


def record_commit(out: Path, scene: str, model: str, commit: str) -> None:
    """Writes the cell's commit once its runs are done; a resumed cell whose earlier runs came
    from another build records both, oldest first, so that the table says so."""
    path = cell_dir(out, scene, model) / COMMIT_FILE
    commits = path.read_text().split() if path.is_file() else []
    if commit not in commits:
        path.write_text(" ".join([*commits, commit]) + "\n")


def cell_commit(out: Path, scene: str, model: str, default: str) -> str:
    """The commit (or commits, joined by " + ") of a cell; ``default`` when it recorded none."""
    path = cell_dir(out, scene, model) / COMMIT_FILE
    return " + ".join(path.read_text().split()) if path.is_file() else default


def table(out: Path, cells: list[tuple[str, str]], commit: str) -> str:
    """The markdown table of the finished cells (those with a runs.csv), with the commit the
    runs were measured at (the cells' own when they recorded one, else ``commit``)."""
    lines = [
        "| scene | normals behind L | success | convergence time, median / p90 | final Dice, median | failures |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    commits: dict[str, list[str]] = {}
    for scene, model in cells:
        path = cell_dir(out, scene, model) / "runs.csv"
        if path.is_file():
            lines.append(cell_row(scene, model, sweep.read_rows(path)))
            commits.setdefault(cell_commit(out, scene, model, commit), []).append(f"{SCENES[scene].label} {model}")
    if len(commits) <= 1:
        footer = f"Measured with usvs at commit {next(iter(commits), commit)}."
    else:
        footer = (
            "Measured with usvs at commit "
            + "; ".join(f"{c} ({', '.join(names)})" for c, names in commits.items())
            + "."
        )
    return "\n".join(lines) + f"\n\n{footer}\n"


def _cells(text: str | None) -> list[tuple[str, str]]:
    if text is None:
        return [(s, m) for s in SCENES for m in MODELS]
    cells = []
    for item in text.split(","):
        scene, _, model = item.partition(":")
        if scene not in SCENES or model not in MODELS:
            raise argparse.ArgumentTypeError(
                f"expected SCENE:MODEL with SCENE in {sorted(SCENES)} and MODEL in {sorted(MODELS)}, got {item!r}"
            )
        cells.append((scene, model))
    return cells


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
    p.add_argument("--only", type=_cells, help="comma-separated SCENE:MODEL cells (default: all)")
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
    args = parser().parse_args(argv)
    cells = args.only or _cells(None)
    executor_args = ["--scheduler", args.scheduler] if args.scheduler else ["--workers", str(args.workers)]
    commit = args.commit or _commit()
    status = 0
    for scene, model in cells:
        print(f"usvs_tools.campaigns: {scene} with {model} model", flush=True)
        code = sweep.main(
            sweep_args(
                scene,
                model,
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
        record_commit(args.out, scene, model, commit)
        status = max(status, code)
    text = table(args.out, cells, commit)
    (args.out / "table.md").write_text(text)
    print(text)
    return status


if __name__ == "__main__":
    sys.exit(main())
