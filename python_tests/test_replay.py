"""`usvs replay` (docs/replay.md): segmentation, features and cond(L) along a recorded tracked
sequence, the probe still. A sweep sliced from the egg's volume at known poses against `usvs
features` at those poses; the real liver sweep replayed to its end; bad inputs refused."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from conftest import DEFAULT_CONFIG, LIVER, LIVER_CONFIG, LIVER_FRAMES, LIVER_SEED, needs_liver
from usvs_tools import cli
from usvs_tools.imf_sweep import FRAME_PERIOD_S, PIXEL_MM, read_sweep, write_plus_sequence
from usvs_tools.logs import CONTRACT_COLUMNS, read_log, read_summary
from usvs_tools.poses import ProbePose, rotation_from_thetau

NO_NOISE = ["--set", "ultrasound.frame_noise_gray=0"]
FEATURES = ("xg", "yg", "alpha", "area", "l1")


def image_to_reference(pose: ProbePose, pixel_mm: float, width: int) -> np.ndarray:
    """rMi [mm] of a B-scan taken at pose: pixel (u, v) at x = (u − u0)·s, y = v·s (method.md)."""
    R = rotation_from_thetau(np.radians(pose.rotation_deg))
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = R[:, 0] * pixel_mm, R[:, 1] * pixel_mm, R[:, 2]
    m[:3, 3] = np.asarray(pose.position_mm) - R[:, 0] * (width - 1) / 2 * pixel_mm
    return m


def egg_poses(count: int) -> list[ProbePose]:
    """A straight path through the egg: the desired pose moved −2 to +2 mm along its normal."""
    d = yaml.safe_load(DEFAULT_CONFIG.read_text())["probe"]["desired"]
    normal = rotation_from_thetau(np.radians(d["rotation_deg"]))[:, 2]
    return [
        ProbePose(tuple((np.asarray(d["position_mm"], float) + dz * normal).tolist()), tuple(d["rotation_deg"]))
        for dz in np.linspace(-2.0, 2.0, count)
    ]


def egg_sweep(usvs: Callable[..., cli.UsvsResult], folder: Path, poses: list[ProbePose], status: list[str]) -> Path:
    """The egg's B-scans at poses (`usvs slice`, frame k as frame{k}.png in folder) written as a PLUS
    sequence, with their image-to-reference matrices and transform statuses."""
    pixel_mm = yaml.safe_load(DEFAULT_CONFIG.read_text())["image"]["pixel_mm"]
    frames = []
    for k, pose in enumerate(poses):
        png = folder / f"frame{k}.png"
        r = usvs("slice", DEFAULT_CONFIG, "--pose", pose.as_argument(), "--no-noise", "--out", png)
        assert r.returncode == 0, r.stderr
        frames.append(np.asarray(Image.open(png)))
    width = frames[0].shape[1]
    sequence = folder / "egg.seq.mha"
    rMi = np.stack([image_to_reference(p, pixel_mm, width) for p in poses])
    write_plus_sequence(sequence, np.stack(frames), rMi, status)
    return sequence


def test_replay_of_a_sliced_sweep_logs_the_features_usvs_features_measures_at_its_poses(usvs, tmp_path):
    poses = egg_poses(7)
    status = ["OK", "OK", "INVALID", "OK", "OK", "OK", "OK"]
    sequence = egg_sweep(usvs, tmp_path, poses, status)

    out = tmp_path / "replay"
    r = usvs("replay", sequence, DEFAULT_CONFIG, *NO_NOISE, "--out", out)
    assert r.returncode == 0, r.stderr
    summary = read_summary(out / "summary.json")
    assert summary["status"] == "end_of_sequence", summary["message"]
    assert (summary["frames_total"], summary["frames_valid"], summary["frames_skipped"]) == (7, 6, 1)
    assert summary["frames_measured"] == 6
    log = read_log(out / "log.csv")
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert header[: len(CONTRACT_COLUMNS)] == CONTRACT_COLUMNS
    valid = [k for k, s in enumerate(status) if s == "OK"]
    assert len(log["iter"]) == len(valid)
    for name in ("vx", "vy", "vz", "wx", "wy", "wz"):
        assert np.all(log[name] == 0), name
    np.testing.assert_allclose(log["time_s"], [FRAME_PERIOD_S * k for k in valid], atol=1e-9)
    commands = np.genfromtxt(out / "commands.csv", delimiter=",", names=True)
    assert len(commands) == len(valid)
    assert np.abs(commands["vz"]).max() > 0  # the controller would have moved the probe back along z
    for row, k in enumerate(valid):
        f = usvs("features", DEFAULT_CONFIG, *NO_NOISE, "--pose", poses[k].as_argument())
        assert f.returncode == 0, f.stderr
        measured = json.loads(f.stdout)
        s = dict(zip(FEATURES, measured["s"], strict=True))
        # The replay's contour starts from the previous frame's, `features` from the automatic circle.
        assert log["xg"][row] == pytest.approx(s["xg"], abs=5e-5), k
        assert log["yg"][row] == pytest.approx(s["yg"], abs=5e-5), k
        assert log["alpha"][row] == pytest.approx(s["alpha"], abs=0.01), k
        assert log["area"][row] == pytest.approx(s["area"], rel=0.01), k
        assert log["l1"][row] == pytest.approx(s["l1"], rel=0.01), k
        # L from the ellipsoid model's normals at the frame's pose; cond(L) (in the thousands here)
        # moves with the contour's small differences.
        assert log["cond_L"][row] == pytest.approx(measured["cond_L"], rel=0.1), k
        # The pose back from the image-to-reference matrix: the frame's, exactly.
        pose = poses[k]
        np.testing.assert_allclose(
            [log["tx"][row], log["ty"][row], log["tz"][row]], 1e-3 * np.asarray(pose.position_mm), atol=1e-9
        )
        np.testing.assert_allclose(
            [log["tux"][row], log["tuy"][row], log["tuz"][row]], np.radians(pose.rotation_deg), atol=1e-8
        )


def test_replay_learns_s_star_from_a_saved_desired_bscan(usvs, tmp_path):
    # The desired B-scan is the middle frame's: s* is what the replay measures there, and the
    # first frame's error is the path's 2 mm offset, not zero.
    poses = egg_poses(5)
    sequence = egg_sweep(usvs, tmp_path, poses, ["OK"] * 5)
    out = tmp_path / "replay"
    desired = f"servo.desired_image={tmp_path / 'frame2.png'}"
    r = usvs("replay", sequence, DEFAULT_CONFIG, *NO_NOISE, "--set", desired, "--out", out)
    assert r.returncode == 0, r.stderr
    log = read_log(out / "log.csv")
    assert len(log["iter"]) == 5
    # The contours of the teaching and of the replay start from different circles (as in `features`).
    for name, tolerance in {"xg": 5e-5, "yg": 5e-5, "alpha": 0.01}.items():
        assert log[f"{name}_d"][0] == pytest.approx(log[name][2], abs=tolerance), name
    for name in ("area", "l1"):
        assert log[f"{name}_d"][0] == pytest.approx(log[name][2], rel=0.01), name
    assert abs(log["area"][0] - log["area_d"][0]) > 0.02 * log["area_d"][0]
    assert read_summary(out / "summary.json")["desired_pose"][:3] == pytest.approx(
        [log["tx"][0], log["ty"][0], log["tz"][0]]
    )


@needs_liver
def test_replay_of_the_liver_sweep_tracks_the_vessel_to_the_end(usvs, tmp_path):
    frames, rMi = read_sweep(LIVER)
    first, last = LIVER_FRAMES
    status = ["OK" if first <= k <= last else "INVALID" for k in range(len(frames))]
    sequence = tmp_path / "liver.seq.mha"
    write_plus_sequence(sequence, frames, rMi, status)
    out = tmp_path / "replay"
    seed = "[" + ", ".join(str(x) for x in LIVER_SEED) + "]"
    r = usvs("replay", sequence, LIVER_CONFIG, "--set", f"contour.teach_seed_px={seed}", "--out", out)
    assert r.returncode == 0, r.stderr
    summary = read_summary(out / "summary.json")
    count = last - first + 1
    assert summary["status"] == "end_of_sequence", summary["message"]
    assert (summary["frames_valid"], summary["frames_skipped"]) == (count, len(frames) - count)
    assert summary["frames_measured"] == count
    log = read_log(out / "log.csv")
    assert len(log["iter"]) == count
    assert np.all(log["contour_ok"] == 1)
    for name in ("vx", "vy", "vz", "wx", "wy", "wz"):
        assert np.all(log[name] == 0), name
    np.testing.assert_allclose(log["time_s"], FRAME_PERIOD_S * np.arange(first, last + 1), atol=1e-9)
    # The vessel's centroid near the seed (probe frame: x = (u − u0)·s, y = v·s), then moving
    # smoothly along the sweep, its section changing by less than a third.
    s = PIXEL_MM * 1e-3
    u, v, _ = LIVER_SEED
    assert abs(log["xg"][0] - (u - (frames.shape[2] - 1) / 2) * s) < 3e-3
    assert abs(log["yg"][0] - v * s) < 3e-3
    assert np.abs(np.diff(log["xg"])).max() < 1e-3 and np.abs(np.diff(log["yg"])).max() < 1e-3
    assert np.all(np.abs(log["area"] / log["area"][0] - 1) < 0.3), log["area"]
    assert np.all(np.isfinite(log["cond_L"]))


def bad_sequences(tmp_path: Path) -> dict[str, tuple[Path, list[str], list[str]]]:
    """Case → (sequence, extra arguments, what the message must name)."""
    frames = np.full((3, 16, 20), 100, dtype=np.uint8)
    rMi = np.stack([np.array([[0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0.5 * k], [0, 0, 0, 1]]) for k in range(3)])
    good = tmp_path / "good.seq.mha"
    write_plus_sequence(good, frames, rMi, ["OK"] * 3)
    invalid = tmp_path / "invalid.seq.mha"
    write_plus_sequence(invalid, frames, rMi, ["INVALID"] * 3)
    text = tmp_path / "text.seq.mha"
    text.write_text("not a sequence\n")
    oblong = tmp_path / "oblong.seq.mha"
    rMi_oblong = rMi.copy()
    rMi_oblong[:, 1, 1] = 0.6
    write_plus_sequence(oblong, frames, rMi_oblong, ["OK"] * 3)
    return {
        "missing": (tmp_path / "none.seq.mha", [], ["none.seq.mha"]),
        "not_a_sequence": (text, [], ["text.seq.mha"]),
        "no_valid_frame": (invalid, [], ["invalid.seq.mha", "none among 3 frames"]),
        "oblong_pixels": (oblong, [], ["oblong.seq.mha: Seq_Frame0000_ImageToReferenceTransform", "square pixels"]),
        "bad_config_key": (good, ["--set", "servo.gian=0.1"], ["servo.gian"]),
        "no_object": (good, [], ["good.seq.mha: first valid frame", "s*"]),
    }


@pytest.mark.parametrize(
    "case", ["missing", "not_a_sequence", "no_valid_frame", "oblong_pixels", "bad_config_key", "no_object"]
)
def test_bad_input_exits_2_naming_the_file_and_writes_nothing(usvs, tmp_path, case):
    sequence, extra, names = bad_sequences(tmp_path)[case]
    out = tmp_path / "out"
    r = usvs("replay", sequence, DEFAULT_CONFIG, *extra, "--out", out)
    assert r.returncode == 2, r.stderr
    for part in names:
        assert part in r.stderr, r.stderr
    assert not out.exists()
