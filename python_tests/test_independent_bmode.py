"""Accuracy of `usvs segment` on B-scans we did not make.

The images come from usvs_tools.bmode_generator, which shares no code and no model with
src/SpeckleSimulator.cpp (its docstring compares the two): point scatterers, a 5 MHz Hann burst, a
focused sinc² beam, 60 dB with a gamma display. Per case (contrast × shape × pixel size) the contour
starts IMAGES_PER_CASE times from a far seed circle (centre off the true centroid by 30-40 % of the
object's equivalent radius, radius 0.6-1.4 times it) and is scored on the case's worst image: Dice of
its polygon against the exact coverage mask, area error and centroid error of its moments
(features.json) against the exact ones, over the images it segmented; the images where it failed
(exit 1) are counted (target: none). Every image is segmented with two configs (CONFIGS): the default
one and config/segment/real_bmode.yaml, the one shipped for other scanners' images.

Each metric is held to the issue's target where the contour meets it; where it does not yet, to the
measured worst of that config (FLOORS), so that nothing gets worse while it is reworked. The table
of worst values is printed at the end of the run (conftest.py's summary).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from usvs_tools import bmode_generator as gen
from usvs_tools.cli import SOURCE_ROOT, UsvsResult

#: The issue's targets, on the worst image of each case.
TARGET_DICE = 0.97
TARGET_AREA_ERROR_PERCENT = 2.0
TARGET_CENTROID_PX = 0.5  # at 0.2-0.3 mm pixels
TARGET_CENTROID_MM = 0.1  # at 0.1 mm pixels
#: Pixel sizes whose centroid target is in mm rather than in pixels.
FINE_PIXEL_MM = 0.1
IMAGES_PER_CASE = 10
#: The cases' pixel sizes: 0.1 mm (centroid target in mm) and 0.3 mm (in px; 0.2 mm behaves alike).
PIXELS_MM = (0.1, 0.3)
#: Far seed: centre offset and radius, relative to the object's equivalent radius.
SEED_OFFSET = (0.3, 0.4)
SEED_RADIUS = (0.6, 1.4)

CASES = [(c, s, p) for c in gen.CONTRASTS_DB for s in gen.SHAPES for p in PIXELS_MM]
#: The configs measured: the default (our simulator's, `power`) and the one shipped for other
#: scanners' images (`log`, a wide capture band), as `usvs segment` arguments.
CONFIGS: dict[str, tuple[str, ...]] = {
    "default": (),
    "real_bmode": ("--config", str(SOURCE_ROOT / "config" / "segment" / "real_bmode.yaml")),
}


def case_id(contrast: str, shape: str, pixel_mm: float) -> str:
    return f"{contrast}-{shape}-{pixel_mm:g}mm"


#: Metrics of cases that miss their target yet, per config: the bound is the measured worst, rounded
#: outwards. Keys: failures, area_percent, centroid_px (upper bounds), dice (lower bound). To measure
#: them again: `cd python_tests && ../.venv/bin/python test_independent_bmode.py` prints this dict.
FLOORS: dict[str, dict[str, dict[str, float]]] = {}
#: target not met yet: floor = measured at 2026-12-17 (build/usvs of 06:25 UTC: b114f0d with the
#: contour lengths in mm in progress)
FLOORS["default"] = {
    "hypoechoic-ellipse-0.1mm": {"area_percent": 4.1, "centroid_px": 1.09},
    "hypoechoic-ellipse-0.3mm": {"dice": 0.838, "area_percent": 33.6, "centroid_px": 4.4},
    "hypoechoic-rotated_ellipse-0.1mm": {"dice": 0.911, "area_percent": 15.5, "centroid_px": 7.33},
    "hypoechoic-rotated_ellipse-0.3mm": {"dice": 0.923, "area_percent": 11.3, "centroid_px": 0.86},
    "hypoechoic-lobed-0.1mm": {"dice": 0.96, "area_percent": 6.0, "centroid_px": 1.6},
    "hypoechoic-lobed-0.3mm": {"area_percent": 4.1, "centroid_px": 0.56},
    "hypoechoic-egg-0.1mm": {"area_percent": 4.2, "centroid_px": 1.11},
    "hypoechoic-egg-0.3mm": {"dice": 0.917, "area_percent": 17.1, "centroid_px": 1.38},
    "anechoic-ellipse-0.1mm": {"dice": 0.94, "area_percent": 9.8, "centroid_px": 4.46},
    "anechoic-ellipse-0.3mm": {"dice": 0.965, "area_percent": 5.8, "centroid_px": 0.51},
    "anechoic-rotated_ellipse-0.1mm": {"dice": 0.961, "area_percent": 4.9, "centroid_px": 2.91},
    "anechoic-rotated_ellipse-0.3mm": {"dice": 0.946, "area_percent": 9.5, "centroid_px": 0.77},
    "anechoic-lobed-0.1mm": {"dice": 0.967, "area_percent": 5.1, "centroid_px": 1.62},
    "anechoic-lobed-0.3mm": {"dice": 0.935, "area_percent": 10.4, "centroid_px": 1.32},
    "anechoic-egg-0.1mm": {"dice": 0.964, "area_percent": 6.3, "centroid_px": 2.29},
    "anechoic-egg-0.3mm": {"dice": 0.84, "area_percent": 33.9, "centroid_px": 4.27},
    "bright-ellipse-0.1mm": {"dice": 0.791, "area_percent": 31.8, "centroid_px": 12.72},
    "bright-ellipse-0.3mm": {"dice": 0.862, "area_percent": 22.3, "centroid_px": 1.69},
    "bright-rotated_ellipse-0.1mm": {"failures": 1, "dice": 0.95, "area_percent": 6.3, "centroid_px": 1.62},
    "bright-rotated_ellipse-0.3mm": {"dice": 0.674, "area_percent": 47.7, "centroid_px": 8.62},
    "bright-lobed-0.1mm": {"dice": 0.822, "area_percent": 25.2, "centroid_px": 9.6},
    "bright-lobed-0.3mm": {"dice": 0.737, "area_percent": 40.3, "centroid_px": 6.12},
    "bright-egg-0.1mm": {"dice": 0.964, "area_percent": 4.1, "centroid_px": 2.34},
    "bright-egg-0.3mm": {"dice": 0.917, "area_percent": 13.8, "centroid_px": 1.48},
}

#: target not met yet: floor = measured at 2026-12-25 with the rank edge fit (eq. E_r) and its depth
#: trend removed, and the local means of order 4 (mean_harmonics; the capture's of order 2): the log
#: domain's bias and the attenuation's pull in depth are gone from the medians (docs/real_images.md);
#: what is left is the spread
FLOORS["real_bmode"] = {
    "hypoechoic-ellipse-0.1mm": {"area_percent": 2.3},
    "hypoechoic-rotated_ellipse-0.1mm": {"centroid_px": 1.25},
    "hypoechoic-rotated_ellipse-0.3mm": {"dice": 0.968, "area_percent": 3.5},
    "hypoechoic-lobed-0.1mm": {"area_percent": 2.4},
    "hypoechoic-egg-0.3mm": {"area_percent": 4.2},
    "anechoic-ellipse-0.3mm": {"area_percent": 2.8},
    "anechoic-rotated_ellipse-0.1mm": {"area_percent": 2.8},
    "anechoic-rotated_ellipse-0.3mm": {"dice": 0.969, "area_percent": 4.5},
    "anechoic-lobed-0.1mm": {"area_percent": 2.6},
    "anechoic-egg-0.3mm": {"area_percent": 2.8},
    "bright-ellipse-0.1mm": {"centroid_px": 1.13},
    "bright-ellipse-0.3mm": {"dice": 0.959, "area_percent": 3.9},
    "bright-rotated_ellipse-0.3mm": {"area_percent": 2.6},
    "bright-lobed-0.1mm": {"dice": 0.965, "area_percent": 5.1, "centroid_px": 1.45},
    "bright-lobed-0.3mm": {"dice": 0.966, "area_percent": 2.6, "centroid_px": 0.57},
    "bright-egg-0.1mm": {"centroid_px": 1.36},
    "bright-egg-0.3mm": {"dice": 0.963, "area_percent": 6.0},
}


def far_seed(image: gen.BModeImage, key: tuple[int, ...]) -> tuple[float, float, float]:
    """A seed circle (u, v, r) [px] off the true centroid, from its own seeded stream."""
    rng = np.random.default_rng(np.random.SeedSequence([16, 5, *key]))
    r = image.mean_radius_px
    phi = rng.uniform(0.0, 2.0 * math.pi)
    offset = rng.uniform(*SEED_OFFSET) * r
    u, v = image.centroid_px
    return u + offset * math.cos(phi), v + offset * math.sin(phi), rng.uniform(*SEED_RADIUS) * r


def score(image: gen.BModeImage, out: Path, result: UsvsResult) -> dict[str, float] | None:
    """Dice, area error [%] (also signed: + too large) and centroid error [px] of one segmentation;
    None when it failed."""
    if result.returncode != 0:
        return None
    contour = np.loadtxt(out / "contour.csv", delimiter=",", skiprows=1)
    features = json.loads((out / "features.json").read_text())["features_px"]
    u, v = image.centroid_px
    return {
        "dice": gen.dice(contour, image.polygon_px),
        "area_percent": 100.0 * abs(features["area"] / image.area_px - 1.0),
        "area_signed_percent": 100.0 * (features["area"] / image.area_px - 1.0),
        "centroid_px": math.hypot(features["xg"] - u, features["yg"] - v),
    }


def targets(pixel_mm: float) -> dict[str, float]:
    """The issue's target of each metric at this pixel size (and no failed segmentation)."""
    centroid_px = TARGET_CENTROID_MM / pixel_mm if pixel_mm == FINE_PIXEL_MM else TARGET_CENTROID_PX
    return {"failures": 0, "dice": TARGET_DICE, "area_percent": TARGET_AREA_ERROR_PERCENT, "centroid_px": centroid_px}


