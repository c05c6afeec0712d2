"""servo.features: five (default, the paper's) | six (and the skew invariant of the order-3
moments, docs/sixth_feature.md). With six, usvs features, log.csv, summary.json and the
figures carry the sixth feature by name ("skew", after l1); with five they are as before."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import DEFAULT_CONFIG
from usvs_tools import read_log, read_summary

SIX = ("--set", "servo.features=six")


def test_features_default_to_five_and_six_adds_skew_after_l1(usvs):
    five = json.loads(usvs("features").stdout)
    r = usvs("features", *SIX)
    assert r.returncode == 0, r.stderr
    six = json.loads(r.stdout)
    assert five["feature_names"] == ["xg", "yg", "alpha", "area", "l1"]
    assert six["feature_names"] == five["feature_names"] + ["skew"]
    s, s_true, L = np.array(six["s"]), np.array(six["s_true"]), np.array(six["L"])
    assert s.shape == (6,) and s_true.shape == (6,) and L.shape == (6, 6)
    np.testing.assert_array_equal(s[:5], five["s"])
    np.testing.assert_array_equal(L[:5], five["L"])
    # The egg's section at probe.desired is skewed; the measured skew is the true one to
    # segmentation accuracy, and its row has no in-plane terms (vx, vy, wz).
    assert s_true[5] > 0.002
    assert abs(s[5] - s_true[5]) < 0.1 * s_true[5]
    assert np.abs(L[5, [0, 1, 5]]).max() < 1e-8 * np.abs(L[5]).max()
    assert np.isfinite(six["cond_L"])


@pytest.mark.parametrize("value", ["seven", "5", "[five]"])
def test_bad_features_value_exits_2_naming_the_key(usvs, tmp_path, value):
    r = usvs("run", "--set", f"servo.features={value}", "--out", tmp_path / "never")
    assert r.returncode == 2
    assert "servo.features" in r.stderr and "five six" in r.stderr
    assert not (tmp_path / "never").exists()


@pytest.fixture(scope="module")
def six_run(usvs, tmp_path_factory):
    folder = tmp_path_factory.mktemp("six")
    r = usvs("run", DEFAULT_CONFIG, "--out", folder, *SIX)
    return r, folder


def test_six_feature_run_logs_and_summarises_the_sixth_feature(six_run):
    r, folder = six_run
    summary = read_summary(folder / "summary.json")
    assert summary["feature_names"] == ["xg", "yg", "alpha", "area", "l1", "skew"]
    assert len(summary["final_error"]) == 6 and len(summary["s_desired"]) == 6
    header = (folder / "log.csv").read_text().splitlines()[0].split(",")
    assert header[header.index("l1") + 1] == "skew"
    assert header[header.index("l1_d") + 1] == "skew_d"
    assert header[header.index("l1_true") + 1] == "skew_true"
    log = read_log(folder / "log.csv")
    assert np.all(log["skew_d"] == summary["s_desired"][5])
    assert (folder / "figures" / "errors.png").is_file()


def test_six_feature_run_converges_to_the_desired_section(six_run):
    r, folder = six_run
    summary = read_summary(folder / "summary.json")
    assert r.returncode == 0, f"{summary['status']}: {summary['message']}\n{r.stderr}"
    assert summary["dice_final_vs_desired"] >= 0.98
