"""Seeded random starts around each config's desired pose (within ±8 mm and ±15°, the
section inside the image) converge: all 20 starts of every config.

The egg and the exact ellipsoid converge each to a final section that overlaps the
desired one with Dice ≥ 0.98. The lobed heart needs the control law's rows in commensurate
units (FeatureMoments.h, commensurateWeights): without them starts 15 and 16 (seed 2026) end
on nearly isotropic sections where α is ill-defined, cond(L) in SI passes 1e6 and vpServo's
pseudo-inverse (threshold 1e-6·σ_max) drops the area's direction, leaving v = 0 with the area
9 % off (docs/servo.md). For a non-ellipsoidal
object the pose left free by five features changes the section's shape, so the heart's
Dice is reported, not required.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from conftest import CONFIGS
from usvs_tools import read_summary
from usvs_tools.poses import ProbePose, random_starts

STARTS = 20
DICE_REQUIRED = {"egg_simulation": 0.98, "ellipsoid_exact": 0.98}


def desired_pose(config_path: Path) -> ProbePose:
    d = yaml.safe_load(config_path.read_text())["probe"]["desired"]
    return ProbePose(tuple(d["position_mm"]), tuple(d["rotation_deg"]))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_random_starts_converge(usvs, cache_dir, tmp_path, name):
    config = CONFIGS[name]
    cache = ("--set", f"volume.cache_dir={cache_dir}")
    starts = random_starts(config, desired_pose(config), STARTS, seed=2026, extra_args=cache)
    converged, failures = 0, []
    for k, start in enumerate(starts):
        out = tmp_path / f"start{k:02d}"
        r = usvs("run", config, "--out", out, "--no-plots", "--set", f"probe.initial={start.as_config()}")
        summary = read_summary(out / "summary.json")
        dice = summary["dice_final_vs_desired"]
        print(f"{name} start {k}: {summary['status']} after {summary['iterations']} iterations, Dice {dice:.3f}")
        ok = r.returncode == 0 and dice >= DICE_REQUIRED.get(name, 0.0)
        converged += ok
        if not ok:
            failures.append(f"start {k} {start}: {summary['status']} {summary['message']} Dice {dice:.3f}")
    assert converged == STARTS, f"{converged}/{STARTS} converged:\n" + "\n".join(failures)
