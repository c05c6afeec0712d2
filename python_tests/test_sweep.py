"""The campaign tool: one runs.csv row per run with every column, resume without
redoing finished runs, the same rows on a Dask cluster as on the local pool, figures, and
exit status 2 on bad arguments. Short runs (max_iterations lowered, higher gains), 2 workers."""

from __future__ import annotations

import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import DEFAULT_CONFIG
from usvs_tools.poses import rotation_from_thetau, thetau_from_rotation
from usvs_tools.sweep import COLUMNS, pose_error

RUNS = 6
#: Columns that say where and how long a run ran, not what it computed.
RUN_METADATA = ("wall_time_s", "host")


def sweep(*args: object, check: bool = True) -> subprocess.CompletedProcess[str]:
    r = subprocess.run(
        [sys.executable, "-m", "usvs_tools.sweep", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        stdin=subprocess.DEVNULL,
        check=False,
    )
    if check:
        assert r.returncode == 0, r.stdout + r.stderr
    return r


def read_rows(out: Path) -> dict[str, dict[str, str]]:
    with (out / "runs.csv").open(newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == list(COLUMNS)
        return {row["run_id"]: row for row in reader}


def results(rows: dict[str, dict[str, str]]) -> dict[str, dict[str, str]]:
    return {k: {c: v for c, v in row.items() if c not in RUN_METADATA} for k, row in rows.items()}


@pytest.fixture(scope="module")
def campaign_args(cache_dir: Path) -> list[str]:
    return [
        str(DEFAULT_CONFIG),
        "--seed",
        "3",
        "--gains",
        "0.6,1.0",
        "--noise-gray",
        "0,3",
        "--set",
        f"volume.cache_dir={cache_dir}",
        "--set",
        "servo.max_iterations=300",
    ]


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory, campaign_args: list[str]) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "campaign"
    sweep(*campaign_args, "--runs", RUNS, "--out", out, "--workers", 2)
    return out


def test_one_row_per_run_with_every_column(campaign):
    rows = read_rows(campaign)
    assert sorted(rows) == [f"{i:05d}" for i in range(RUNS)]
    model = yaml.safe_load(DEFAULT_CONFIG.read_text())["model"]
    for run_id, row in rows.items():
        empty = [c for c in COLUMNS if row[c] == "" and not (c == "converged_time_s" and row["status"] != "converged")]
        assert not empty, f"run {run_id}: empty {empty}"
        assert row["seed"] == "3"
        assert all(abs(float(row[f"start_offset_{a}_mm"])) <= 8 for a in "xyz")
        assert all(abs(float(row[f"start_turn_{a}_deg"])) <= 15 for a in "xyz")
        assert float(row["gain"]) in (0.6, 1.0) and float(row["frame_noise_gray"]) in (0, 3)
        assert [float(row[f"model_semi_axis_{a}_mm"]) for a in "abc"] == model["semi_axes_mm"]
        assert float(row["model_shift_mm"]) == 0
        assert int(row["exit_code"]) == (0 if row["status"] == "converged" else 1)
        assert 0 < int(row["iterations"]) <= 300 and 0 <= float(row["dice_final_vs_desired"]) <= 1
        assert {"summary.json", "log.csv"} <= {p.name for p in (campaign / "runs" / run_id).iterdir()}
    assert any(row["status"] == "converged" for row in rows.values())


def test_pose_error_is_the_distance_and_the_angle_between_the_poses():
    turned = [0, 0, 0, math.radians(30), 0, 0]
    # wRf = wRd · R_y(2°): the angle between them is 2°, whatever wRd is.
    c, s = math.cos(math.radians(2)), math.sin(math.radians(2))
    wRf = rotation_from_thetau(np.array(turned[3:])) @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    final = [3e-3, 4e-3, 0, *thetau_from_rotation(wRf)]
    mm, deg = pose_error(final, turned)
    assert mm == pytest.approx(5, abs=1e-12) and deg == pytest.approx(2, abs=1e-9)
    assert pose_error(turned, turned) == (0, 0)


def test_figures_written(campaign):
    for name in ("success_vs_start_error.png", "convergence_time.png"):
        png = (campaign / name).read_bytes()
        assert png.startswith(b"\x89PNG") and len(png) > 10_000, name


def test_resume_skips_finished_runs(campaign, campaign_args, tmp_path):
    """A campaign killed while writing a row, with one more finished run whose row was never
    written, resumes: both are recovered from their folders without running again, and only
    the new run index is executed."""
    out = tmp_path / "campaign"
    shutil.copytree(campaign, out)
    lines = (out / "runs.csv").read_text().splitlines(keepends=True)
    (out / "runs.csv").write_text("".join(lines[:-2]) + lines[-1][:25])
    lost = [line.split(",")[0] for line in lines[-2:]]
    stamps = {p.parent.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*/summary.json")}

    r = sweep(*campaign_args, "--runs", RUNS + 1, "--out", out, "--workers", 2)

    assert f"{RUNS - 2} runs already done, 3 to run" in r.stdout
    after = {p.parent.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*/summary.json")}
    assert {k: after[k] for k in stamps} == stamps, "a finished run was run again"
    assert f"{RUNS:05d}" in after
    rows = read_rows(out)
    assert sorted(rows) == [f"{i:05d}" for i in range(RUNS + 1)]
    before = results(read_rows(campaign))
    assert all(results(rows)[k] == before[k] for k in lost)


def test_dask_cluster_gives_the_local_rows(campaign, campaign_args, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        sweep(*campaign_args, "--runs", 4, "--out", tmp_path, "--scheduler", cluster.scheduler_address)
    local = results(read_rows(campaign))
    assert results(read_rows(tmp_path)) == {k: local[k] for k in sorted(local)[:4]}


@pytest.mark.parametrize(
    "args, message",
    [
        (["--runs", "0"], "--runs"),
        (["--runs", "2", "--gains", "0.3,fast"], "--gains"),
        (["--runs", "2", "--noise-gray", "-1"], "--noise-gray"),
        (["--runs", "2", "--set", "servo.gain=0.2"], "servo.gain is drawn by the sweep"),
        (["--runs", "2", "--set", "servo.bogus=1"], "servo.bogus"),
        (["--runs", "2", "--set", "model.kind=online", "--model-axes-pct", "20"], "no model ellipsoid"),
    ],
)
def test_bad_arguments_exit_2(tmp_path, cache_dir, args, message):
    out = tmp_path / "campaign"
    r = sweep(DEFAULT_CONFIG, "--out", out, "--set", f"volume.cache_dir={cache_dir}", *args, check=False)
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert not out.exists()


def test_missing_config_and_changed_settings_exit_2(campaign, campaign_args, tmp_path):
    r = sweep(tmp_path / "none.yaml", "--runs", 2, "--out", tmp_path / "c", check=False)
    assert r.returncode == 2 and "no such config file" in r.stderr
    changed = [a if a != "3" else "4" for a in map(str, campaign_args)]
    r = sweep(*changed, "--runs", RUNS, "--out", campaign, check=False)
    assert r.returncode == 2 and "other seed" in r.stderr, r.stderr
