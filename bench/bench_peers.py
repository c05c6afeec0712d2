#!/usr/bin/env python3
"""Peers benchmark (issue 16, point 7): `usvs segment` against scikit-image's morphological
Chan-Vese, morphological geodesic active contour and active_contour, and an OpenCV threshold
pipeline, each tuned to its best, on

(a) the real images of ../shared/data/real/targets.yaml from their seed circles: an object passes
    when the region holds >= 95 % of its `inner` ellipse and >= 95 % of the region lies inside `outer`;
(b) B-scans of the independent generator (python/usvs_tools/bmode_generator.py, exact truth) from a
    far seed (centre off by 30-40 % of the object's equivalent radius, radius 0.6-1.4 times it): Dice.

Every peer is tuned on a separate set of generated 0.2 mm images (a small grid of its parameters,
lengths in mm, the best mean Dice) and runs to convergence: the morphological snakes stop when their
level set changes by no more than a few pixels over 10 iterations, active_contour at its own
convergence test (0.1 px over 10 iterations) with a high iteration cap. `usvs segment` runs with the
shipped default config, untuned. Times are the median of 3 runs per image on one core: the peers' call
in this process (smoothing and gradients included), ours `usvs segment`'s time_ms (preprocessing and
the contour from the seed, without the process start).

Writes bench/PEERS.md. From the repository root (the benchmark venv of bench/requirements.txt):

    python3 -m venv /tmp/venv-bench && /tmp/venv-bench/bin/pip install -r bench/requirements.txt
    /tmp/venv-bench/bin/python bench/bench_peers.py --usvs build/usvs      # about 30 minutes
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core: set before numpy loads its BLAS
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import datetime
import functools
import itertools
import json
import math
import subprocess
import sys
import tempfile
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import imageio.v3 as iio
import numpy as np
import yaml
from skimage import draw, filters, segmentation

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from usvs_tools import bmode_generator as gen  # noqa: E402

REAL_DIR = ROOT.parent / "shared" / "data" / "real"
#: Pixel size of a real image whose file does not give one (the config's default).
DEFAULT_PIXEL_MM = 0.2
#: Pass criterion on the real images.
PASS_FRACTION = 0.95
#: Images: tuning on 0.2 mm (every contrast × shape, TUNE_INDICES), evaluation on every pixel size.
TUNE_INDICES = (100,)
EVAL_INDICES = (200,)
EVAL_PIXELS_MM = (0.1, 0.2, 0.3)
#: Morphological snakes: converged when at most max(MIN_CHANGED_PX, CHANGED_FRACTION · area)
#: pixels differ from the level set WINDOW iterations before; MAX_ITERATIONS caps a run.
WINDOW, MIN_CHANGED_PX, CHANGED_FRACTION, MAX_ITERATIONS = 10, 3, 0.001, 1000
#: active_contour: its iteration cap and convergence threshold [px] (skimage's test over 10 iterations).
SNAKE_MAX_ITERATIONS, SNAKE_CONVERGENCE = 20000, 0.1
#: Runs per image for its time (median); a peer's run longer than SLOW_MS is not repeated.
REPEATS, SLOW_MS = 3, 10000.0

Mask = np.ndarray
Seed = tuple[float, float, float]


# --- the peers ------------------------------------------------------------------------------


class _Converged(Exception):
    def __init__(self, u: np.ndarray, iterations: int):
        super().__init__()
        self.u, self.iterations = u, iterations


def until_converged(run: Callable[[Callable[[np.ndarray], None]], np.ndarray]) -> tuple[np.ndarray, int]:
    """Runs a morphological snake, run(iter_callback), until its level set stops changing
    (module constants); returns the level set and the iterations it took."""
    history: deque[np.ndarray] = deque(maxlen=WINDOW + 1)
    count = [0]

    def callback(u: np.ndarray) -> None:
        history.append(u.astype(bool))
        count[0] += 1
        if len(history) > WINDOW:
            changed = np.count_nonzero(history[0] != history[-1])
            if changed <= max(MIN_CHANGED_PX, CHANGED_FRACTION * history[-1].sum()):
                raise _Converged(history[-1], count[0] - 1)

    try:
        u = run(callback)
    except _Converged as done:
        return done.u, done.iterations
    return u.astype(bool), count[0] - 1


def dark_object(img: np.ndarray, seed: Seed) -> bool:
    """Whether the object under the seed is darker than its surroundings: the mean inside the
    seed circle against the ring from 1.5 to 2.5 radii (what `contrast: auto` decides from)."""
    v, u = np.mgrid[: img.shape[0], : img.shape[1]]
    d = np.hypot(u - seed[0], v - seed[1])
    return bool(img[d <= seed[2]].mean() < img[(d >= 1.5 * seed[2]) & (d <= 2.5 * seed[2])].mean())


def disk(shape: tuple[int, ...], seed: Seed) -> Mask:
    m = np.zeros(shape, bool)
    rr, cc = draw.disk((seed[1], seed[0]), seed[2], shape=shape)
    m[rr, cc] = True
    return m


def fill_polygon(rc: np.ndarray, shape: tuple[int, ...]) -> Mask:
    m = np.zeros(shape, bool)
    rr, cc = draw.polygon(rc[:, 0], rc[:, 1], shape=shape)
    m[rr, cc] = True
    return m


def chan_vese(img: np.ndarray, seed: Seed, pixel_mm: float, p: dict[str, Any]) -> tuple[Mask, int]:
    s = filters.gaussian(img, p["sigma_mm"] / pixel_mm) if p["sigma_mm"] > 0 else img
    return until_converged(
        lambda cb: segmentation.morphological_chan_vese(
            s,
            MAX_ITERATIONS,
            init_level_set=disk(img.shape, seed),
            smoothing=p["smoothing"],
            lambda1=p["lambda1"],
            lambda2=p["lambda2"],
            iter_callback=cb,
        )
    )


def geodesic(img: np.ndarray, seed: Seed, pixel_mm: float, p: dict[str, Any]) -> tuple[Mask, int]:
    g = segmentation.inverse_gaussian_gradient(img, alpha=p["alpha"], sigma=p["sigma_mm"] / pixel_mm)
    return until_converged(
        lambda cb: segmentation.morphological_geodesic_active_contour(
            g,
            MAX_ITERATIONS,
            init_level_set=disk(img.shape, seed),
            smoothing=p["smoothing"],
            threshold="auto",
            balloon=p["balloon"],
            iter_callback=cb,
        )
    )


def snake(img: np.ndarray, seed: Seed, pixel_mm: float, p: dict[str, Any]) -> tuple[Mask, int]:
    s = filters.gaussian(img, p["sigma_mm"] / pixel_mm, preserve_range=True)
    n = max(64, int(2 * math.pi * seed[2]))  # a point per pixel of the seed's circumference
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    init = np.stack([seed[1] + seed[2] * np.sin(t), seed[0] + seed[2] * np.cos(t)], axis=1)
    # w_line > 0 pulls towards bright: towards the object's own grey level.
    w_line = -p["w_line"] if dark_object(img, seed) else p["w_line"]
    rc = segmentation.active_contour(
        s,
        init,
        alpha=p["alpha"],
        beta=p["beta"],
        w_line=w_line,
        w_edge=1.0,
        gamma=p["gamma"],
        max_num_iter=SNAKE_MAX_ITERATIONS,
        convergence=SNAKE_CONVERGENCE,
    )
    return fill_polygon(rc, img.shape), -1


def opencv_threshold(img: np.ndarray, seed: Seed, pixel_mm: float, p: dict[str, Any]) -> tuple[Mask, int]:
    """Gaussian blur; Otsu (block_mm 0) or adaptive (Gaussian-weighted mean over block_mm) threshold on
    the object's side; opening and closing with a disc; the connected component under the seed (else the
    one overlapping the seed circle most), holes filled."""
    img8 = np.round(img * 255).astype(np.uint8)
    blur = cv2.GaussianBlur(img8, (0, 0), p["sigma_mm"] / pixel_mm)
    kind = cv2.THRESH_BINARY_INV if dark_object(img, seed) else cv2.THRESH_BINARY
    if p["block_mm"] == 0:
        _, fg = cv2.threshold(blur, 0, 255, kind + cv2.THRESH_OTSU)
    else:
        block = 2 * int(round(0.5 * p["block_mm"] / pixel_mm)) + 1
        fg = cv2.adaptiveThreshold(blur, 255, cv2.ADAPTIVE_THRESH_GAUSSIAN_C, kind, block, 0)
    radius = max(1, int(round(p["morph_mm"] / pixel_mm)))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    fg = cv2.morphologyEx(cv2.morphologyEx(fg, cv2.MORPH_OPEN, kernel), cv2.MORPH_CLOSE, kernel)
    _, labels = cv2.connectedComponents(fg, connectivity=8)
    u, v = int(round(seed[0])), int(round(seed[1]))
    label = labels[v, u]
    if label == 0:
        overlap = np.bincount(labels[disk(img.shape, seed)], minlength=labels.max() + 1)
        overlap[0] = 0
        label = int(overlap.argmax())
        if label == 0:
            return np.zeros(img.shape, bool), -1
    region = (labels == label).astype(np.uint8)
    holes = region.copy()
    flood = np.zeros((img.shape[0] + 2, img.shape[1] + 2), np.uint8)
    cv2.floodFill(holes, flood, (0, 0), 1)  # the outside of the region; the corner is outside it
    return (region > 0) | (holes == 0), -1


@dataclass(frozen=True)
class Peer:
    name: str
    run: Callable[[np.ndarray, Seed, float, dict[str, Any]], tuple[Mask, int]]
    grid: dict[str, list[Any]]

    def settings(self) -> list[dict[str, Any]]:
        keys = list(self.grid)
        return [dict(zip(keys, values, strict=True)) for values in itertools.product(*self.grid.values())]


#: The grids were narrowed from a first, wider pass (sigma_mm 0-2, alpha and balloon of both signs,
#: Otsu) to the neighbourhood of its best settings.
PEERS = [
    Peer(
        "skimage morph. Chan-Vese",
        chan_vese,
        {"sigma_mm": [0.0, 0.4], "smoothing": [2, 4], "lambda1": [1.0], "lambda2": [1.0, 2.0, 4.0]},
    ),
    Peer(
        "skimage morph. geodesic AC",
        geodesic,
        {"sigma_mm": [1.0, 2.0], "alpha": [100.0], "smoothing": [1, 2], "balloon": [0, 1, 2]},
    ),
    Peer(
        "skimage active_contour",
        snake,
        {"sigma_mm": [0.2, 0.4], "alpha": [0.003, 0.01, 0.03], "beta": [1.0, 3.0], "gamma": [0.01], "w_line": [0.0]},
    ),
    Peer(
        "OpenCV blur+threshold+morphology",
        opencv_threshold,
        {"sigma_mm": [0.4, 1.0], "block_mm": [0.0, 8.0, 16.0], "morph_mm": [0.4, 1.2]},
    ),
]
#: Ours with each shipped config that applies: the default (contour.intensity power) and the one for
#: B-scans of other scanners (intensity log), the reference of the time ratios.
OURS = {"ours, default config": None, "ours, real_bmode.yaml": ROOT / "config" / "segment" / "real_bmode.yaml"}
REFERENCE = "ours, real_bmode.yaml"


# --- images, seeds, scores ------------------------------------------------------------------


@dataclass
class Synthetic:
    name: str
    contrast: str
    index: int
    image: gen.BModeImage
    seed: Seed


def synthetic(indices: tuple[int, ...], pixels: tuple[float, ...]) -> list[Synthetic]:
    out = []
    for contrast, shape, pixel_mm, index in itertools.product(gen.CONTRASTS_DB, gen.SHAPES, pixels, indices):
        image = gen.case_image(shape, contrast, pixel_mm, index)
        key = [list(gen.CONTRASTS_DB).index(contrast), gen.SHAPES.index(shape), index, round(pixel_mm * 1000)]
        rng = np.random.default_rng(np.random.SeedSequence([16, 7, *key]))  # a seed circle of its own per image
        r = image.mean_radius_px
        phi, offset = rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 0.4) * r
        seed = (
            image.centroid_px[0] + offset * math.cos(phi),
            image.centroid_px[1] + offset * math.sin(phi),
            rng.uniform(0.6, 1.4) * r,
        )
        out.append(Synthetic(f"{contrast}-{shape}-{pixel_mm:g}mm-{index}", contrast, index, image, seed))
    return out


def ellipse_coverage(e: list[float], shape: tuple[int, ...]) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, 1024, endpoint=False)
    polygon = np.stack([e[0] + e[2] * np.cos(t), e[1] + e[3] * np.sin(t)], axis=1)
    return gen.polygon_coverage(polygon, shape[0], shape[1])


def real_verdict(region: np.ndarray, inner: np.ndarray, outer: np.ndarray) -> tuple[bool, float, float]:
    """(pass, fraction of inner covered, fraction of the region inside outer); region may be fractional."""
    region = region.astype(float)
    if region.sum() == 0:
        return False, 0.0, 0.0
    held = float(np.minimum(region, inner).sum() / inner.sum())
    inside = float(np.minimum(region, outer).sum() / region.sum())
    return held >= PASS_FRACTION and inside >= PASS_FRACTION, held, inside


def run_ours(
    usvs: str, config: Path | None, png: Path, seed: Seed, pixel_mm: float, workdir: Path
) -> tuple[np.ndarray | None, float]:
    """usvs segment from the seed, REPEATS times: (contour polygon (u, v) or None when it failed,
    median time_ms)."""
    out = workdir / "ours"
    cmd = [usvs, "segment", str(png), "--init", "%.3f,%.3f,%.3f" % seed, "--set", f"image.pixel_mm={pixel_mm}"]
    cmd += ["--config", str(config)] if config else []
    times = []
    for _ in range(REPEATS):
        r = subprocess.run(cmd + ["--out", str(out)], capture_output=True, text=True, stdin=subprocess.DEVNULL)
        if r.returncode not in (0, 1):
            raise SystemExit(f"bench_peers: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stderr}")
        times.append(json.loads((out / "features.json").read_text())["time_ms"])
    if r.returncode != 0:
        return None, float(np.median(times))
    return np.loadtxt(out / "contour.csv", delimiter=",", skiprows=1), float(np.median(times))


def timed(f: Callable[[], tuple[Mask, int]]) -> tuple[float, Mask, int]:
    """(median time [ms] of REPEATS runs, or of one beyond SLOW_MS; the mask; the iterations)."""
    times: list[float] = []
    while True:
        start = time.perf_counter()
        mask, iterations = f()
        times.append((time.perf_counter() - start) * 1e3)
        if len(times) == REPEATS or times[0] > SLOW_MS:
            return float(np.median(times)), mask, iterations


#: The tuning images of a worker process, made once by its initializer.
_TUNE_SET: list[Synthetic] = []


def _make_tune_set(indices: tuple[int, ...], step: int) -> None:
    _TUNE_SET[:] = synthetic(indices, (0.2,))[::step]


def score_setting(job: tuple[int, int]) -> tuple[int, int, float]:
    """Mean Dice of setting job[1] of peer job[0] over the tuning images (a worker process's job)."""
    peer = PEERS[job[0]]
    setting = peer.settings()[job[1]]
    dices = []
    for s in _TUNE_SET:
        mask, _ = peer.run(s.image.grey / 255.0, s.seed, s.image.pixel_mm, setting)
        dices.append(gen.mask_dice(mask, s.image.coverage))
    return job[0], job[1], float(np.mean(dices))


def tune(indices: tuple[int, ...], step: int, workers: int) -> dict[str, tuple[dict[str, Any], float]]:
    """Each peer's best setting on the tuning images (synthetic(indices, 0.2 mm)[::step]): {name: (setting,
    mean Dice)}."""
    jobs = [(i, j) for i, peer in enumerate(PEERS) for j in range(len(peer.settings()))]
    best: dict[str, tuple[dict[str, Any], float]] = {}
    with ProcessPoolExecutor(workers, initializer=_make_tune_set, initargs=(indices, step)) as pool:
        for done, (i, j, dice) in enumerate(pool.map(score_setting, jobs), 1):
            peer = PEERS[i]
            if peer.name not in best or dice > best[peer.name][1]:
                best[peer.name] = (peer.settings()[j], dice)
            print(f"bench_peers: tuning {done}/{len(jobs)}: {peer.name} {peer.settings()[j]}: {dice:.4f}", flush=True)
    return best


# --- the report -----------------------------------------------------------------------------


def git_commit() -> str:
    def git(*a: str) -> str:
        return subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True, text=True).stdout.strip()

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    return commit + (" + uncommitted changes" if git("status", "--porcelain", "--untracked-files=no") else "")