def bounds(config: str, contrast: str, shape: str, pixel_mm: float) -> dict[str, float]:
    """The bound each metric is held to in this case: its floor where it has one, else the target."""
    return targets(pixel_mm) | FLOORS[config].get(case_id(contrast, shape, pixel_mm), {})


def measure_case(
    contrast: str, shape: str, pixel_mm: float, workdir: Path, run: Callable[..., UsvsResult]
) -> dict[str, list[dict[str, float] | None]]:
    """Per CONFIGS entry, the scores of the case's IMAGES_PER_CASE images, each generated once and
    segmented from its far seed by run("segment", ...) with every config (images and outputs in
    workdir); None for a failed segmentation."""
    rows: dict[str, list[dict[str, float] | None]] = {config: [] for config in CONFIGS}
    for index in range(IMAGES_PER_CASE):
        image = gen.case_image(shape, contrast, pixel_mm, index)
        png = workdir / f"bmode_{index}.png"
        Image.fromarray(image.grey).save(png)
        key = (gen.SHAPES.index(shape), list(gen.CONTRASTS_DB).index(contrast), round(pixel_mm * 1000), index)
        u, v, r = far_seed(image, key)
        for config, args in CONFIGS.items():
            out = workdir / f"seg_{config}_{index}"
            result = run(
                "segment",
                png,
                *args,
                "--init",
                f"{u:.3f},{v:.3f},{r:.3f}",
                "--set",
                f"image.pixel_mm={pixel_mm}",
                "--out",
                out,
            )
            assert result.returncode in (0, 1), result.stderr
            rows[config].append(score(image, out, result))
    return rows


