"""servo.plane_search (docs/sixth_feature.md, "The plane search"): after the five features
converge, the probe sweeps the motion they leave free and goes back to the B-scan that
correlates best with the taught one; where no such B-scan is found the run says so
(plane_not_found), never converged on another plane."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import DEFAULT_CONFIG
from usvs_tools import read_log, read_summary
from usvs_tools.sweep import pose_error

NCC = ("--set", "servo.plane_search.method=ncc", "--set", "servo.max_iterations=6000")
# Seed 7's first start of the egg campaign (docs/campaigns/five_vs_six): five features alone end
# 0.9 mm and 2.0° from probe.desired, on the free motion's curve through it.
ON_THE_CURVE = (
    "--set",
    "probe.initial={position_mm: [-0.519287, 18.455561, 4.27198], rotation_deg: [5.923605, -9.767084, 3.931269]}",
)
APPROACH, SWEEP, BACK, DONE, HOP = 0, 1, 2, 3, 4
HOPS = ("--set", "servo.plane_search.mirror_hops=2")


@pytest.fixture(scope="module")
def found(usvs, tmp_path_factory):
    folder = tmp_path_factory.mktemp("plane_found")
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", folder, *NCC, *ON_THE_CURVE)
    return r, folder


def test_the_search_returns_to_the_learned_plane(found):
    r, folder = found
    assert r.returncode == 0, r.stderr
    summary = read_summary(folder / "summary.json")
    assert summary["status"] == "converged"
    assert "correlation" in summary["message"]
    mm, deg = pose_error(summary["final_pose"], summary["desired_pose"])
    assert mm < 1.0 and deg < 1.0, (mm, deg)
    assert summary["dice_final_vs_desired"] >= 0.98
    search = summary["plane_search"]
    assert search["phase"] == "done" and search["found"] is True
    assert search["best_ncc"] >= 0.3 and search["legs"] >= 1 and search["swept_mm"] > 0.1


def test_the_log_follows_the_search_phase_by_phase(found):
    _, folder = found
    log = read_log(folder / "log.csv")
    phase, ncc, sigma = log["search_phase"], log["ncc"], log["search_sigma"]
    # approach, then two passes of sweep and back (the second slower, about the first's peak), done
    assert phase[0] == APPROACH and phase[-1] == DONE
    assert not np.any(phase[np.argmax(phase != APPROACH) :] == APPROACH)
    passes = np.sum((phase[1:] == BACK) & (phase[:-1] == SWEEP))
    assert passes == 2 and np.all(phase[np.argmax(phase == DONE) :] == DONE)
    # σ is 0 until the sweep, and the last frames are at the sweep's best correlation
    assert np.all(sigma[phase == APPROACH] == 0)
    swept = phase >= SWEEP
    assert np.ptp(sigma[swept]) > 0.1e-3
    assert ncc[-1] >= 0.3 and ncc[-1] >= ncc[swept].max() - 0.05
    sweep = (phase == SWEEP) | (phase == BACK)  # the frame that turns back is logged in BACK
    best = sigma[sweep][np.argmax(ncc[sweep])]
    for side in (sigma[sweep] < best, sigma[sweep] > best):  # ρ fell by ncc_drop on both sides
        assert ncc[sweep][side].min() < ncc[sweep].max() - 0.1


def test_no_wrong_plane_is_returned_as_converged(usvs, tmp_path):
    # From the config's start the five features converge on a curve of poses that does not pass
    # through probe.desired (its mirror image in the egg's plane z' = 0 does): without the hop to
    # the mirror twin (servo.plane_search.mirror_hops, 0 by default), the sweep finds no B-scan
    # like the taught one and says so. (Over 5 mm each way: that the whole 20 mm hold none, the
    # next test's first sweep shows.)
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", tmp_path, *NCC, "--set", "servo.plane_search.range_mm=5")
    assert r.returncode == 1, r.stderr
    summary = read_summary(tmp_path / "summary.json")
    assert summary["status"] == "plane_not_found"
    assert "servo.plane_search.min_ncc" in summary["message"] and "cond(L)" in summary["message"]
    assert summary["plane_search"]["found"] is False and summary["plane_search"]["legs"] == 2
    log = read_log(tmp_path / "log.csv")
    assert log["ncc"].max() < 0.3
    assert np.all(log["vx"][-1:] == 0)  # stopped: zero velocity sent


def test_the_mirror_twin_of_where_the_five_converged_leads_to_the_plane(usvs, tmp_path):
    # The same start: after the first sweep, the probe goes to the mirror twin of where the five
    # converged in the model's plane across the elevation (MirrorTwins.h), and sweeps from there.
    # Sweeps of 12 mm each way, not the config's 20, hold the twin's plane and take 2/3 the time.
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", tmp_path, *NCC, *HOPS, "--set", "servo.max_iterations=8000",
             "--set", "servo.plane_search.range_mm=12")  # fmt: skip
    assert r.returncode == 0, r.stderr
    summary = read_summary(tmp_path / "summary.json")
    assert summary["status"] == "converged", summary["message"]
    assert summary["plane_search"]["hops"] == 1 and summary["plane_search"]["found"] is True
    mm, deg = pose_error(summary["final_pose"], summary["desired_pose"])
    assert mm < 1.0 and deg < 1.0, (mm, deg)
    assert summary["dice_final_vs_desired"] >= 0.98
    log = read_log(tmp_path / "log.csv")
    phase = log["search_phase"]
    hop = np.flatnonzero(phase == HOP)
    assert hop.size > 0 and np.all(np.diff(hop) == 1), "one hop, in one piece"
    assert phase[hop[0] - 1] == SWEEP and phase[hop[-1] + 1] == APPROACH  # after a sweep; then the five again
    first = slice(0, hop[0])  # the first sweep: its whole range each way, no B-scan like the taught one
    assert log["ncc"][first].max() < 0.3 and np.ptp(log["search_sigma"][first]) > 23e-3
    assert phase[-1] == DONE


# Seed 7's start 3 of that campaign: the five features on the current L converge on planes parallel to
# the egg's long axis, off it, whose curve of equal five features passes neither through
# probe.desired nor through its mirror twin (docs/sixth_feature.md, "Two families of planes").
FAMILY_B = (
    "--set",
    "probe.initial={position_mm: [3.044061, 5.734938, -4.945258], rotation_deg: [-10.724882, -26.092911, 6.861391]}",
)


def test_the_mean_interaction_converges_on_the_curve_through_the_plane(usvs, tmp_path):
    # L̂ = (L + L*)/2 until the five converge, on the planes through the long axis, turned about it:
    # the sweep, on the current L (S1), finds the plane from there without a hop.
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", tmp_path / "mean", *NCC, *FAMILY_B,
             "--set", "servo.interaction=mean")  # fmt: skip
    assert r.returncode == 0, r.stderr
    summary = read_summary(tmp_path / "mean" / "summary.json")
    assert summary["status"] == "converged", summary["message"]
    assert summary["plane_search"]["found"] is True and summary["plane_search"]["hops"] == 0
    mm, deg = pose_error(summary["final_pose"], summary["desired_pose"])
    assert mm < 1.0 and deg < 1.0, (mm, deg)
    # The current L from the same start: the other family, no B-scan like the taught one (5 mm
    # each way here; the whole 20 mm and both hops hold none either: docs/sixth_feature.md).
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", tmp_path / "current", *NCC, *FAMILY_B,
             "--set", "servo.plane_search.range_mm=5")  # fmt: skip
    assert r.returncode == 1, r.stderr
    assert read_summary(tmp_path / "current" / "summary.json")["status"] == "plane_not_found"


def test_off_by_default_logs_no_correlation(usvs, tmp_path):
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", tmp_path, *ON_THE_CURVE)
    assert r.returncode == 0, r.stderr
    log = read_log(tmp_path / "log.csv")
    assert np.all(np.isnan(log["ncc"])) and np.all(log["search_phase"] == APPROACH)
    summary = read_summary(tmp_path / "summary.json")
    assert "plane_search" not in summary
    mm, deg = pose_error(summary["final_pose"], summary["desired_pose"])
    assert mm > 1.0 or deg > 1.0  # five features alone stop short of the plane from this start


# Start 2: five features converge in family B there too; six, whose skew is 16-23 % off in B, in A.
START_2 = (
    "--set",
    "probe.initial={position_mm: [4.527512, 12.235762, -1.005941], rotation_deg: [3.413006, -6.529057, 2.96614]}",
)


def test_six_features_until_the_sweep_then_five_find_the_plane(usvs, tmp_path):
    r = usvs("run", DEFAULT_CONFIG, "--no-plots", "--out", tmp_path, *NCC, *START_2, "--set", "servo.features=six")
    assert r.returncode == 0, r.stderr
    summary = read_summary(tmp_path / "summary.json")
    assert summary["status"] == "converged", summary["message"]
    assert summary["plane_search"]["found"] is True and summary["plane_search"]["hops"] == 0
    mm, deg = pose_error(summary["final_pose"], summary["desired_pose"])
    assert mm < 1.0 and deg < 1.0, (mm, deg)
    log = read_log(tmp_path / "log.csv")
    start = np.argmax(log["search_phase"] == SWEEP)
    assert start > 0 and abs(log["skew"][start] - log["skew_d"][start]) < 1e-4  # the six held their tolerance
    assert "skew" in summary["feature_names"]