@dataclass
class Results:
    """What the evaluation measured, per method name."""

    names: list[str]
    times: dict[str, dict[str, list[float]]]  # set (synthetic, real) -> method -> ms per image
    dice: dict[str, dict[str, list[float]]]  # contrast and pixel size -> method -> Dice per image
    capped: dict[str, int]  # method -> runs that reached MAX_ITERATIONS
    iterations: dict[str, list[int]]  # method -> iterations per synthetic image
    real: list[tuple[str, dict[str, tuple[bool, float, float]]]]  # object -> method -> verdict
    slow: set[str]  # methods some of whose runs were too slow to repeat


def evaluate(
    args: argparse.Namespace,
    best: dict[str, tuple[dict[str, Any], float]],
    eval_set: list[Synthetic],
    targets: dict[str, Any],
) -> Results:
    names = list(OURS) + [p.name for p in PEERS]
    res = Results(
        names,
        {"synthetic": {n: [] for n in names}, "real": {n: [] for n in names}},
        {},
        {n: 0 for n in names},
        {p.name: [] for p in PEERS},
        [],
        set(),
    )

    def peers(img: np.ndarray, seed: Seed, pixel_mm: float, kind: str) -> dict[str, Mask]:
        masks = {}
        for peer in PEERS:
            t, mask, its = timed(functools.partial(peer.run, img, seed, pixel_mm, best[peer.name][0]))
            res.times[kind][peer.name].append(t)
            res.capped[peer.name] += its >= MAX_ITERATIONS
            if t > SLOW_MS:
                res.slow.add(peer.name)
            if its >= 0 and kind == "synthetic":
                res.iterations[peer.name].append(its)
            masks[peer.name] = mask
        return masks

    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        for n, s in enumerate(eval_set, 1):
            print(f"bench_peers: synthetic {n}/{len(eval_set)} {s.name}", flush=True)
            row = res.dice.setdefault(f"{s.contrast}, {s.image.pixel_mm:g} mm", {m: [] for m in names})
            png = workdir / "b.png"
            iio.imwrite(png, s.image.grey)
            for name, config in OURS.items():
                polygon, t = run_ours(args.usvs, config, png, s.seed, s.image.pixel_mm, workdir)
                res.times["synthetic"][name].append(t)
                row[name].append(0.0 if polygon is None else gen.dice(polygon, s.image.polygon_px))
            for name, mask in peers(s.image.grey / 255.0, s.seed, s.image.pixel_mm, "synthetic").items():
                row[name].append(gen.mask_dice(mask, s.image.coverage))

        for name, target in targets.items():
            print(f"bench_peers: real {name}", flush=True)
            png = Path(args.real) / target["image"]
            grey = iio.imread(png)
            if grey.ndim == 3:
                grey = np.round(grey[..., :3] @ [0.299, 0.587, 0.114]).astype(np.uint8)
            pixel_mm = target["pixel_mm"] or DEFAULT_PIXEL_MM
            seed = (float(target["seed"][0]), float(target["seed"][1]), float(target["seed"][2]))
            inner = ellipse_coverage(target["inner"], grey.shape)
            outer = ellipse_coverage(target["outer"], grey.shape)
            verdicts = {}
            for method, config in OURS.items():
                polygon, t = run_ours(args.usvs, config, png, seed, pixel_mm, workdir)
                res.times["real"][method].append(t)
                region = np.zeros(grey.shape) if polygon is None else gen.polygon_coverage(polygon, *grey.shape)
                verdicts[method] = real_verdict(region, inner, outer)
            for method, mask in peers(grey / 255.0, seed, pixel_mm, "real").items():
                verdicts[method] = real_verdict(mask, inner, outer)
            res.real.append((name, verdicts))
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--usvs", default="build/usvs")
    ap.add_argument("--real", default=str(REAL_DIR), help="folder of targets.yaml")
    ap.add_argument("--out", default=str(ROOT / "bench" / "PEERS.md"))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes for the tuning")
    ap.add_argument(
        "--quick", action="store_true", help="a smoke run: 3 tuning and 3 test images, 0.2 mm, 2 real objects"
    )
    args = ap.parse_args()
    started = time.time()
    load = os.getloadavg()

    step = len(gen.SHAPES) + 1 if args.quick else 1
    tune_set = synthetic(TUNE_INDICES, (0.2,))[::step]
    best = tune(TUNE_INDICES, step, args.workers)

    cpu = sorted(os.sched_getaffinity(0))[0]
    os.sched_setaffinity(0, {cpu})  # timing on one core; usvs inherits it
    eval_set = synthetic(EVAL_INDICES, (0.2,) if args.quick else EVAL_PIXELS_MM)[::step]
    real_dir = Path(args.real)
    targets = yaml.safe_load((real_dir / "targets.yaml").read_text()) if (real_dir / "targets.yaml").is_file() else {}
    if args.quick:
        targets = dict(list(targets.items())[:2])
    res = evaluate(args, best, eval_set, targets)
    write_report(args, best, tune_set, eval_set, res, load, started)


