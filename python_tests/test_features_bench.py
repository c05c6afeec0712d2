"""usvs features and usvs bench print the JSON of the contract."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from conftest import DEFAULT_CONFIG
from usvs_tools import cli


def test_features_at_the_desired_pose(usvs):
    r = usvs("features")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    s, s_true, L = np.array(j["s"]), np.array(j["s_true"]), np.array(j["L"])
    assert s.shape == (5,) and s_true.shape == (5,) and L.shape == (5, 6)
    # The measured section is the true one, to segmentation accuracy.
    assert abs(s[0] - s_true[0]) < 0.2e-3 and abs(s[1] - s_true[1]) < 0.2e-3
    assert abs(s[3] / s_true[3] - 1) < 0.03
    # The in-plane block of the paper's eq. (3).
    np.testing.assert_allclose(L[0, [0, 1, 5]], [-1, 0, s[1]], atol=1e-9)
    np.testing.assert_allclose(L[1, [0, 1, 5]], [0, -1, -s[0]], atol=1e-9)
    np.testing.assert_allclose(L[2, [0, 1, 5]], [0, 0, -1], atol=1e-9)
    assert 1 < j["cond_L"] < 1e5


def test_features_where_the_plane_misses_the_object(usvs):
    r = usvs("features", "--pose", "0,12,40,0,0,0")
    assert r.returncode == 1
    j = json.loads(r.stdout)
    assert j["s"] is None and j["s_true"] is None and j["L"] is None


def test_bench_prints_every_field(usvs):
    r = usvs("bench", DEFAULT_CONFIG, "--iterations", "30", "--skip-build")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    for stage in ("slice", "preprocess", "contour", "moments", "interaction", "control", "iteration"):
        assert j["stages"][stage]["median_ms"] > 0 and j["stages"][stage]["p95_ms"] >= j["stages"][stage]["median_ms"]
    assert j["iterations"] == 30 and j["image_px"] == [256, 256]
    assert j["peak_rss_mb"] > 0 and j["volume_load_s"] > 0 and j["volume_build_s"] is None
    assert j["contour"]["harmonics"] == 8 and j["contour"]["samples"] == 64
    assert 1 <= j["contour"]["steps_median"] <= j["contour"]["steps_p95"], j["contour"]
    # A frame's segmentation, preprocess + contour frame by frame: at least either stage.
    tracking, stages = j["tracking"], j["stages"]
    assert tracking["median_ms"] >= max(stages["preprocess"]["median_ms"], stages["contour"]["median_ms"]), j
    assert tracking["p95_ms"] >= tracking["median_ms"]
    seed, far = j["cold_start"]["seed"], j["cold_start"]["far"]
    for c in (seed, far):
        assert c["count"] == 200 and c["failures"] == 0, c
        assert 0 < c["median_ms"] <= c["p95_ms"] and c["steps_median"] >= 1, c
    # The far circle: 1.75 times the section's equivalent radius, the seed 0.8 times an edge's.
    assert far["circle_px"][2] > 1.75 * seed["circle_px"][2], (seed, far)


def markdown_table(text, heading):
    """The first table after the line '## heading': its header cells and its rows of cells."""
    lines = text.split("## " + heading + "\n", 1)[1].splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("|"))
    table = []
    for line in lines[first:]:
        if not line.startswith("|"):
            break
        table.append([c.strip() for c in line.strip("|").split("|")])
    assert set(table[1]) == {"---"}, table[1]
    return table[0], table[2:]


def test_bench_report_quick(tmp_path, cache_dir):
    """bench/run_all.py --quick writes the report: the machine, the stage table and a
    well-formed scaling table (one row per case, every time a positive number)."""
    out = tmp_path / "RESULTS.md"
    r = subprocess.run(
        [
            sys.executable,
            str(cli.SOURCE_ROOT / "bench" / "run_all.py"),
            "--usvs",
            str(cli.binary()),
            "--quick",
            "--no-segmentation",
            "--cache",
            str(cache_dir),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        stdin=subprocess.DEVNULL,
    )
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    for fact in (
        "| CPU |",
        "| cores |",
        "| git commit |",
        "| idle |",
        "memory bandwidth",
        "Against the paper's budget",
    ):
        assert fact in text, fact

    header, rows = markdown_table(text, "One iteration, stage by stage")
    assert header[:3] == ["stage", "median ms", "p95 ms"]
    stages = {row[0]: (float(row[1]), float(row[2])) for row in rows}
    assert list(stages) == [
        "slice",
        "preprocess",
        "contour",
        "moments",
        "interaction",
        "control",
        "logging",
        "iteration",
    ]
    assert all(0 < median <= p95 for median, p95 in stages.values()), stages

    header, rows = markdown_table(text, "Scaling")
    assert header == [
        "image",
        "h",
        "N",
        "slice ms",
        "preprocess ms",
        "contour ms",
        "steps",
        "µs per step",
        "iteration ms",
        "inside 40 ms",
        "status",
    ]
    assert all(len(row) == len(header) for row in rows), rows
    # --quick: two image sizes, two harmonics, two sample counts.
    assert [row[0] for row in rows[:2]] == ["128²", "256²"] and len(rows) == 6, rows
    assert [int(row[1]) for row in rows[2:4]] == [4, 8] and [int(row[2]) for row in rows[4:]] == [32, 64], rows
    for row in rows:
        assert all(float(row[i]) > 0 for i in (3, 4, 5, 7, 8)), row
        assert int(row[6]) >= 1 and row[10] == "max_iterations", row
    assert "How it grows" in text

    header, rows = markdown_table(text, "The contour against its speed targets")
    assert header == ["contour", "measure", "image", "median ms", "target ms", "met"], header
    measures = [
        ("tracking update", "256²"),
        ("tracking update", "1024²"),
        ("cold start from a seed", "256²"),
        ("cold start from a far circle", "256²"),
    ]
    # The config's contour, then real_bmode.yaml's on the same scene.
    configs = ["egg_simulation.yaml", "segment/real_bmode.yaml's contour"]
    assert [(row[0], row[1].split(" (")[0], row[2]) for row in rows] == [
        (config, *measure) for config in configs for measure in measures
    ], rows
    for first in (0, 4):
        assert rows[first + 1][3] == "not measured (--quick)", rows
        for row in (rows[first], rows[first + 2]):
            assert float(row[3]) > 0 and row[5] == ("yes" if float(row[3]) <= float(row[4].lstrip("≤ ")) else "**no**")

    # --quick: the OpenIGTLink latency at 256² only; every figure a positive time.
    header, rows = markdown_table(text, "OpenIGTLink latency")
    assert header[0] == "image" and [row[0] for row in rows] == ["256²"], rows
    figures = [float(f) for cell in rows[0][1:5] for f in cell.split(" / ")]  # iteration to round trip [ms]
    assert len(figures) == 7 and all(f > 0 for f in figures), rows

    # The slice's traffic model: at probe.desired the whole B-scan lies in the volume, so it
    # requests 8 voxel bytes per pixel; the distinct lines it falls in are at least its pixels' bytes.
    header, rows = markdown_table(text, "What bounds each stage")
    assert header[:3] == ["image", "MB requested", "MB from memory"], header
    for row in rows:
        pixels = int(row[0].rstrip("²")) ** 2
        assert float(row[1]) == round(8 * pixels / 1e6, 2) and float(row[2]) >= pixels / 1e6, row
