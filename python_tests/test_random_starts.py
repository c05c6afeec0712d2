"""20 seeded random starts around each config's desired pose (within ±8 mm and ±15°,
the section inside the image) converge (issue 5)."""
from __future__ import annotations

import pytest
import yaml

from conftest import CONFIGS
from usvs_tools import read_summary
from usvs_tools.poses import ProbePose, random_starts

STARTS = 20


def desired_pose(config_path) -> ProbePose:
    d = yaml.safe_load(config_path.read_text())["probe"]["desired"]
    return ProbePose(tuple(d["position_mm"]), tuple(d["rotation_deg"]))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_random_starts_converge(usvs, cache_dir, tmp_path, name):
    config = CONFIGS[name]
    cache = ("--set", f"volume.cache_dir={cache_dir}")
    starts = random_starts(config, desired_pose(config), STARTS, seed=2026, extra_args=cache)
    failures = []
    for k, start in enumerate(starts):
        out = tmp_path / f"start{k:02d}"
        r = usvs("run", config, "--out", out, "--no-plots", "--set", f"probe.initial={start.as_config()}")
        summary = read_summary(out / "summary.json") if (out / "summary.json").exists() else {}
        if r.returncode != 0 or summary.get("dice_final_vs_desired", 0) < 0.98:
            failures.append(f"start {k} {start}: {summary.get('status')} {summary.get('message')} "
                            f"dice {summary.get('dice_final_vs_desired')}")
    assert not failures, f"{len(failures)}/{STARTS} starts failed:\n" + "\n".join(failures)
