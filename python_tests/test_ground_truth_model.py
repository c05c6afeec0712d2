"""``model.kind: ground_truth``: the simulated object's true normals behind L, the exact
model that the estimated ones (ellipsoid, online) are compared with. The loop converges
with it, and the log's normal error, measured against those same normals, is zero."""

from __future__ import annotations

import math

import numpy as np

from conftest import CONFIGS
from usvs_tools import read_log, read_summary


def test_the_egg_converges_with_its_true_normals_and_logs_no_normal_error(usvs, tmp_path):
    out = tmp_path / "egg"
    r = usvs("run", CONFIGS["egg_simulation"], "--out", out, "--no-plots", "--set", "model.kind=ground_truth")
    summary, log = read_summary(out / "summary.json"), read_log(out / "log.csv")
    print(
        f"egg, true normals: {summary['status']} after {summary['iterations']} iterations, "
        f"Dice {summary['dice_final_vs_desired']:.3f}, cond(L*) {summary['cond_L_desired']:.3g}"
    )
    assert r.returncode == 0 and summary["status"] == "converged", summary["message"]
    assert summary["dice_final_vs_desired"] >= 0.98
    assert math.isfinite(summary["cond_L_desired"])  # known at the desired pose, as for an ellipsoid model
    assert np.all(log["normal_error"] < 1e-6)
    assert np.all(log["fallback_points"] == 0)
