"""usvs features and usvs bench print the JSON of the contract."""
from __future__ import annotations

import json

import numpy as np

from conftest import DEFAULT_CONFIG


def test_features_at_the_desired_pose(usvs):
    r = usvs("features")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    s, s_true, L = np.array(j["s"]), np.array(j["s_true"]), np.array(j["L"])
    assert s.shape == (5,) and s_true.shape == (5,) and L.shape == (5, 6)
    # The measured section is the true one, to segmentation accuracy.
    assert abs(s[0] - s_true[0]) < 0.2e-3 and abs(s[1] - s_true[1]) < 0.2e-3
    assert abs(s[3] / s_true[3] - 1) < 0.03
    # The in-plane block of the paper's eq. (3).
    np.testing.assert_allclose(L[0, [0, 1, 5]], [-1, 0, s[1]], atol=1e-9)
    np.testing.assert_allclose(L[1, [0, 1, 5]], [0, -1, -s[0]], atol=1e-9)
    np.testing.assert_allclose(L[2, [0, 1, 5]], [0, 0, -1], atol=1e-9)
    assert 1 < j["cond_L"] < 1e5


def test_features_where_the_plane_misses_the_object(usvs):
    r = usvs("features", "--pose", "0,12,40,0,0,0")
    assert r.returncode == 1
    j = json.loads(r.stdout)
    assert j["s"] is None and j["s_true"] is None and j["L"] is None


def test_bench_prints_every_field(usvs):
    r = usvs("bench", DEFAULT_CONFIG, "--iterations", "30", "--skip-build")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    for stage in ("slice", "preprocess", "contour", "moments", "interaction", "control", "iteration"):
        assert j["stages"][stage]["median_ms"] > 0 and j["stages"][stage]["p95_ms"] >= j["stages"][stage]["median_ms"]
    assert j["iterations"] == 30 and j["image_px"] == [256, 256]
    assert j["peak_rss_mb"] > 0 and j["volume_load_s"] > 0 and j["volume_build_s"] is None
