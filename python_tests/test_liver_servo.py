"""Servoing on real tissue: config/liver_sweep.yaml teaches on a hepatic vessel of the volume
reconstructed from the real liver sweep (../shared/data/real, written as a PLUS sequence at test
time) and servoes with model.kind online from random starts within ±3 mm and ±5° of the
desired pose. There is no ground truth: each run is judged by its final feature errors
(converged: every one within servo.convergence) and by the final B-scan against the desired one,
normalised cross-correlation over the box of the desired contour (docs/liver.md)."""

from __future__ import annotations

import json
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from conftest import LIVER, LIVER_CONFIG, needs_liver
from usvs_tools import cli
from usvs_tools.imf_sweep import read_sweep, write_plus_sequence
from usvs_tools.logs import read_summary
from usvs_tools.poses import ProbePose, perturbed
from usvs_tools.sweep import pose_error

CONFIG = LIVER_CONFIG
STARTS = 5
MAX_MM, MAX_DEG = 3.0, 5.0
NCC_REQUIRED = 0.8
#: The session's usvs runner (conftest.py).
Usvs = Callable[..., cli.UsvsResult]

pytestmark = needs_liver


def desired_pose() -> ProbePose:
    d = yaml.safe_load(CONFIG.read_text())["probe"]["desired"]
    (x, y, z), (rx, ry, rz) = d["position_mm"], d["rotation_deg"]
    return ProbePose((x, y, z), (rx, ry, rz))


def random_starts(desired: ProbePose, count: int, seed: int) -> list[ProbePose]:
    """Poses drawn uniformly within ±MAX_MM (world) and ±MAX_DEG (θu about the probe's axes)."""
    rng = np.random.default_rng(seed)
    return [
        perturbed(desired, rng.uniform(-MAX_MM, MAX_MM, 3), rng.uniform(-MAX_DEG, MAX_DEG, 3)) for _ in range(count)
    ]


def pose_of(si: list[float]) -> ProbePose:
    """A summary.json pose (t [m], θu [rad]) as a ProbePose [mm, deg]."""
    x, y, z, rx, ry, rz = si
    return ProbePose((1e3 * x, 1e3 * y, 1e3 * z), (float(np.degrees(rx)), float(np.degrees(ry)), float(np.degrees(rz))))


def ncc(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a.astype(np.float64) - a.mean(), b.astype(np.float64) - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """The --set arguments that point the config at the sweep, written as a PLUS sequence."""
    folder = tmp_path_factory.mktemp("liver")
    frames, rMi = read_sweep(LIVER)
    write_plus_sequence(folder / "liver_sweep.seq.mha", frames, rMi, ["OK"] * len(frames))
    return ["--set", f"volume.path={folder / 'liver_sweep.seq.mha'}"]


def bscan(usvs: Usvs, sweep: list[str], pose: ProbePose, out: Path) -> np.ndarray:
    r = usvs("slice", CONFIG, *sweep, "--pose", pose.as_argument(), "--no-noise", "--out", out)
    assert r.returncode == 0, r.stderr
    return np.asarray(Image.open(out))


def taught_box(usvs: Usvs, desired_png: Path, out: Path) -> tuple[slice, slice]:
    """The (rows, columns) box of the contour taught on the desired B-scan from the config's seed."""
    config = yaml.safe_load(CONFIG.read_text())
    seed, pixel_mm = config["contour"]["teach_seed_px"], config["image"]["pixel_mm"]
    init = ",".join(str(v) for v in seed)
    r = usvs(
        "segment", desired_png, "--config", CONFIG, "--set", f"image.pixel_mm={pixel_mm}", "--init", init, "--out", out
    )
    assert r.returncode == 0, r.stderr
    contour = np.loadtxt(out / "contour.csv", delimiter=",", skiprows=1)
    u0, v0 = np.floor(contour.min(axis=0)).astype(int)
    u1, v1 = np.ceil(contour.max(axis=0)).astype(int) + 1
    return slice(max(v0, 0), v1), slice(max(u0, 0), u1)


def test_liver_vessel_servo_converges_from_random_starts(usvs, sweep, tmp_path, record_property):
    desired = desired_pose()
    # The desired B-scan (this reconstructs the sweep once, for the runs to read from the cache)
    # and the box of the contour taught on it, from the config's seed.
    desired_image = bscan(usvs, sweep, desired, tmp_path / "desired.png")
    box = taught_box(usvs, tmp_path / "desired.png", tmp_path / "taught")

    starts = random_starts(desired, STARTS, seed=2026)

    def run(k: int) -> cli.UsvsResult:
        out = tmp_path / f"start{k}"
        result: cli.UsvsResult = usvs(
            "run", CONFIG, *sweep, "--out", out, "--no-plots", "--set", f"probe.initial={starts[k].as_config()}"
        )
        return result

    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(run, range(STARTS)))
    failures = []
    for k, r in enumerate(results):
        summary = read_summary(tmp_path / f"start{k}" / "summary.json")
        final = pose_of(summary["final_pose"])
        final_image = bscan(usvs, sweep, final, tmp_path / f"final{k}.png")
        score = ncc(final_image[box], desired_image[box])
        e = summary["final_error"]
        pose_mm, pose_deg = pose_error(summary["final_pose"], summary["desired_pose"])
        record_property(
            f"start{k}",
            {
                "status": summary["status"],
                "iterations": summary["iterations"],
                "final_error": e,
                "ncc": score,
                "pose_offset_mm": pose_mm,
                "pose_offset_deg": pose_deg,
            },
        )
        print(
            f"start {k}: {summary['status']} after {summary['iterations']} iterations; final errors "
            f"xg {1e3 * e[0]:.3f} mm, yg {1e3 * e[1]:.3f} mm, alpha {np.degrees(e[2]):.2f} deg, "
            f"area {1e6 * e[3]:.2f} mm2, l1 {1e3 * e[4]:.3f} mm; NCC {score:.3f}"
        )
        if r.returncode != 0 or score < NCC_REQUIRED:
            failures.append(f"start {k} {starts[k]}: {summary['status']} {summary.get('message', '')} NCC {score:.3f}")
    assert not failures, "\n".join(failures)


def test_features_start_from_the_configs_seed_as_run_teaches(usvs, sweep, tmp_path):
    """`usvs features` at the desired pose segments from contour.teach_seed_px, as `usvs run`
    teaches there: the automatic initial circle misses this vessel."""
    r = usvs("features", CONFIG, *sweep)
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)["s"]
    run = usvs("run", CONFIG, *sweep, "--set", "servo.max_iterations=1", "--no-plots", "--out", tmp_path / "run")
    assert run.returncode in (0, 1), run.stderr
    assert s == pytest.approx(read_summary(tmp_path / "run" / "summary.json")["s_desired"], rel=1e-12)
