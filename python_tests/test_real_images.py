"""The contour on real B-mode images recorded by others (../shared/data/real, read in place):
every closed object of its targets.yaml is segmented from the seed a user's click gives, as a
circle and as a point alone. A segmentation passes when its region holds >= 95 % of the
target's inner ellipse and >= 95 % of its own area lies inside the outer one."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from matplotlib.path import Path as PolygonPath

from usvs_tools import cli

REAL = cli.SOURCE_ROOT.parent / "shared" / "data" / "real"
CONFIG = cli.SOURCE_ROOT / "config" / "real_bmode.yaml"
#: The criterion of targets.yaml.
MIN_INNER_COVERED, MIN_INSIDE_OUTER = 0.95, 0.95


def targets() -> dict[str, dict[str, Any]]:
    path = REAL / "targets.yaml"
    return yaml.safe_load(path.read_text()) if path.is_file() else {}


def ellipse_mask(shape: tuple[int, int], ellipse: list[float]) -> np.ndarray:
    """Pixels whose centre lies in the axis-aligned ellipse (u0, v0, a, b) [px]."""
    u0, v0, a, b = ellipse
    v, u = np.mgrid[0 : shape[0], 0 : shape[1]]
    return ((u - u0) / a) ** 2 + ((v - v0) / b) ** 2 <= 1


def region_mask(contour_csv: Path, shape: tuple[int, int]) -> np.ndarray:
    """Pixels whose centre lies inside the contour of contour.csv."""
    points = np.loadtxt(contour_csv, delimiter=",", skiprows=1)
    v, u = np.mgrid[0 : shape[0], 0 : shape[1]]
    return PolygonPath(points).contains_points(np.c_[u.ravel(), v.ravel()]).reshape(shape)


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
    region = region_mask(tmp_path / "contour.csv", shape)
    inner, outer = ellipse_mask(shape, target["inner"]), ellipse_mask(shape, target["outer"])
    covered = (region & inner).sum() / inner.sum()
    inside = (region & outer).sum() / region.sum()
    assert covered >= MIN_INNER_COVERED and inside >= MIN_INSIDE_OUTER, (
        f"{name} from a {seed}: {covered:.1%} of the inner ellipse covered, {inside:.1%} of the region inside the outer"
    )