def write_report(
    args: argparse.Namespace,
    best: dict[str, tuple[dict[str, Any], float]],
    tune_set: list[Synthetic],
    eval_set: list[Synthetic],
    res: Results,
    load: tuple[float, float, float],
    started: float,
) -> None:
    usvs_version = subprocess.run([args.usvs, "--version"], capture_output=True, text=True).stdout.strip()
    built = datetime.datetime.fromtimestamp(Path(args.usvs).stat().st_mtime, datetime.UTC)
    usvs_version += f" (built {built:%Y-%m-%d %H:%M} UTC)"
    names = res.names
    lines = [
        "# Segmentation peers: ours against tuned scikit-image and OpenCV",
        "",
        "Generated by `bench/bench_peers.py` (issue 16, point 7; not part of CI); regenerate it from the repository",
        "root with `/tmp/venv-bench/bin/python bench/bench_peers.py --usvs build/usvs` (the venv of",
        "`bench/requirements.txt`, see the script's docstring).",
        "",
        f"Run {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC, git {git_commit()}, {usvs_version}; "
        f"load average before the run {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f} (2 cores, shared with other "
        "work: times are indicative). Timing on one core, median of %d runs per image (one run where it took "
        "over %.0f s)." % (REPEATS, SLOW_MS / 1e3),
        "",
        "**Method.** Every method starts from the same seed circle. The peers are tuned on %d generated"
        " 0.2 mm images (python/usvs_tools/bmode_generator.py: every contrast and shape, image %s) by a grid of"
        " their parameters, lengths in mm converted with each image's pixel size; the setting with the best"
        " mean Dice is kept for every image below, real ones included. They run to convergence: the"
        " morphological snakes until at most max(%d px, %.1f %% of the area) of the level set changes over %d"
        " iterations (cap %d), active_contour until its own test (%.1f px over 10 iterations, cap %d)."
        " Ours runs untuned with the shipped configs: the default (`contour.intensity: power`) and"
        " `config/segment/real_bmode.yaml` (`log` and the rank edge fit, the config for other scanners' images),"
        " `contrast: auto`; the peers"
        " are told the object's polarity where they need it (OpenCV's threshold side, active_contour's"
        " w_line sign) from the mean inside the seed against the ring around it."
        % (
            len(tune_set),
            ", ".join(str(i) for i in sorted({s.index for s in tune_set})),
            MIN_CHANGED_PX,
            100 * CHANGED_FRACTION,
            WINDOW,
            MAX_ITERATIONS,
            SNAKE_CONVERGENCE,
            SNAKE_MAX_ITERATIONS,
        ),
        "",
        "## Tuned settings",
        "",
        "| method | grid | chosen | tuning mean Dice | median iterations (synthetic) | runs at the cap |",
        "|---|---|---|---|---|---|",
    ]
    for peer in PEERS:
        setting, dice = best[peer.name]
        grid = "; ".join(f"{k} ∈ {{{', '.join(str(v) for v in vs)}}}" for k, vs in peer.grid.items() if len(vs) > 1)
        chosen = ", ".join(f"{k} = {v}" for k, v in setting.items())
        its = res.iterations[peer.name]
        median = str(int(np.median(its))) if its else "n/a"
        capped = str(res.capped[peer.name]) if its else "n/a"
        lines.append(f"| {peer.name} | {grid} | {chosen} | {dice:.4f} | {median} | {capped} |")

    lines += ["", "## Real images (../shared/data/real/targets.yaml)", ""]
    if res.real:
        lines += [
            "Pass: the region holds ≥ 95 % of `inner` and ≥ 95 % of it lies inside `outer`; each cell gives"
            " both fractions.",
            "",
            "| object | " + " | ".join(names) + " |",
            "|---|" + "---|" * len(names),
        ]
        for name, verdicts in res.real:
            cells = [
                ("**pass**" if ok else "fail") + f" ({100 * held:.0f} %, {100 * inside:.0f} %)"
                for ok, held, inside in (verdicts[n] for n in names)
            ]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        passed = [sum(v[n][0] for _, v in res.real) for n in names]
        lines.append("| **passed** | " + " | ".join(f"**{k} of {len(res.real)}**" for k in passed) + " |")
    else:
        lines.append(f"(skipped: {args.real}/targets.yaml is absent)")

    lines += [
        "",
        "## Independent synthetic images (Dice against the exact truth)",
        "",
        "%d images: every contrast × shape × pixel size, image %s of each, far seed (centre off by 30-40 %% of"
        " the equivalent radius, radius 0.6-1.4 times it). Each cell: mean Dice (min) over the shapes; a failed"
        " segmentation counts 0." % (len(eval_set), ", ".join(str(i) for i in EVAL_INDICES)),
        "",
        "| contrast, pixel | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for group, row in res.dice.items():
        lines.append(
            f"| {group} | " + " | ".join(f"{np.mean(row[n]):.4f} ({np.min(row[n]):.3f})" for n in names) + " |"
        )
    every = {n: [d for row in res.dice.values() for d in row[n]] for n in names}
    lines.append(
        "| **all** | " + " | ".join(f"**{np.mean(every[n]):.4f}** ({np.min(every[n]):.3f})" for n in names) + " |"
    )

    lines += [
        "",
        "## Time per image",
        "",
        "Median over the images of each image's time [ms] (ours: `usvs segment`'s time_ms, preprocessing and"
        " the contour from the seed, without the process start; the peers: their call, smoothing and gradients"
        " included), and its ratio to %s." % REFERENCE,
        "",
        "| method | synthetic ms | × ours | real ms | × ours |",
        "|---|---|---|---|---|",
    ]
    ref = {k: float(np.median(v[REFERENCE])) if v[REFERENCE] else math.nan for k, v in res.times.items()}
    for n in names:
        cells = []
        for k in ("synthetic", "real"):
            t = float(np.median(res.times[k][n])) if res.times[k][n] else math.nan
            cells += [f"{t:.2f}", f"{t / ref[k]:.0f}×" if t / ref[k] >= 10 else f"{t / ref[k]:.1f}×"]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    if res.slow:
        lines += ["", "Run once where a run took over %.0f s: %s." % (SLOW_MS / 1e3, ", ".join(sorted(res.slow)))]
    lines += ["", "The benchmark took %.0f s." % (time.time() - started)]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
