"""Faults: dropped frames, a shadow band, a lost object, command latency and a
killed process; the loop holds or stops cleanly and never sends a wild velocity."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import numpy as np
import pytest
import yaml

from conftest import CONFIGS
from usvs_tools import binary, read_log, read_summary
from usvs_tools.poses import rotation_from_thetau, thetau_from_rotation

EGG = CONFIGS["egg_simulation"]
VELOCITIES = ("vx", "vy", "vz", "wx", "wy", "wz")


def limits(out):
    servo = yaml.safe_load((out / "config.yaml").read_text())["servo"]
    return servo["max_linear_speed_mm_s"] * 1e-3, np.radians(servo["max_angular_speed_deg_s"])


def assert_velocities_bounded(out):
    log = read_log(out / "log.csv")
    v = np.column_stack([log[c] for c in VELOCITIES])
    assert np.isfinite(v).all()
    linear, angular = limits(out)
    assert (np.linalg.norm(v[:, :3], axis=1) <= linear * (1 + 1e-9)).all()
    assert (np.linalg.norm(v[:, 3:], axis=1) <= angular * (1 + 1e-9)).all()
    return log


@pytest.mark.parametrize("kind", ["black", "frozen"])
def test_dropped_frames_are_held_at_zero_velocity(usvs, tmp_path, kind):
    out = tmp_path / kind
    r = usvs(
        "run",
        EGG,
        "--out",
        out,
        "--no-plots",
        "--set",
        "faults.drop_period=40",
        "--set",
        "faults.drop_burst=3",
        "--set",
        f"faults.drop_kind={kind}",
    )
    summary = read_summary(out / "summary.json")
    assert r.returncode == 0, summary["message"]
    log = assert_velocities_bounded(out)
    dropped = log["frame_dropped"] == 1
    assert dropped.sum() >= 3 * (len(dropped) // 40 - 1)
    for c in VELOCITIES:
        assert (log[c][dropped] == 0).all()


def test_too_many_dropped_frames_stop_the_run(usvs, tmp_path):
    out = tmp_path / "drops"
    r = usvs(
        "run",
        EGG,
        "--out",
        out,
        "--no-plots",
        "--set",
        "faults.drop_period=30",
        "--set",
        "faults.drop_burst=10",
        "--set",
        "servo.max_held_frames=5",
    )
    assert r.returncode == 1
    summary = read_summary(out / "summary.json")
    assert summary["status"] == "frames_dropped"
    log = read_log(out / "log.csv")
    assert len(log["iter"]) == summary["iterations"] == 36
    assert all(log[c][-1] == 0 for c in VELOCITIES)


def test_shadow_band_crossing_the_object(usvs, tmp_path):
    out = tmp_path / "shadow"
    r = usvs(
        "run",
        EGG,
        "--out",
        out,
        "--no-plots",
        "--set",
        "faults.shadow_width_mm=6",
        "--set",
        "faults.shadow_db=15",
        "--set",
        "faults.shadow_speed_mm_s=4",
    )
    summary = read_summary(out / "summary.json")
    assert summary["status"] in {"converged", "object_lost"}, summary["message"]
    assert r.returncode == (0 if summary["status"] == "converged" else 1)
    log = assert_velocities_bounded(out)
    if summary["status"] == "object_lost":
        assert all(log[c][-1] == 0 for c in VELOCITIES)


@pytest.mark.parametrize(
    "start, why",
    [
        ("{position_mm: [18, 12, 3], rotation_deg: [3, -15, 0]}", "object partly out of the image"),
        # The egg's surface is at z = 10 mm: this plane passes 0.1 mm beside it, within the 1 mm
        # slice thickness, so the image holds a faint smudge (about -1 dB) but no section. (At
        # z = 9.95 mm the section, 46 mm², is segmented and the loop converges from there.)
        ("{position_mm: [0, 12, 10.1], rotation_deg: [0, 0, 0]}", "plane tangent to the object"),
    ],
)
def test_object_lost_within_one_frame(usvs, tmp_path, start, why):
    out = tmp_path / "lost"
    r = usvs("run", EGG, "--out", out, "--no-plots", "--set", f"probe.initial={start}")
    assert r.returncode == 1, why
    summary = read_summary(out / "summary.json")
    assert summary["status"] == "object_lost", why
    log = read_log(out / "log.csv")
    assert summary["iterations"] == len(log["iter"]) == 1, why
    assert all(log[c][-1] == 0 for c in VELOCITIES)


def probe_rotation_steps(log: dict[str, np.ndarray]) -> np.ndarray:
    """θu of R_{k-1}ᵀ R_k, the probe-frame rotation of each iteration's motion [rad], k ≥ 1."""
    rotations = [
        rotation_from_thetau(np.array([log["tux"][k], log["tuy"][k], log["tuz"][k]])) for k in range(len(log["iter"]))
    ]
    return np.array([thetau_from_rotation(a.T @ b) for a, b in zip(rotations[:-1], rotations[1:], strict=True)])


def test_one_frame_of_latency_still_converges(usvs, tmp_path):
    out = tmp_path / "latency"
    r = usvs("run", EGG, "--out", out, "--no-plots", "--set", "servo.latency_frames=1")
    assert r.returncode == 0, read_summary(out / "summary.json")["message"]
    assert read_summary(out / "summary.json")["dice_final_vs_desired"] >= 0.98
    # The robot executes each command one frame late: the first iteration does not move the
    # probe, and the rotation of iteration k is exp(ω_{k-1}·Δt), the command logged one row
    # earlier (the rotation of SE(3)'s exponential is exactly exp(ω·Δt)).
    log = read_log(out / "log.csv")
    initial = yaml.safe_load((out / "config.yaml").read_text())["probe"]["initial"]
    np.testing.assert_allclose([log[c][0] * 1e3 for c in ("tx", "ty", "tz")], initial["position_mm"], atol=1e-6)
    dt = 1.0 / yaml.safe_load((out / "config.yaml").read_text())["servo"]["rate_hz"]
    steps = probe_rotation_steps(log)
    omega = np.column_stack([log[c] for c in ("wx", "wy", "wz")]) * dt
    late = np.abs(steps - omega[:-1]).max()
    prompt = np.abs(steps - omega[1:]).max()
    assert late < 1e-6 < 0.1 * prompt, f"motion vs the command one frame earlier {late}, vs the same frame's {prompt}"


def test_killed_run_leaves_a_readable_log(cache_dir, tmp_path):
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [
            str(binary()),
            "run",
            str(CONFIGS["heart_exvivo"]),
            "--out",
            str(out),
            "--no-plots",
            "--set",
            f"volume.cache_dir={cache_dir}",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    log_path = out / "log.csv"
    deadline = time.time() + 60
    while time.time() < deadline and (not log_path.exists() or log_path.read_text().count("\n") < 51):
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    lines = log_path.read_text().split("\n")
    assert lines[-1] == "", "the last row is complete (ends with a newline)"
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:-1]]
    assert len(rows) >= 50
    assert all(len(row) == len(header) for row in rows)
    log = read_log(log_path)
    np.testing.assert_array_equal(log["iter"], np.arange(len(rows)))
    assert not (out / "summary.json").exists()
