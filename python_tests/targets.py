"""The acceptance criterion of segmentation targets placed by eye (../shared/data/real/targets.yaml,
python_tests/real_objects.yaml): no pixel-exact truth, but two axis-aligned ellipses (u0, v0, a, b)
[px], an inner one surely inside the object and an outer one surely containing it. A segmentation
passes when its region holds >= MIN_INNER_COVERED of the inner ellipse and >= MIN_INSIDE_OUTER of
its own area lies inside the outer one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.path import Path as PolygonPath

MIN_INNER_COVERED, MIN_INSIDE_OUTER = 0.95, 0.95


def ellipse_mask(shape: tuple[int, int], ellipse: list[float]) -> np.ndarray:
    """Pixels whose centre lies in the axis-aligned ellipse (u0, v0, a, b) [px]."""
    u0, v0, a, b = ellipse
    v, u = np.mgrid[0 : shape[0], 0 : shape[1]]
    inside: np.ndarray = ((u - u0) / a) ** 2 + ((v - v0) / b) ** 2 <= 1
    return inside


def region_mask(contour_csv: Path, shape: tuple[int, int]) -> np.ndarray:
    """Pixels whose centre lies inside the contour of contour.csv."""
    points = np.loadtxt(contour_csv, delimiter=",", skiprows=1)
    v, u = np.mgrid[0 : shape[0], 0 : shape[1]]
    return PolygonPath(points).contains_points(np.c_[u.ravel(), v.ravel()]).reshape(shape)


def fractions(region: np.ndarray, inner: list[float], outer: list[float]) -> tuple[float, float]:
    """(covered, inside): the fraction of the inner ellipse the region holds, and the fraction of the
    region's area inside the outer ellipse."""
    shape = (region.shape[0], region.shape[1])
    inner_mask, outer_mask = ellipse_mask(shape, inner), ellipse_mask(shape, outer)
    covered = float((region & inner_mask).sum() / inner_mask.sum())
    inside = float((region & outer_mask).sum() / max(int(region.sum()), 1))
    return covered, inside


def passes(covered: float, inside: float) -> bool:
    return covered >= MIN_INNER_COVERED and inside >= MIN_INSIDE_OUTER
