"""The closed loop without a model (``model.kind: online``), end to end through the
binary: every shipped config converges from its own initial pose with the normals
estimated online; the log says when directions are on the fallback and how far the
estimated normals are from the true ones; and a faint start near the egg's tip converges
because the dither starts from rest and turns to the side where the section grows
(ElevationDither.h).
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import CONFIGS
from usvs_tools import read_log, read_summary

DICE_REQUIRED = {"egg_simulation": 0.98, "ellipsoid_exact": 0.98}
#: Mean angle [deg] to the true normals over the last 50 iterations, bounds with a margin over
#: the measured values (docs/online.md) for other realisations of the speckle.
FINAL_NORMAL_ERROR_DEG = {"egg_simulation": 7.0, "ellipsoid_exact": 8.0, "heart_exvivo": 10.0}

#: Start 183 of the egg's online campaign (seed 7): a 84 mm² section near the egg's tip
#: (583 mm² at the desired pose). A dither at full speed towards +z from the first frame loses
#: it to low_contrast at frame 3.
EGG_TIP_START = "{position_mm: [-6.23954, 6.86954, 6.161488], rotation_deg: [4.304253, -10.224269, -5.364375]}"


def run_online(usvs, tmp_path, name, *sets):
    out = tmp_path / name
    args = ["run", CONFIGS[name], "--out", out, "--no-plots", "--set", "model.kind=online"]
    for s in sets:
        args += ["--set", s]
    r = usvs(*args)
    return r, read_summary(out / "summary.json"), read_log(out / "log.csv")


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_shipped_config_converges_with_online_normals(usvs, tmp_path, name):
    r, summary, log = run_online(usvs, tmp_path, name)
    dice = summary["dice_final_vs_desired"]
    normal_error = np.degrees(log["normal_error"])
    fallback = log["fallback_points"]
    final_error = normal_error[-50:].mean()
    print(
        f"{name}: {summary['status']} after {summary['iterations']} iterations, Dice {dice:.3f}, "
        f"normal error {normal_error[0]:.1f} -> {final_error:.1f} deg, fallback {fallback[0]:.0f} -> {fallback[-1]:.0f}"
    )
    assert r.returncode == 0, summary["message"]
    assert summary["status"] == "converged"
    assert dice >= DICE_REQUIRED.get(name, 0.0)
    # The first frame has seen no motion: every direction on the fallback, and the log says so.
    assert fallback[0] == 64  # contour.samples in every shipped config
    assert fallback[-50:].max() == 0
    assert np.all(np.isfinite(normal_error))
    assert final_error < FINAL_NORMAL_ERROR_DEG[name]
    for axis in ("vx", "vy", "vz", "wx", "wy", "wz"):
        assert np.all(np.isfinite(log[axis])), axis


def test_faint_start_near_the_tip_turns_the_dither_and_converges(usvs, tmp_path):
    r, summary, log = run_online(usvs, tmp_path, "egg_simulation", f"probe.initial={EGG_TIP_START}")
    vz = log["vz"]
    area = log["area_true"]
    print(
        f"egg tip start: {summary['status']} after {summary['iterations']} iterations; "
        f"v_z [mm/s] {np.round(vz[:8] * 1e3, 2)}; true area [mm²] {np.round(area[:10] * 1e6)}"
    )
    assert r.returncode == 0, summary["message"]
    assert summary["dice_final_vs_desired"] >= DICE_REQUIRED["egg_simulation"]
    # (1) from rest towards +z, then the turn: the area fell, so the dither goes to −z.
    assert abs(vz[0]) < 1e-9 and vz[1] > 0.0
    assert np.all(vz[5:9] < 0.0)
    assert area[9] > area[4]
