"""The closed loop: every config converges, errors decay at the rate λ, the
outputs agree with each other, and a lost object stops the probe cleanly."""

from __future__ import annotations

import json

import av
import numpy as np
import pytest
import yaml

from conftest import CONFIGS
from usvs_tools import read_log, read_summary
from usvs_tools.analysis import first_half_decay
from usvs_tools.logs import CONTRACT_COLUMNS


@pytest.fixture(scope="module", params=sorted(CONFIGS))
def run(request, usvs, tmp_path_factory):
    """One run of each config: (name, exit status, output folder)."""
    out = tmp_path_factory.mktemp(request.param)
    r = usvs("run", CONFIGS[request.param], "--out", out)
    return request.param, r, out


def test_converges(run):
    name, r, out = run
    summary = read_summary(out / "summary.json")
    assert r.returncode == 0, f"{name}: {summary['status']}: {summary['message']}\n{r.stderr}"
    assert summary["status"] == "converged"
    assert summary["dice_final_vs_desired"] >= 0.98, name


def test_errors_decay_exponentially_at_the_gain(run):
    name, _, out = run
    log = read_log(out / "log.csv")
    config = yaml.safe_load((out / "config.yaml").read_text())
    slope, gain = first_half_decay(log, config)
    assert abs(slope + gain) <= 0.3 * gain, f"{name}: slope of log|e| {slope:.3f} 1/s, gain {gain}"


def test_outputs_agree(run):
    name, _, out = run
    log = read_log(out / "log.csv")
    summary = read_summary(out / "summary.json")
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert header[: len(CONTRACT_COLUMNS)] == CONTRACT_COLUMNS
    assert len(log["iter"]) == summary["iterations"]
    last = {k: v[-1] for k, v in log.items()}
    np.testing.assert_allclose(
        [last[c] for c in ("tx", "ty", "tz", "tux", "tuy", "tuz")], summary["final_pose"], rtol=0, atol=1e-9
    )
    final_error = [last[f] - last[f + "_d"] for f in ("xg", "yg", "alpha", "area", "l1")]
    np.testing.assert_allclose(final_error, summary["final_error"], rtol=0, atol=1e-12)
    assert summary["cond_L_desired"] > 0
    assert set(summary["timing_ms"]) >= {
        "slice",
        "preprocess",
        "contour",
        "moments",
        "interaction",
        "control",
        "iteration",
    }
    for figure in ("initial.png", "final.png", "desired.png", "errors.png", "velocities.png", "run.png"):
        assert (out / "figures" / figure).stat().st_size > 1000, figure
    # config.yaml is the configuration used, loadable as it is.
    assert yaml.safe_load((out / "config.yaml").read_text())["servo"]["gain"] > 0
    assert not summary["warnings"], summary["warnings"]


def test_config_yaml_reproduces_the_run(run, usvs, tmp_path):
    name, _, out = run
    again = tmp_path / "again"
    r = usvs("run", out / "config.yaml", "--out", again)
    assert r.returncode == 0, r.stderr
    assert (again / "log.csv").read_text() == (out / "log.csv").read_text()


def test_object_out_of_the_image_is_lost_with_zero_velocity(usvs, tmp_path):
    out = tmp_path / "lost"
    # 20 mm in elevation from the egg's centre (c = 10 mm), inside the volume: the plane misses the object.
    r = usvs("run", CONFIGS["egg_simulation"], "--out", out, "--set", "probe.initial.position_mm=[0, 12, 20]")
    assert r.returncode == 1
    summary = read_summary(out / "summary.json")
    assert summary["status"] == "object_lost"
    log = read_log(out / "log.csv")
    assert len(log["iter"]) == summary["iterations"] >= 1
    assert all(log[c][-1] == 0.0 for c in ("vx", "vy", "vz", "wx", "wy", "wz"))
    assert json.loads((out / "summary.json").read_text())["final_pose"] == pytest.approx(
        [0, 0.012, 0.020, *summary["initial_pose"][3:]], abs=1e-12
    )


def test_video_of_the_run(usvs, tmp_path):
    """FFmpeg (PyAV) reads the video: one Motion-JPEG frame per iteration, of the B-scan's size,
    at the loop's rate, the contours drawn in colour on the grey B-scan."""
    video = tmp_path / "run.avi"
    r = usvs("run", CONFIGS["ellipsoid_exact"], "--out", tmp_path / "out", "--no-plots", "--video", video)
    assert r.returncode == 0, r.stderr
    config = yaml.safe_load((tmp_path / "out" / "config.yaml").read_text())
    with av.open(str(video)) as container:
        stream = container.streams.video[0]
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(stream)]
        assert stream.codec_context.name == "mjpeg"
        assert stream.average_rate is not None
        assert float(stream.average_rate) == pytest.approx(config["servo"]["rate_hz"])
    assert len(frames) == read_summary(tmp_path / "out" / "summary.json")["iterations"]
    assert frames[0].shape == (config["image"]["height_px"], config["image"]["width_px"], 3)
    red, green = frames[0][..., 0].astype(int), frames[0][..., 1].astype(int)
    assert np.count_nonzero(red - green > 100) > 50 and np.count_nonzero(green - red > 100) > 50


def test_video_in_a_missing_folder_is_bad_input(usvs, tmp_path):
    r = usvs("run", CONFIGS["ellipsoid_exact"], "--out", tmp_path / "out", "--video", tmp_path / "no" / "run.avi")
    assert r.returncode == 2 and "--video" in r.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("seed", ["[100, 150]", "[117, 138, 50]"])
def test_teaching_from_a_users_seed_learns_the_same_features(run, usvs, tmp_path, seed):
    """contour.teach_seed_px: a click on the desired B-scan (a point, its radius estimated, or
    a circle) learns the same s* as the automatic initial circle, and the run converges."""
    name, _, out = run
    if name != "egg_simulation":
        pytest.skip("one config is enough")
    seeded = tmp_path / "seeded"
    r = usvs("run", CONFIGS[name], "--out", seeded, "--no-plots", "--set", f"contour.teach_seed_px={seed}")
    assert r.returncode == 0, r.stderr
    automatic, from_seed = read_log(out / "log.csv"), read_log(seeded / "log.csv")
    for feature, tolerance in (("xg_d", 0.05e-3), ("yg_d", 0.05e-3), ("area_d", 0.002), ("l1_d", 0.05e-3)):
        scale = automatic[feature][0] if feature == "area_d" else 1.0
        assert abs(from_seed[feature][0] - automatic[feature][0]) <= tolerance * scale, feature
    assert yaml.safe_load((seeded / "config.yaml").read_text())["contour"]["teach_seed_px"] == yaml.safe_load(seed)


def test_a_seed_off_the_object_is_bad_input_naming_the_key(usvs, tmp_path):
    r = usvs("run", CONFIGS["egg_simulation"], "--out", tmp_path / "x", "--set", "contour.teach_seed_px=[20, 20]")
    assert r.returncode == 2
    assert "contour.teach_seed_px" in r.stderr
    assert not (tmp_path / "x").exists()
