"""The contour on real B-mode images recorded by others (../shared/data/real, read in place):
every closed object of its targets.yaml is segmented from the seed a user's click gives, as a
circle and as a point alone, and from ten circles a less careful hand gives about it. A
segmentation passes when its region holds >= 95 % of the target's inner ellipse and >= 95 % of its
own area lies inside the outer one."""

from __future__ import annotations

import json
from typing import Any

import pytest
import yaml

from targets import MIN_CLICKS_PASSED, fractions, judge_clicks, passes, region_mask
from usvs_tools import cli

REAL = cli.SOURCE_ROOT.parent / "shared" / "data" / "real"
CONFIG = cli.SOURCE_ROOT / "config" / "segment" / "real_bmode.yaml"


def targets() -> dict[str, dict[str, Any]]:
    path = REAL / "targets.yaml"
    return yaml.safe_load(path.read_text()) if path.is_file() else {}


@pytest.mark.skipif(not (REAL / "targets.yaml").is_file(), reason=f"no real data at {REAL} (../shared/data/real)")
@pytest.mark.parametrize("seed", ["circle", "point"])
@pytest.mark.parametrize("name", sorted(targets()) or ["none"])
def test_real_object_is_segmented_from_a_click(usvs, tmp_path, name, seed):
    target = targets()[name]
    image = REAL / target["image"]
    init = target["seed"] if seed == "circle" else target["seed"][:2]
    args = ["segment", image, "--config", CONFIG, "--init", ",".join(str(x) for x in init), "--out", tmp_path]
    if target["pixel_mm"]:
        args += ["--set", f"image.pixel_mm={target['pixel_mm']}"]
    r = usvs(*args)
    features = json.loads((tmp_path / "features.json").read_text())
    assert r.returncode == 0, f"{name}: {features.get('status')}: {features.get('message')}\n{r.stderr}"
    shape = tuple(features["image_size_px"][::-1])
    covered, inside = fractions(region_mask(tmp_path / "contour.csv", shape), target["inner"], target["outer"])
    assert passes(covered, inside), (
        f"{name} from a {seed}: {covered:.1%} of the inner ellipse covered, {inside:.1%} of the region inside the outer"
    )


@pytest.mark.skipif(not (REAL / "targets.yaml").is_file(), reason=f"no real data at {REAL} (../shared/data/real)")
@pytest.mark.parametrize("name", sorted(targets()) or ["none"])
def test_real_object_is_segmented_from_a_hand_placed_click(usvs, tmp_path, name):
    target = targets()[name]
    args: list[object] = ["--config", CONFIG]
    if target["pixel_mm"]:
        args += ["--set", f"image.pixel_mm={target['pixel_mm']}"]
    passed, report = judge_clicks(usvs, name, REAL / target["image"], args, target, tmp_path)
    assert passed >= MIN_CLICKS_PASSED, report
