"""The acceptance criterion of segmentation targets placed by eye (../shared/data/real/targets.yaml,
python_tests/real_objects.yaml): no pixel-exact truth, but two axis-aligned ellipses (u0, v0, a, b)
[px], an inner one surely inside the object and an outer one surely containing it. A segmentation
passes when its region holds >= MIN_INNER_COVERED of the inner ellipse and >= MIN_INSIDE_OUTER of
its own area lies inside the outer one."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.path import Path as PolygonPath

MIN_INNER_COVERED, MIN_INSIDE_OUTER = 0.95, 0.95
#: A user's click about an object's seed circle (u, v, r): the centre off by up to CLICK_OFFSET of the
#: inner ellipse's smaller semi-axis in any direction, the radius CLICK_RADIUS times the seed's.
CLICK_OFFSET, CLICK_RADIUS = 0.4, (0.5, 1.2)
#: Of the CLICKS circles about an object's seed, at least MIN_CLICKS_PASSED must pass.
CLICKS, MIN_CLICKS_PASSED = 10, 8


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


def clicks(name: str, seed: list[float], inner: list[float], count: int) -> list[tuple[float, float, float]]:
    """`count` seed circles (u, v, r) [px] a user's hand could give instead of `seed`, from a stream
    seeded by the object's name (the same circles on every run)."""
    rng = np.random.default_rng([ord(c) for c in name])
    u, v, r = seed
    offsets = rng.uniform(0.0, CLICK_OFFSET, count) * min(inner[2:])
    phis = rng.uniform(0.0, 2.0 * np.pi, count)
    radii = rng.uniform(*CLICK_RADIUS, count) * r
    return [(u + d * np.cos(p), v + d * np.sin(p), q) for d, p, q in zip(offsets, phis, radii, strict=True)]


def passes(covered: float, inside: float) -> bool:
    return covered >= MIN_INNER_COVERED and inside >= MIN_INSIDE_OUTER


def judge(
    usvs: Callable[..., Any], image: Path, init: Sequence[float], args: list[Any], target: dict[str, Any], out: Path
) -> tuple[bool, str]:
    """Segments `image` from `init` (a circle u, v, r or a point u, v [px]) with `usvs segment ...
    args --out out` and judges it against the target's bounds: (passed, what was measured)."""
    r = usvs("segment", image, "--init", ",".join(f"{x:.2f}" for x in init), *args, "--out", out)
    features = json.loads((out / "features.json").read_text())
    seed = ", ".join(f"{x:.1f}" for x in init)
    if r.returncode != 0:
        return False, f"from ({seed}): exit {r.returncode}, {features.get('status')}: {features.get('message')}"
    shape = tuple(features["image_size_px"][::-1])
    covered, inside = fractions(region_mask(out / "contour.csv", shape), target["inner"], target["outer"])
    text = f"from ({seed}): {covered:.1%} of the inner ellipse covered, {inside:.1%} inside the outer"
    return passes(covered, inside), text


def judge_clicks(
    usvs: Callable[..., Any], name: str, image: Path, args: list[Any], target: dict[str, Any], out: Path
) -> tuple[int, str]:
    """judge() from each of the CLICKS circles about the target's seed (clicks()), outputs in
    out/<i>: how many passed, and a report of what each gave."""
    results = [
        judge(usvs, image, click, args, target, out / str(i))
        for i, click in enumerate(clicks(name, target["seed"], target["inner"], CLICKS))
    ]
    passed = sum(ok for ok, _ in results)
    return passed, f"{name}: {passed} of {CLICKS} clicks pass\n" + "\n".join(text for _, text in results)
