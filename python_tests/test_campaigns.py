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
    assert "| 15.0 / 20.0 s |" in egg  # median convergence time of the converged runs
    assert not any(line.startswith("| ellipsoid |") for line in lines)  # a cell that has not run
    assert "commit abc123" in text


def test_table_names_each_cells_commit(tmp_path):
    runs = [row("converged", 0.99, 10.0)]
    for scene, model in (("egg_simulation", "own"), ("egg_simulation", "online"), ("heart_exvivo", "online")):
        write_rows(campaigns.cell_dir(tmp_path, scene, model) / "runs.csv", runs)
    cells = [("egg_simulation", "own"), ("egg_simulation", "online"), ("heart_exvivo", "online")]
    assert "Measured with usvs at commit abc123." in campaigns.table(tmp_path, cells, "abc123")
    campaigns.record_commit(tmp_path, campaigns.Cell("egg_simulation", "online"), "def456")
    campaigns.record_commit(tmp_path, campaigns.Cell("heart_exvivo", "online"), "def456")
    campaigns.record_commit(tmp_path, campaigns.Cell("heart_exvivo", "online"), "0a1b2c")  # resumed by another build
    campaigns.record_commit(tmp_path, campaigns.Cell("heart_exvivo", "online"), "0a1b2c")  # recorded once
    text = campaigns.table(tmp_path, cells, "abc123")
    assert (
        "Measured with usvs at commit abc123 (egg own); def456 (egg online); def456 + 0a1b2c (lobed heart online)."
    ) in text


def test_cells_share_the_seed_and_differ_only_in_the_model(tmp_path):
    own = campaigns.sweep_args(campaigns.Cell("egg_simulation", "own"), 5, 7, tmp_path, ["--workers", "1"], tmp_path)
    wrong = campaigns.sweep_args(
        campaigns.Cell("egg_simulation", "wrong"), 5, 7, tmp_path, ["--workers", "1"], tmp_path
    )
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


@pytest.mark.parametrize(
    ("scene", "model", "features", "folder", "extra"),
    [
        ("heart_exvivo", "wrong", "six", "wrong_six", ["--set", "servo.features=six"]),
        (
            "egg_simulation",
            "own",
            "search",
            "own_search",
            [
                "--set",
                "servo.plane_search.method=ncc",
                "--set",
                "servo.plane_search.mirror_hops=2",
                "--set",
                "servo.max_iterations=20000",
            ],
        ),
    ],
)
def test_feature_set_cells_differ_from_five_only_in_their_sets_and_folder(
    tmp_path, scene, model, features, folder, extra
):
    five = campaigns.sweep_args(campaigns.Cell(scene, model), 5, 7, tmp_path, ["--workers", "1"], tmp_path)
    other = campaigns.sweep_args(campaigns.Cell(scene, model, features), 5, 7, tmp_path, ["--workers", "1"], tmp_path)
    out = five.index("--out") + 1
    assert other[out] == str(tmp_path / scene / folder)
    del five[out], other[out]
    assert other == five[:-2] + extra + five[-2:]


def test_search_cells_are_named_in_the_tables():
    assert campaigns.FEATURES["search"].label == "five + plane search"
    assert campaigns.FEATURES["search_six"].label == "six + plane search over 60 mm"


@pytest.mark.parametrize(
    ("features", "extra"),
    [
        ("search_mean", ["--set", "servo.interaction=mean"]),
        ("search_secant", ["--set", "servo.plane_search.secant_gain=0.3"]),
        ("search_six", ["--set", "servo.features=six", "--set", "servo.plane_search.range_mm=60"]),
        (
            "search_six_secant",
            [
                "--set",
                "servo.features=six",
                "--set",
                "servo.plane_search.range_mm=60",
                "--set",
                "servo.plane_search.secant_gain=0.3",
            ],
        ),
        (
            "search_six_refined",
            ["--set", "servo.features=six", "--set", "servo.plane_search.range_mm=60", "--set", "model.kind=refined"],
        ),
        (
            "search_six_refined_secant",
            [
                "--set",
                "servo.features=six",
                "--set",
                "servo.plane_search.range_mm=60",
                "--set",
                "model.kind=refined",
                "--set",
                "servo.plane_search.secant_gain=0.3",
            ],
        ),
    ],
)
def test_the_search_after_mean_or_six_adds_its_sets_to_the_search(tmp_path, features, extra):
    search = campaigns.sweep_args(campaigns.Cell("egg_simulation", "own", "search"), 5, 7, tmp_path, [], tmp_path)
    other = campaigns.sweep_args(campaigns.Cell("egg_simulation", "own", features), 5, 7, tmp_path, [], tmp_path)
    out = search.index("--out") + 1
    assert other[out] == str(tmp_path / "egg_simulation" / f"own_{features}")
    del search[out], other[out]
    assert other == [*search, *extra]  # the cell's sets come last (no executor arguments here)