def worst_of(rows: list[dict[str, float] | None]) -> dict[str, float]:
    """The failed segmentations and the worst of each metric over the others (Dice 0 when all failed),
    and the medians of the signed area error and of the centroid error (the systematic part)."""
    done = [row for row in rows if row is not None]
    return {
        "median_area_signed_percent": float(np.median([r["area_signed_percent"] for r in done])) if done else math.nan,
        "median_centroid_px": float(np.median([r["centroid_px"] for r in done])) if done else math.nan,
        "failures": len(rows) - len(done),
        "dice": min((row["dice"] for row in done), default=0.0),
        "area_percent": max((row["area_percent"] for row in done), default=math.inf),
        "centroid_px": max((row["centroid_px"] for row in done), default=math.inf),
    }


#: The metrics a case is held to, in the order FLOORS gives them; Dice is bounded below, the others above.
METRICS = ("failures", "dice", "area_percent", "centroid_px")


def beyond(worst: dict[str, float], bound: dict[str, float]) -> list[str]:
    """The metrics of `worst` outside their `bound`."""
    return [k for k in METRICS if (worst[k] < bound[k] if k == "dice" else worst[k] > bound[k])]


def outwards(key: str, value: float) -> float:
    """A measured worst `value` of metric `key` rounded away from its target, as a floor."""
    if key == "failures":
        return value
    if key == "dice":
        return math.floor(value * 1000) / 1000
    digits = 10 if key == "area_percent" else 100
    return math.ceil(value * digits) / digits if math.isfinite(value) else math.inf


