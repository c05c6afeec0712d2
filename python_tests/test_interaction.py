"""servo.interaction: vpServo's three interaction-matrix types, L̂ = L (current, the paper's
law), L* (desired, constant) and (L + L*)/2 (mean), each bring the egg back to its desired
section from the config's initial pose. The type asked for is the one used: config.yaml
records it and the first velocity differs from the current law's. The error norm decays
at −λ within 30 % for current and mean; with the constant L* it decays at that rate only
near s*, so the desired law is held to convergence alone."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from conftest import DEFAULT_CONFIG
from usvs_tools import read_log, read_summary
from usvs_tools.analysis import first_half_decay

INTERACTIONS = ("current", "desired", "mean")
VELOCITY = ("vx", "vy", "vz", "wx", "wy", "wz")


@pytest.fixture(scope="module")
def runs(usvs, tmp_path_factory):
    """One egg run per interaction type: kind → (exit status, output folder)."""
    out = {}
    for kind in INTERACTIONS:
        folder = tmp_path_factory.mktemp(kind)
        r = usvs("run", DEFAULT_CONFIG, "--out", folder, "--no-plots", "--set", f"servo.interaction={kind}")
        out[kind] = (r, folder)
    return out


@pytest.mark.parametrize("kind", INTERACTIONS)
def test_each_interaction_converges_to_the_desired_section(runs, kind):
    r, folder = runs[kind]
    summary = read_summary(folder / "summary.json")
    assert r.returncode == 0, f"{kind}: {summary['status']}: {summary['message']}\n{r.stderr}"
    assert summary["dice_final_vs_desired"] >= 0.98, kind
    config = yaml.safe_load((folder / "config.yaml").read_text())
    assert config["servo"]["interaction"] == kind


@pytest.mark.parametrize("kind", ["current", "mean"])
def test_error_decays_at_the_gain(runs, kind):
    _, folder = runs[kind]
    log = read_log(folder / "log.csv")
    config = yaml.safe_load((folder / "config.yaml").read_text())
    slope, gain = first_half_decay(log, config)
    assert abs(slope + gain) <= 0.3 * gain, f"{kind}: slope of log|e| {slope:.3f} 1/s, gain {gain}"


@pytest.mark.parametrize("kind", ["desired", "mean"])
def test_the_type_asked_for_is_used(runs, kind):
    first = {k: read_log(runs[k][1] / "log.csv") for k in ("current", kind)}
    v_current = np.array([first["current"][c][0] for c in VELOCITY])
    v_kind = np.array([first[kind][c][0] for c in VELOCITY])
    assert np.linalg.norm(v_kind - v_current) > 0.1 * np.linalg.norm(v_current), (v_current, v_kind)