def test_only_takes_each_feature_set_or_the_one_named():
    both = campaigns._cells("egg_simulation:own,heart_exvivo:online:six", ["five", "six"])
    assert both == [
        ("egg_simulation", "own", "five"),
        ("egg_simulation", "own", "six"),
        ("heart_exvivo", "online", "six"),
    ]
    assert len(campaigns._cells(None, ["six"])) == len(campaigns.SCENES) * len(campaigns.MODELS)


def pose_row(status, dice, pose_mm, pose_deg):
    return {**row(status, dice, 10.0), "final_pose_error_mm": str(pose_mm), "final_pose_error_deg": str(pose_deg)}


def test_table_counts_the_runs_at_the_learned_plane(tmp_path):
    runs = [
        pose_row("converged", 0.99, 0.4, 0.3),  # at the plane
        pose_row("converged", 0.99, 1.5, 0.3),  # too far
        pose_row("converged", 0.99, 0.4, 1.2),  # turned too much
        pose_row("converged", 0.95, 0.4, 0.3),  # the heart's success, but not its plane: Dice < 0.98
        pose_row("max_iterations", 0.99, 0.1, 0.1),  # never converged
    ]
    write_rows(campaigns.cell_dir(tmp_path, "heart_exvivo", "own", "six") / "runs.csv", runs)
    text = campaigns.table(tmp_path, [("heart_exvivo", "own", "six")], "abc123")
    heart = next(line for line in text.splitlines() if line.startswith("| lobed heart |"))
    cells = [c.strip() for c in heart.split("|")]
    assert cells[3] == "six" and cells[4] == "4/5 = 80.0 %" and cells[5] == "1/5 = 20.0 %"
    assert cells[6] == "0.40 / 1.50 mm, 0.30 / 1.20°"


def test_campaigns_from_before_the_pose_errors_are_tabulated_without_them(tmp_path):
    path = campaigns.cell_dir(tmp_path, "egg_simulation", "own") / "runs.csv"
    path.parent.mkdir(parents=True)
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=sweep.FORMER_COLUMNS, restval="")
        w.writeheader()
        w.writerow(row("converged", 0.99, 10.0))
    line = next(x for x in campaigns.table(tmp_path, [("egg_simulation", "own")], "abc").splitlines() if "| egg |" in x)
    assert "| 1/1 = 100.0 % | — | — |" in line
    with pytest.raises(sweep.UsageError, match="header differs"):
        sweep.read_rows(path, extending=True)


def started(run_id, status, x_mm="1.5"):
    return {**row(status, 0.99, 10.0), "run_id": run_id, "seed": "7", "initial_x_mm": x_mm}


def test_against_compares_the_starts_both_builds_ran(tmp_path):
    base, now = tmp_path / "base", tmp_path / "now"
    # Baseline: 4 of 5 starts succeed; now: 2 of the 4 starts both ran (the fifth has not run).
    write_rows(
        campaigns.cell_dir(base, "egg_simulation", "own") / "runs.csv",
        [started(str(i), "converged" if i < 4 else "object_lost") for i in range(5)],
    )
    write_rows(
        campaigns.cell_dir(now, "egg_simulation", "own") / "runs.csv",
        [started(str(i), "converged" if i < 2 else "max_iterations") for i in range(4)],
    )
    # The ellipsoid's cell: the same 1 of 2 successes; a cell only one side ran is left out.
    for out in (base, now):
        write_rows(
            campaigns.cell_dir(out, "ellipsoid_exact", "wrong") / "runs.csv",
            [started("0", "converged"), started("1", "object_lost")],
        )
    write_rows(campaigns.cell_dir(now, "heart_exvivo", "online") / "runs.csv", [started("0", "converged")])
    campaigns.record_commit(base, campaigns.Cell("egg_simulation", "own"), "old1")
    campaigns.record_commit(now, campaigns.Cell("egg_simulation", "own"), "new2")
    cells = [("egg_simulation", "own"), ("ellipsoid_exact", "wrong"), ("heart_exvivo", "online")]
    lines = campaigns.against_table(now, base, cells).splitlines()
    egg = next(line for line in lines if line.startswith("| egg |"))
    ellipsoid = next(line for line in lines if line.startswith("| ellipsoid |"))
    assert "| 4 | 100.0 % (old1) | 50.0 % (new2) | -50.0 | **yes** |" in egg, egg
    assert "| 2 | 50.0 % (?) | 50.0 % (?) | +0.0 | no |" in ellipsoid, ellipsoid
    assert not any(line.startswith("| lobed heart |") for line in lines)


def test_against_refuses_runs_that_started_elsewhere(tmp_path):
    base, now = tmp_path / "base", tmp_path / "now"
    write_rows(campaigns.cell_dir(base, "egg_simulation", "own") / "runs.csv", [started("0", "converged", "1.5")])
    write_rows(campaigns.cell_dir(now, "egg_simulation", "own") / "runs.csv", [started("0", "converged", "2.5")])
    with pytest.raises(sweep.UsageError, match="run 0 started elsewhere"):
        campaigns.against_table(now, base, [("egg_simulation", "own")])


@pytest.mark.parametrize(
    "only",
    ["egg_simulation:exact", "liver:own", "egg_simulation", "egg_simulation:own:seven", "heart_exvivo:own:six:x"],
)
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