def floors_for(pixel_mm: float, worst: dict[str, float]) -> dict[str, float]:
    """The floors of a case whose worst values are `worst`: those values, rounded outwards, for the
    metrics that miss their target."""
    return {key: outwards(key, worst[key]) for key in beyond(worst, targets(pixel_mm))}


@pytest.mark.parametrize(("contrast", "shape", "pixel_mm"), CASES, ids=[case_id(*c) for c in CASES])
def test_independent_bmode_accuracy(
    usvs: Callable[..., UsvsResult],
    tmp_path: Path,
    record_property: Callable[[str, object], None],
    contrast: str,
    shape: str,
    pixel_mm: float,
) -> None:
    rows = measure_case(contrast, shape, pixel_mm, tmp_path, lambda *a: usvs(*a, cache=False))
    name = case_id(contrast, shape, pixel_mm)
    messages = []
    for config, config_rows in rows.items():
        worst = worst_of(config_rows)
        bound = bounds(config, contrast, shape, pixel_mm)
        floored = FLOORS[config].get(name, {})
        record_property(
            "summary_row",
            {
                "table": f"independent B-mode, {config} config: worst of {IMAGES_PER_CASE} images per case"
                " (* = floor, target not met)",
                "row": {
                    "case": name,
                    "Dice": f"{worst['dice']:.4f}" + ("*" if "dice" in floored else ""),
                    "area err %": f"{worst['area_percent']:.2f}" + ("*" if "area_percent" in floored else ""),
                    "centroid px": f"{worst['centroid_px']:.2f}" + ("*" if "centroid_px" in floored else ""),
                    "centroid mm": f"{worst['centroid_px'] * pixel_mm:.3f}",
                    "median area %": f"{worst['median_area_signed_percent']:+.2f}",
                    "median centroid px": f"{worst['median_centroid_px']:.2f}",
                    "failed": f"{worst['failures']:.0f}" + ("*" if "failures" in floored else ""),
                },
            },
        )
        if missed := beyond(worst, bound):
            detail = "\n".join(
                f"  image {i}: "
                + (
                    "failed"
                    if row is None
                    else f"Dice {row['dice']:.4f}, area {row['area_percent']:.2f} %,"
                    f" centroid {row['centroid_px']:.2f} px"
                )
                for i, row in enumerate(config_rows)
            )
            messages.append(
                f"{name}, {config} config: {', '.join(missed)} out of bounds: worst {worst} against {bound}\n{detail}"
            )
    assert not messages, "\n".join(messages)


# --- the generator itself -------------------------------------------------------------------


def test_generator_is_deterministic() -> None:
    a = gen.case_image("egg", "hypoechoic", 0.3, 2)
    b = gen.case_image("egg", "hypoechoic", 0.3, 2)
    assert np.array_equal(a.grey, b.grey) and a.area_px == b.area_px
    assert not np.array_equal(a.grey, gen.case_image("egg", "hypoechoic", 0.3, 3).grey)


def test_coverage_and_dice_are_exact() -> None:
    """The coverage mask of a circle holds its area; Dice of two shifted circles is the lens overlap."""
    t = np.linspace(0.0, 2.0 * math.pi, 4096, endpoint=False)
    r, d = 20.0, 3.3
    a = np.stack([50.3 + r * np.cos(t), 40.7 + r * np.sin(t)], axis=1)
    polygon_area = abs(gen.polygon_area(a))
    assert gen.polygon_coverage(a, 100, 100).sum() == pytest.approx(polygon_area, rel=5e-5)
    lens = 2 * r * r * math.acos(d / (2 * r)) - 0.5 * d * math.sqrt(4 * r * r - d * d)
    assert gen.dice(a, a + [d, 0.0]) == pytest.approx(lens / (math.pi * r * r), abs=2e-4)
    shape = gen.random_shape("lobed", np.random.default_rng(1))
    area, _ = shape.area_centroid_mm()
    assert abs(gen.polygon_area(shape.polygon_mm())) == pytest.approx(area, rel=1e-5)


