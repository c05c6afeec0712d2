#!/usr/bin/env python3
"""Segmentation benchmark: our polar Fourier contour (`usvs segment`) against
scikit-image's active_contour, morphological_chan_vese and
morphological_geodesic_active_contour, and a blur + Otsu + largest-region baseline, on the
same simulated B-scans (`usvs slice --truth`), from the same far initial circle (the
paper's Fig. 2a: 1.75x the object's equivalent radius, offset by 20 % of it).
Prints time [ms] and Dice against the true section for each method, per scene.

    python3 -m venv /tmp/venv-bench && /tmp/venv-bench/bin/pip install -r bench/requirements.txt
    /tmp/venv-bench/bin/python bench/bench_segmentation.py --usvs build/usvs --bench-contour build-bench/bench_contour

With --bench-contour (bench/CMakeLists.txt builds it), a second table gives the contour's
tracking-update and cold-start medians on one core (taskset -c 0) for the three configs.
"""

import argparse
import functools
import json
import math
import os
import subprocess
import tempfile
import time

import imageio.v3 as iio
import numpy as np
from skimage import draw, filters, measure, segmentation

SCENES = {
    "egg in tissue (dark)": ["object.shape=egg"],
    "heart in water (bright)": [
        "object.shape=lobed",
        "ultrasound.background_echogenicity_db=-70",
        "ultrasound.object_echogenicity_db=0",
    ],
}


def dice(mask, truth):
    m = mask.astype(float)
    return 2 * np.minimum(m, truth).sum() / (m.sum() + truth.sum())


def far_circle(truth, rng):
    v, u = np.nonzero(truth > 0.5)
    r = math.sqrt(truth.sum() / math.pi)
    phi = rng.uniform(0, 2 * math.pi)
    return u.mean() + 0.2 * r * math.cos(phi), v.mean() + 0.2 * r * math.sin(phi), 1.75 * r


def disk(shape, c):
    m = np.zeros(shape, bool)
    rr, cc = draw.disk((c[1], c[0]), c[2], shape=shape)
    m[rr, cc] = True
    return m


def timed(f, repeat=3):
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, (time.perf_counter() - t) * 1e3)
    return best, out


def ours(args, image_path, c, workdir):
    out = os.path.join(workdir, "seg")
    times = []
    for _ in range(5):
        r = subprocess.run(
            [args.usvs, "segment", image_path, "--out", out, "--init", "%f,%f,%f" % c]
            + sum([["--set", s] for s in args.sets], []),
            capture_output=True,
            text=True,
        )
        if r.returncode != 0:
            return float("nan"), None, r.stderr.strip()
        times.append(json.load(open(os.path.join(out, "features.json")))["time_ms"])
    uv = np.loadtxt(os.path.join(out, "contour.csv"), delimiter=",", skiprows=1)
    mask = np.zeros(iio.imread(image_path).shape, bool)
    rr, cc = draw.polygon(uv[:, 1], uv[:, 0], shape=mask.shape)
    mask[rr, cc] = True
    return float(np.median(times)), mask, ""


def snake(img, c):
    t = np.linspace(0, 2 * np.pi, 200)
    init = np.stack([c[1] + c[2] * np.sin(t), c[0] + c[2] * np.cos(t)], axis=1)
    s = segmentation.active_contour(
        filters.gaussian(img, 3, preserve_range=True),
        init,
        alpha=0.01,
        beta=1.0,
        w_line=0,
        w_edge=1,
        gamma=0.01,
        max_num_iter=1000,
    )
    m = np.zeros(img.shape, bool)
    rr, cc = draw.polygon(s[:, 0], s[:, 1], shape=img.shape)
    m[rr, cc] = True
    return m


def chan_vese(img, c):
    return segmentation.morphological_chan_vese(
        filters.gaussian(img, 2), 60, init_level_set=disk(img.shape, c), smoothing=2
    ).astype(bool)


def geodesic(img, c):
    g = segmentation.inverse_gaussian_gradient(filters.gaussian(img, 2), alpha=100, sigma=2)
    return segmentation.morphological_geodesic_active_contour(
        g, 150, init_level_set=disk(img.shape, c), smoothing=2, balloon=-1, threshold="auto"
    ).astype(bool)


def otsu_largest(img, c):
    s = filters.gaussian(img, 3, preserve_range=True)
    t = filters.threshold_otsu(s)
    v, u = int(round(c[1])), int(round(c[0]))
    cls = s < t if s[min(max(v, 0), img.shape[0] - 1), min(max(u, 0), img.shape[1] - 1)] < t else s >= t
    lab = measure.label(cls)
    props = [p for p in measure.regionprops(lab) if p.area > 50]
    best = min(props, key=lambda p: (p.centroid[0] - c[1]) ** 2 + (p.centroid[1] - c[0]) ** 2 - 10 * p.area)
    return lab == best.label


