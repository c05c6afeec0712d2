"""Seeded random starts around each config's desired pose (within ±8 mm and ±15°, the
section inside the image) converge: each of the 20 starts of the egg and of the ellipsoid, and
6 of the heart's (a run there takes 10-24 s where the others take 2 s: starts 0-3, and 15 and 16).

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

import functools
from pathlib import Path

import pytest
import yaml

from conftest import CONFIGS
from usvs_tools import read_summary
from usvs_tools.poses import ProbePose, random_starts

STARTS = 20
#: The starts run per config: all STARTS but the heart's, where 15 and 16 are those that need
#: the commensurate weights.
CHECKED = {name: tuple(range(STARTS)) for name in CONFIGS} | {"heart_exvivo": (*range(4), 15, 16)}
DICE_REQUIRED = {"egg_simulation": 0.98, "ellipsoid_exact": 0.98}


def desired_pose(config_path: Path) -> ProbePose:
    d = yaml.safe_load(config_path.read_text())["probe"]["desired"]
    return ProbePose(tuple(d["position_mm"]), tuple(d["rotation_deg"]))


@functools.cache
def starts_of(name: str, cache_dir: Path) -> list[ProbePose]:
    """The config's STARTS seeded starts, drawn once per test process."""
    config = CONFIGS[name]
    cache = ("--set", f"volume.cache_dir={cache_dir}")
    return random_starts(config, desired_pose(config), STARTS, seed=2026, extra_args=cache)


# One test per start, so that pytest-xdist spreads a config's starts over its workers.
@pytest.mark.parametrize(
    ("name", "k"), [(n, k) for n in sorted(CONFIGS) for k in CHECKED[n]], ids=lambda x: str(x).zfill(2)
)
def test_random_start_converges(usvs, cache_dir, tmp_path, name, k):
    start = starts_of(name, cache_dir)[k]
    r = usvs("run", CONFIGS[name], "--out", tmp_path, "--no-plots", "--set", f"probe.initial={start.as_config()}")
    summary = read_summary(tmp_path / "summary.json")
    dice = summary["dice_final_vs_desired"]
    print(f"{name} start {k}: {summary['status']} after {summary['iterations']} iterations, Dice {dice:.3f}")
    assert r.returncode == 0 and dice >= DICE_REQUIRED.get(name, 0.0), (
        f"{name} start {k} {start}: {summary['status']} {summary['message']} Dice {dice:.3f}"
    )
