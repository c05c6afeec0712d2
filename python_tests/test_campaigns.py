"""The model comparison tool: its cells are sweeps of the same starts, and
its table counts successes with each scene's rule. One real cell of two short runs."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest

from usvs_tools import campaigns, sweep


def write_rows(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=sweep.COLUMNS, restval="")
        w.writeheader()
        w.writerows(rows)


def row(status, dice, time_s):
    return {
        "run_id": "0",
        "status": status,
        "dice_final_vs_desired": str(dice),
        "converged_time_s": "" if time_s is None else str(time_s),
    }


def test_table_counts_successes_with_each_scenes_rule(tmp_path):
    runs = [row("converged", 0.99, 10.0), row("converged", 0.90, 20.0), row("object_lost", 0.1, None)]
    write_rows(campaigns.cell_dir(tmp_path, "egg_simulation", "own") / "runs.csv", runs)
    write_rows(campaigns.cell_dir(tmp_path, "heart_exvivo", "online") / "runs.csv", runs)
    text = campaigns.table(
        tmp_path, [("egg_simulation", "own"), ("heart_exvivo", "online"), ("ellipsoid_exact", "wrong")], "abc123"
    )
    lines = text.splitlines()
    egg = next(line for line in lines if line.startswith("| egg |"))
    heart = next(line for line in lines if line.startswith("| lobed heart |"))
    # The egg needs Dice >= 0.98: one success; the heart only needs convergence: two.
    assert "1/3 = 33.3 %" in egg and "1 object_lost" in egg and "1 Dice < 0.98" in egg
    assert "2/3 = 66.7 %" in heart and "no model: online normals" in heart
    assert "15.0 s" in egg  # median convergence time of the converged runs
    assert not any(line.startswith("| ellipsoid |") for line in lines)  # a cell that has not run
    assert "commit abc123" in text


def test_table_names_each_cells_commit(tmp_path):
    runs = [row("converged", 0.99, 10.0)]
    for scene, model in (("egg_simulation", "own"), ("egg_simulation", "online"), ("heart_exvivo", "online")):
        write_rows(campaigns.cell_dir(tmp_path, scene, model) / "runs.csv", runs)
    cells = [("egg_simulation", "own"), ("egg_simulation", "online"), ("heart_exvivo", "online")]
    assert "Measured with usvs at commit abc123." in campaigns.table(tmp_path, cells, "abc123")
    campaigns.record_commit(tmp_path, "egg_simulation", "online", "def456")
    campaigns.record_commit(tmp_path, "heart_exvivo", "online", "def456")
    campaigns.record_commit(tmp_path, "heart_exvivo", "online", "0a1b2c")  # resumed by another build
    campaigns.record_commit(tmp_path, "heart_exvivo", "online", "0a1b2c")  # recorded once
    text = campaigns.table(tmp_path, cells, "abc123")
    assert (
        "Measured with usvs at commit abc123 (egg own); def456 (egg online); def456 + 0a1b2c (lobed heart online)."
    ) in text


def test_cells_share_the_seed_and_differ_only_in_the_model(tmp_path):
    own = campaigns.sweep_args("egg_simulation", "own", 5, 7, tmp_path, ["--workers", "1"], tmp_path)
    wrong = campaigns.sweep_args("egg_simulation", "wrong", 5, 7, tmp_path, ["--workers", "1"], tmp_path)
    executor = ["--workers", "1"]
    assert own[-2:] == wrong[-2:] == executor
    out = own.index("--out") + 1
    assert (own[out], wrong[out]) == (
        str(tmp_path / "egg_simulation" / "own"),
        str(tmp_path / "egg_simulation" / "wrong"),
    )
    del own[out], wrong[out]
    assert wrong[:-2] == own[:-2] + list(campaigns.WRONG_MODEL)
    assert own[own.index("--seed") + 1] == wrong[wrong.index("--seed") + 1] == "7"


@pytest.mark.parametrize("only", ["egg_simulation:exact", "liver:own", "egg_simulation"])
def test_bad_cells_exit_2(only, tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "usvs_tools.campaigns", "--out", str(tmp_path), "--only", only],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert r.returncode == 2 and "SCENE:MODEL" in r.stderr


def test_one_cell_runs_and_writes_its_table(tmp_path, cache_dir):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "usvs_tools.campaigns",
            "--out",
            str(tmp_path),
            "--runs",
            "2",
            "--workers",
            "2",
            "--only",
            "ellipsoid_exact:own",
            "--cache-dir",
            str(cache_dir),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    rows = sweep.read_rows(tmp_path / "ellipsoid_exact" / "own" / "runs.csv")
    assert len(rows) == 2 and all(row["status"] for row in rows)
    table = (tmp_path / "table.md").read_text()
    assert "| ellipsoid | exact ellipsoid | " in table