@pytest.mark.parametrize("pixel_mm", PIXELS_MM)
def test_generator_truth_is_registered(pixel_mm: float) -> None:
    """A disc of radius 10 mm at the focus, anechoic: its mean echo power (the display map undone)
    crosses half-way between inside and outside within 0.06 mm of the true edge, on the sides (the
    lateral beam) and at the top and bottom (the pulse). Hypoechoic, it is 15 dB under the tissue
    beside it at the same depths."""
    sc = gen.Scanner()
    width, height = gen.SIZES_PX[pixel_mm]
    vv, uu = np.mgrid[:height, :width]
    x, z = (uu - 0.5 * (width - 1)) * pixel_mm, vv * pixel_mm
    centre_z, radius = sc.focal_depth_mm, 10.0
    dist = np.hypot(x, z - centre_z) - radius
    disc = gen.Shape("ellipse", (0.0, centre_z), radius, radius)

    def power(image: gen.BModeImage) -> gen.FloatArray:
        level = (image.grey / 255.0) ** (1.0 / sc.gamma) * sc.dynamic_range_db - sc.dynamic_range_db + sc.headroom_db
        return np.asarray(10.0 ** (level / 10.0))

    step, reach = 0.05, 30  # profile bins [mm], bins on each side of the edge
    strips = {"lateral": np.abs(z - centre_z) < 0.5 * radius, "axial": np.abs(x) < 0.5 * radius}
    sums = {name: np.zeros(2 * reach + 1) for name in strips}
    counts = {name: np.zeros(2 * reach + 1) for name in strips}
    for seed in range(4):
        p = power(gen.generate(disc, -math.inf, pixel_mm, (width, height), seed))
        for name, strip in strips.items():
            bins = np.round(dist[strip] / step).astype(int) + reach
            sel = (bins >= 0) & (bins <= 2 * reach)
            sums[name] += np.bincount(bins[sel], p[strip][sel], 2 * reach + 1)
            counts[name] += np.bincount(bins[sel], None, 2 * reach + 1)
    d = (np.arange(2 * reach + 1) - reach) * step
    for name in strips:
        profile = sums[name] / np.maximum(counts[name], 1.0)
        half = 0.5 * (profile[d > 1.0].mean() + profile[d < -1.0].mean())
        i = int(np.argmax(profile > half))
        crossing = d[i - 1] + (half - profile[i - 1]) / (profile[i] - profile[i - 1]) * step
        assert abs(crossing) < 0.06, f"{name} half-power edge at {crossing:+.3f} mm from the truth"

    p = power(gen.generate(disc, -15.0, pixel_mm, (width, height), 7))
    rows = np.abs(z - centre_z) < 3.0
    inside = rows & (np.abs(x) < radius - 2.0)
    beside = rows & (np.abs(x) > radius + 1.0) & (np.abs(x) < radius + 8.0)
    contrast = 10.0 * math.log10(p[inside].mean() / p[beside].mean())
    assert contrast == pytest.approx(-15.0, abs=0.7)


def main() -> None:
    """Measures every case in every config with the usvs of $USVS_BIN (default build/usvs) on all
    cores and prints, per config, the worst values and the FLOORS those values need (to paste above
    when the contour changes)."""
    import datetime
    import os
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(os.cpu_count()) as pool:
        worsts = list(pool.map(_measure_worst, CASES))
    for config in CONFIGS:
        print(
            f"{config + ' config':34s} {'failed':>6s} {'Dice':>7s} {'area %':>7s} {'cent px':>8s} {'cent mm':>8s}"
            f" {'median area %':>14s} {'median cent px':>15s}"
        )
        floors = {}
        for (contrast, shape, pixel_mm), case_worsts in zip(CASES, worsts, strict=True):
            name, worst = case_id(contrast, shape, pixel_mm), case_worsts[config]
            print(
                f"{name:34s} {worst['failures']:6.0f} {worst['dice']:7.4f} {worst['area_percent']:7.2f}"
                f" {worst['centroid_px']:8.2f} {worst['centroid_px'] * pixel_mm:8.3f}"
                f" {worst['median_area_signed_percent']:+14.2f} {worst['median_centroid_px']:15.2f}"
            )
            if needed := floors_for(pixel_mm, worst):
                floors[name] = needed
        print(f"\n#: target not met yet: floor = measured at {datetime.date.today()}")
        print(f'FLOORS["{config}"] = {{')
        for name, needed in floors.items():
            print(f'    "{name}": {needed},'.replace("inf", "math.inf").replace("'", '"'))
        print("}\n")


def _measure_worst(case: tuple[str, str, float]) -> dict[str, dict[str, float]]:
    import tempfile

    from usvs_tools.cli import run_usvs

    with tempfile.TemporaryDirectory() as workdir:
        return {config: worst_of(rows) for config, rows in measure_case(*case, Path(workdir), run_usvs).items()}


if __name__ == "__main__":
    main()
