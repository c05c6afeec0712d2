"""The contour on real ultrasound DICOMs the project can ship: the files of the PyPI package
pydicom-data. Every object of real_objects.yaml (cardiac chambers of a cine, bounds placed by eye)
is segmented with config/segment/real_bmode.yaml from the seed a user's click gives, as a circle and as a
point alone, and judged by the criterion of targets.py. Where real_objects.yaml expects a seed to
fail, the failure must stay honest: exit 1 with a failure status and no contour, or a converged
region that the criterion rejects; either is reported as an expected failure with what was
measured, and the test fails as soon as that object passes, so that the yaml is updated."""

from __future__ import annotations

import importlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from targets import MIN_CLICKS_PASSED, fractions, judge_clicks, passes, region_mask
from usvs_tools import cli

OBJECTS = Path(__file__).with_name("real_objects.yaml")
CONFIG = cli.SOURCE_ROOT / "config" / "segment" / "real_bmode.yaml"
SEEDS = ("circle", "point")


def objects() -> dict[str, dict[str, Any]]:
    objects: dict[str, dict[str, Any]] = yaml.safe_load(OBJECTS.read_text())
    return objects


def pydicom_data_file(name: str) -> Path:
    """The file `name` of pydicom-data, through the package's DataStore; skips where it is absent."""
    try:
        data_store = importlib.import_module("data_store")
    except ImportError:
        pytest.skip("pydicom-data is not installed (pip install pydicom-data): no shipped real DICOMs")
    return Path(data_store.DataStore().get_path(name))


def cases() -> Iterator[pytest.ParameterSet]:
    """(name, seed) of every object and seed; a known miss may only end in the test's own
    pytest.xfail (any other exception fails), and fails the suite when it passes (strict)."""
    for name, target in sorted(objects().items()):
        for seed in SEEDS:
            known_miss = pytest.mark.xfail(
                raises=pytest.xfail.Exception,
                strict=True,
                reason=f"real_objects.yaml: {name} expected to fail from a {seed}; if it passes, set it to pass",
            )
            marks = [known_miss] if target["expected"][seed] == "fail" else []
            yield pytest.param(name, seed, marks=marks, id=f"{name}-{seed}")


def test_objects_are_well_formed() -> None:
    for name, target in objects().items():
        assert set(target) == {"file", "frame", "description", "seed", "inner", "outer", "expected"}, name
        assert len(target["seed"]) == 3 and len(target["inner"]) == 4 and len(target["outer"]) == 4, name
        assert set(target["expected"]) == set(SEEDS), name
        assert set(target["expected"].values()) <= {"pass", "fail"}, name
    assert len(objects()) >= 3


@pytest.mark.parametrize(("name", "seed"), list(cases()))
def test_shipped_real_object_is_segmented_from_a_click(usvs, tmp_path, name, seed):
    target = objects()[name]
    image = pydicom_data_file(target["file"])
    init = target["seed"] if seed == "circle" else target["seed"][:2]
    args = ["--frame", target["frame"], "--config", CONFIG, "--init", ",".join(str(x) for x in init)]
    r = usvs("segment", image, *args, "--out", tmp_path)
    assert r.returncode in (0, 1), f"{name}: exit {r.returncode}, not a segmentation's outcome\n{r.stderr}"
    features = json.loads((tmp_path / "features.json").read_text())
    assert features["frame"] == target["frame"], name
    expected_fail = target["expected"][seed] == "fail"

    if r.returncode == 1:
        assert features["status"] != "converged" and features["message"], f"{name}: exit 1 without a failure status"
        assert not (tmp_path / "contour.csv").exists(), f"{name}: a failed segmentation wrote a contour"
        miss = f"{name} from a {seed}: exit 1, {features['status']}: {features['message']}"
        if expected_fail:
            pytest.xfail(miss)
        pytest.fail(miss)

    assert features["status"] == "converged", name
    shape = tuple(features["image_size_px"][::-1])
    covered, inside = fractions(region_mask(tmp_path / "contour.csv", shape), target["inner"], target["outer"])
    if not passes(covered, inside):
        miss = f"{name} from a {seed}: converged, but {covered:.1%} of the inner ellipse covered, {inside:.1%} inside"
        if expected_fail:
            pytest.xfail(miss)
        pytest.fail(miss)


@pytest.mark.parametrize("name", sorted(n for n, t in objects().items() if t["expected"]["circle"] == "pass"))
def test_shipped_real_object_is_segmented_from_a_hand_placed_click(usvs, tmp_path, name):
    """The objects that pass from their seed circle also pass from most circles a less careful hand
    gives about it."""
    target = objects()[name]
    image = pydicom_data_file(target["file"])
    args = ["--frame", target["frame"], "--config", CONFIG]
    passed, report = judge_clicks(usvs, name, image, args, target, tmp_path)
    assert passed >= MIN_CLICKS_PASSED, report