def speed_table(args):
    """Tracking and cold-start medians of the polar contour, one core, preprocessing included."""
    configs = ["config/egg_simulation.yaml", "config/ellipsoid_exact.yaml", "config/heart_exvivo.yaml"]
    r = subprocess.run(
        ["taskset", "-c", "0", args.bench_contour] + configs + ["--set", "volume.cache_dir=" + args.cache],
        capture_output=True,
        text=True,
        check=True,
    )
    print("\npolar contour speed, one core (taskset -c 0), preprocessing included")
    print("  %-30s %14s %8s %16s %8s" % ("config", "tracking ms", "steps", "cold start ms", "steps"))
    for line in r.stdout.splitlines():
        j = json.loads(line)
        print(
            "  %-30s %14.3f %8d %16.3f %8d"
            % (
                os.path.basename(j["config"]),
                j["tracking_median_ms"],
                j["tracking_steps_median"],
                j["cold_start_median_ms"],
                j["cold_start_steps_median"],
            )
        )


METHODS = [
    ("ours (usvs segment)", None),
    ("skimage active_contour", snake),
    ("skimage morph. Chan-Vese", chan_vese),
    ("skimage morph. geodesic AC", geodesic),
    ("blur+Otsu+largest (skimage)", otsu_largest),
]
#: The scikit-image contours the speed-up is taken against (not the Otsu baseline).
SKIMAGE_CONTOURS = [name for name, _ in METHODS[1:4]]


def compare(args):
    """Every method on args.images poses per scene: {scene: {method: (times_ms, dices)}} and
    the messages of the poses where ours failed. args: usvs, images, cache."""
    rng = np.random.default_rng(1)
    results, failures = {}, []
    with tempfile.TemporaryDirectory() as workdir:
        for scene, sets in SCENES.items():
            args.sets = sets + ["volume.cache_dir=" + args.cache]
            rows: dict[str, tuple[list[float], list[float]]] = {name: ([], []) for name, _ in METHODS}
            for _ in range(args.images):
                pose = "%g,%g,%g,%g,%g,%g" % (
                    rng.uniform(-2, 2),
                    5 + rng.uniform(-1, 1),
                    4 + rng.uniform(-1.5, 1.5),
                    4 + rng.uniform(-3, 3),
                    -6 + rng.uniform(-3, 3),
                    rng.uniform(-10, 10),
                )
                img_path, truth_path = os.path.join(workdir, "b.png"), os.path.join(workdir, "t.png")
                subprocess.run(
                    [args.usvs, "slice", "--pose", pose, "--out", img_path, "--truth", truth_path]
                    + sum([["--set", s] for s in args.sets], []),
                    check=True,
                    capture_output=True,
                )
                img = iio.imread(img_path).astype(float) / 255.0
                truth = iio.imread(truth_path).astype(float) / 255.0
                c = far_circle(truth, rng)
                for name, f in METHODS:
                    if f is None:
                        t, mask, err = ours(args, img_path, c, workdir)
                        if mask is None:
                            failures.append("%s, pose %s: %s" % (scene, pose, err))
                            continue
                    else:
                        t, mask = timed(functools.partial(f, img, c), repeat=1 if f is snake else 3)
                    rows[name][0].append(t)
                    rows[name][1].append(dice(mask, truth))
            results[scene] = rows
    return results, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--usvs", default="build/usvs")
    ap.add_argument("--images", type=int, default=4, help="poses per scene")
    ap.add_argument("--cache", default=".usvs_cache", help="volume.cache_dir")
    ap.add_argument("--bench-contour", default="", help="bench_contour executable (speed table; empty: skip)")
    args = ap.parse_args()
    if args.bench_contour:
        speed_table(args)
    results, failures = compare(args)
    for failure in failures:
        print("  ours failed on", failure)
    for scene, rows in results.items():
        print("\n%s, %d images 256x256, far initial circle (1.75 r, offset 0.2 r)" % (scene, args.images))
        print("  %-30s %12s %10s %10s" % ("method", "median ms", "mean Dice", "min Dice"))
        for name, _ in METHODS:
            t, d = rows[name]
            if d:
                print("  %-30s %12.3f %10.4f %10.4f" % (name, np.median(t), np.mean(d), np.min(d)))
        ref = min(np.median(rows[n][0]) for n in SKIMAGE_CONTOURS if rows[n][0])
        print(
            "  speed-up of ours over the fastest scikit-image contour: %.0fx"
            % (ref / np.median(rows[METHODS[0][0]][0]))
        )


if __name__ == "__main__":
    main()
