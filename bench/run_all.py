#!/usr/bin/env python3
"""The performance report of usvs, printed and written to bench/RESULTS.md:

- the machine it ran on (CPU, cores, caches, date, git commit, load before the run);
- the machine's roofs on one core: streaming-copy memory bandwidth over a buffer the size of
  the B-mode volume, and the float32 matrix-product rate;
- the cost of one loop iteration, stage by stage (`usvs bench`), against the paper's 40 ms
  (25 Hz) budget;
- how the iteration grows with the image size (128² to 1024², same field of view), the
  harmonics h and the contour samples N;
- the contour's speed against its targets: a frame's tracking update at 256² and 1024², a cold
  start from a seed;
- what bounds each stage (memory traffic for the slice, arithmetic for the preprocessing,
  the scalar chain of its image reads for the contour) and how close the stage runs to that
  bound;
- our segmentation against scikit-image's active_contour, morphological_chan_vese and
  morphological_geodesic_active_contour on the same B-scans (bench_segmentation.py): time
  ratio and Dice.

Everything runs pinned to one core (the first this process may use), usvs included. The list of
stages and the C++ constants the models need (the contour's rings, the blur's taps) are read from
`usvs bench`'s JSON; only the stages the report models are named here, and checked against it.
Regenerate the report, on an idle machine, from the repository root:

    python3 -m venv /tmp/venv-bench && /tmp/venv-bench/bin/pip install -r bench/requirements.txt
    /tmp/venv-bench/bin/python bench/run_all.py --usvs build/usvs     # about 3 minutes

--quick (few iterations, two sizes, OpenIGTLink at 256² only) with --no-segmentation needs only numpy and PyYAML (the
project's .venv has both); python_tests/test_features_bench.py runs it so, into a scratch file:

    .venv/bin/python bench/run_all.py --usvs build/usvs --quick --no-segmentation --out /tmp/RESULTS.md
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core: set before numpy loads its BLAS
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import datetime
import importlib.util
import json
import math
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
BUDGET_MS = 40.0  # the paper's loop: 25 Hz
#: The stages whose bound the report models, and the whole iteration; `usvs bench` names every
#: stage, in loop order, as the keys of its "stages" object.
MODELLED_STAGES = ("slice", "preprocess", "contour")
ITERATION = "iteration"
#: Reference geometry of the default config: the field of view is kept at 256 × 0.2 mm.
REF_WIDTH_PX, REF_PIXEL_MM = 256, 0.2
#: The machine counts as idle when its 1-minute load average before the run is below this.
IDLE_LOAD = 0.3


class Report:
    """Markdown lines, printed as they come and written at the end."""

    def __init__(self):
        self.lines = []

    def add(self, *lines):
        for line in lines:
            print(line, flush=True)
            self.lines.append(line)

    def table(self, header, rows):
        self.add("| " + " | ".join(header) + " |", "|" + "---|" * len(header))
        for row in rows:
            self.add("| " + " | ".join(str(c) for c in row) + " |")
        self.add("")

    def write(self, path):
        Path(path).write_text("\n".join(self.lines) + "\n")


def log(msg):
    print("run_all: " + msg, file=sys.stderr, flush=True)


# --- the machine --------------------------------------------------------------------------


def cpu_model():
    """CPU 0's model name, family and model numbers and widest vector extension (/proc/cpuinfo)."""
    info = {}
    for line in Path("/proc/cpuinfo").read_text().split("\n\n")[0].splitlines():
        key, _, value = line.partition(":")
        info[key.strip()] = value.strip()
    flags = info.get("flags", "").split()
    vector = next((v for f, v in (("avx512f", "AVX-512"), ("avx2", "AVX2"), ("sse4_2", "SSE4.2")) if f in flags), "")
    return "%s (family %s, model %s%s)" % (
        info.get("model name", platform.processor() or "unknown"),
        info.get("cpu family", "?"),
        info.get("model", "?"),
        ", " + vector if vector else "",
    )


def caches():
    """The caches of CPU 0, e.g. 'L1d 48K, L1i 64K, L2 2048K, L3 ...', from sysfs."""
    out = []
    for d in sorted(Path("/sys/devices/system/cpu/cpu0/cache").glob("index*")):
        level, kind, size = ((d / f).read_text().strip() for f in ("level", "type", "size"))
        out.append("L%s%s %s" % (level, {"Data": "d", "Instruction": "i"}.get(kind, ""), size))
    return ", ".join(out) or "unknown"


def cpu_hz():
    """Nominal clock of CPU 0 [Hz] (/proc/cpuinfo's cpu MHz; nan when absent)."""
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("cpu MHz"):
            return float(line.split(":", 1)[1]) * 1e6
    return float("nan")


def cache_bytes(level):
    """Size of CPU 0's data or unified cache of a level [B] (0 when sysfs does not say)."""
    for d in Path("/sys/devices/system/cpu/cpu0/cache").glob("index*"):
        if (d / "level").read_text().strip() == str(level) and (d / "type").read_text().strip() != "Instruction":
            size = (d / "size").read_text().strip()
            return int(size[:-1]) * {"K": 2**10, "M": 2**20}[size[-1]] if size[-1] in "KM" else int(size)
    return 0


def git_commit():
    def git(*a):
        return subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True, text=True).stdout.strip()

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    return commit + (" + uncommitted changes" if git("status", "--porcelain", "--untracked-files=no") else "")


def mem_total_gib():
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal"):
            return int(line.split()[1]) / 2**20
    return float("nan")


# --- the roofs ----------------------------------------------------------------------------


def copy_bandwidth(nbytes, repeat):
    """Streaming copy of nbytes on this core: the best [GB/s], counting each byte read and written."""
    src = np.full(nbytes, 7, np.uint8)
    dst = np.empty_like(src)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        np.copyto(dst, src)
        best = min(best, time.perf_counter() - t)
    return 2 * nbytes / best / 1e9


def gemm_rate(n, dtype, repeat=5):
    """Best rate of an n × n matrix product on this core [GFLOP/s] (2n³ flops)."""
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((n, n)).astype(dtype), rng.standard_normal((n, n)).astype(dtype)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        a @ b
        best = min(best, time.perf_counter() - t)
    return 2 * n**3 / best / 1e9


# --- usvs bench ---------------------------------------------------------------------------


def bench(args, iterations, sets=(), build=False):
    """One `usvs bench` run: its JSON (status 'stopped' when the loop stopped early)."""
    cmd = [args.usvs, "bench", str(args.config), "--iterations", str(iterations)]
    cmd += [] if build else ["--skip-build"]
    for s in list(sets) + ["volume.cache_dir=" + str(args.cache)]:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if r.returncode not in (0, 1) or not r.stdout.strip():
        raise SystemExit("run_all: %s failed (exit %d):\n%s" % (" ".join(cmd), r.returncode, r.stderr))
    j = json.loads(r.stdout)
    if r.returncode == 1:
        j["status"] = "stopped after %d: %s" % (j["iterations"], (r.stderr.strip().splitlines() or ["?"])[-1])
    return j


def reported(j: dict[str, Any], *keys: str) -> Any:
    """j[keys[0]][keys[1]]...: a value `usvs bench` reports; one it does not stops the report."""
    value: Any = j
    for i, key in enumerate(keys):
        if not isinstance(value, dict) or key not in value:
            raise SystemExit("run_all: usvs bench reports no %s (this script needs it)" % ".".join(keys[: i + 1]))
        value = value[key]
    return value


def stage_names(j: dict[str, Any]) -> list[str]:
    """The stages of a `usvs bench` run in loop order (its "stages" keys), the whole iteration last."""
    names = [s for s in reported(j, "stages") if s != ITERATION]
    missing = [s for s in (*MODELLED_STAGES, ITERATION) if s not in j["stages"]]
    if missing:
        raise SystemExit("run_all: usvs bench reports no stage %s (it has %s)" % (", ".join(missing), ", ".join(names)))
    return names + [ITERATION]


def best_of(runs, stage, key="median_ms"):
    """The least of the runs' values of a stage [ms]: another process sharing the core slows
    some runs down, never speeds one up."""
    return float(min(r["stages"][stage][key] for r in runs))


def repeated(args, iterations, sets=(), repeat=1):
    return [bench(args, iterations, sets) for _ in range(repeat)]


def image_sets(config, width):
    """Overrides for a square image of width px over the default field of view (the contour's
    lengths are in mm, so it sees the same physical scales at every pixel size)."""
    f = width / REF_WIDTH_PX
    return ["image.width_px=%d" % width, "image.height_px=%d" % width, "image.pixel_mm=%g" % (REF_PIXEL_MM / f)]


def growth_exponent(x, y):
    """p of the least-squares fit y ∝ x^p on log-log axes."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


# --- what bounds each stage ---------------------------------------------------------------


def rotation(theta_u_deg):
    """Rotation matrix of a θu vector [deg] (Rodrigues)."""
    w = np.radians(np.asarray(theta_u_deg, float))
    t = np.linalg.norm(w)
    if t < 1e-12:
        return np.eye(3)
    k = w / t
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def volume_geometry(config):
    """Size (voxels along x, y, z), origin [mm] and spacing [mm] of the synthetic volume
    (SpeckleSimulator.cpp: n = ⌊(max − min)/voxel⌋ + 1, voxel 0 at min)."""
    v = config["volume"]
    lo, hi, d = (np.asarray(v[k], float) for k in ("min_mm", "max_mm", "voxel_mm"))
    return np.floor((hi - lo) / d).astype(int) + 1, lo, d


def slice_traffic(config, width, height, pixel_mm):
    """What the slicer touches for one B-scan at probe.desired (Slicer.cpp: 8 voxels per pixel,
    trilinear): (bytes requested, distinct 64-byte volume lines × 64 + image written + noise read) [B]."""
    size, origin, spacing = volume_geometry(config)
    pose = config["probe"]["desired"]
    R, t = rotation(pose["rotation_deg"]), np.asarray(pose["position_mm"], float)
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    xy = np.stack([(u.ravel() - (width - 1) / 2) * pixel_mm, v.ravel() * pixel_mm], axis=1)
    q = ((t + xy @ R[:, :2].T) - origin) / spacing
    inside = np.all((q >= 0) & (q < size - 1), axis=1)
    i = np.floor(q[inside]).astype(np.int64)
    sy, sz = int(size[0]), int(size[0]) * int(size[1])
    base = i[:, 2] * sz + i[:, 1] * sy + i[:, 0]
    corners = np.concatenate([base + d for d in (0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1)])
    lines = np.unique(corners // 64).size
    return 8 * int(inside.sum()), 64 * lines + 2 * width * height


def preprocess_flops(taps: int, width: int, height: int) -> int:
    """A separable blur with a kernel of `taps` taps: 2 passes × 2 flops (multiply, add) per tap per pixel."""
    return 4 * taps * width * height


def tracking_reads(samples: int, band_rings: int) -> int:
    """Bilinear reads of J in one tracking step (PolarContour::step): per sample the force's read
    at the curve and band_rings equal-area rings in each of the inner and outer band means."""
    return samples * (1 + 2 * band_rings)


# --- the report ---------------------------------------------------------------------------


def machine_section(rep, args, load_before):
    idle = load_before[0] < IDLE_LOAD
    rep.add("## Machine", "")
    rep.table(
        ["", ""],
        [
            ["CPU", cpu_model()],
            ["cores", "%s (%s), %.0f MHz" % (os.cpu_count() or "?", platform.machine(), cpu_hz() / 1e6)],
            ["caches", caches()],
            ["memory", "%.1f GiB" % mem_total_gib()],
            ["date", datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")],
            ["git commit", git_commit()],
            [
                "usvs",
                "%s (%s), built %s"
                % (
                    os.path.relpath(args.usvs, ROOT) if args.usvs.startswith(str(ROOT)) else args.usvs,
                    subprocess.run([args.usvs, "--version"], capture_output=True, text=True).stdout.strip(),
                    datetime.datetime.fromtimestamp(Path(args.usvs).stat().st_mtime, datetime.UTC).strftime(
                        "%Y-%m-%d %H:%M UTC"
                    ),
                ),
            ],
            ["load average before the run (1, 5, 15 min)", "%.2f, %.2f, %.2f" % load_before],
            [
                "idle",
                "yes"
                if idle
                else "**no: the machine was shared while this ran; the times are contended "
                "(upper bounds), regenerate on an idle machine**",
            ],
            ["pinned to", "CPU %d (this script and every usvs it runs)" % args.cpu],
        ],
    )


def roofs_section(rep, args, config):
    size, _, _ = volume_geometry(config)
    nbytes = int(np.prod(size))
    log("memory bandwidth (copy of %.0f MB)" % (nbytes / 1e6))
    bw = copy_bandwidth(nbytes, 3 if args.quick else 20)
    n = 384 if args.quick else 1536
    log("matrix products %d x %d" % (n, n))
    roofs = {"bandwidth_gb_s": bw, "sgemm_gflop_s": gemm_rate(n, np.float32)}
    rep.add("## The machine's roofs (one core)", "")
    rep.table(
        ["roof", "measured", "how"],
        [
            [
                "memory bandwidth",
                "%.1f GB/s" % bw,
                "best of repeated `numpy.copyto` of %.0f MB (the volume's size), bytes read + written" % (nbytes / 1e6),
            ],
            [
                "float32 arithmetic",
                "%.1f GFLOP/s" % roofs["sgemm_gflop_s"],
                "best %d³ matrix product (BLAS, one thread)" % n,
            ],
        ],
    )
    return roofs


def stages_section(rep, args):
    iterations, repeat = (30, 1) if args.quick else (1000, 5)
    log("usvs bench: %d x %d iterations" % (repeat, iterations))
    runs = [bench(args, iterations, build=not args.quick)] + repeated(args, iterations, repeat=repeat - 1)
    it = best_of(runs, ITERATION)
    rep.add(
        "## One iteration, stage by stage",
        "",
        "`taskset -c %d %s bench %s --iterations %d`, the least over %d run(s) of each run's median and p95:"
        % (
            args.cpu,
            Path(args.usvs).name,
            args.config.relative_to(ROOT) if args.config.is_relative_to(ROOT) else args.config,
            iterations,
            repeat,
        ),
        "",
    )
    rep.table(
        ["stage", "median ms", "p95 ms", "share of the iteration"],
        [
            [
                s,
                "%.3f" % best_of(runs, s),
                "%.3f" % best_of(runs, s, "p95_ms"),
                "%.0f %%" % (100 * best_of(runs, s) / it) if s != ITERATION else "",
            ]
            for s in stage_names(runs[0])
        ],
    )
    j = runs[0]
    build = j["volume_build_s"]
    rep.add(
        "Image %d × %d px, contour h = %d, N = %d (%d steps per frame, median); peak RSS %.0f MiB; volume "
        "load %.2f s%s."
        % (
            j["image_px"][0],
            j["image_px"][1],
            j["contour"]["harmonics"],
            j["contour"]["samples"],
            j["contour"]["steps_median"],
            j["peak_rss_mb"],
            j["volume_load_s"],
            ", fresh build %.1f s" % build if build is not None else "",
        ),
        "",
        "**Against the paper's budget:** the whole iteration takes %.2f ms (p95 %.2f ms), %.0f times inside the "
        "%.0f ms of the paper's 25 Hz loop (p95: %.0f times)."
        % (
            it,
            best_of(runs, ITERATION, "p95_ms"),
            BUDGET_MS / it,
            BUDGET_MS,
            BUDGET_MS / best_of(runs, ITERATION, "p95_ms"),
        ),
        "",
    )
    return runs


def scaling_section(rep, args, config):
    iterations, repeat = (20, 1) if args.quick else (200, 3)
    sizes = [128, 256] if args.quick else [128, 256, 512, 1024]
    harmonics = [4, 8] if args.quick else [2, 4, 8, 16, 32]
    samples = [32, 64] if args.quick else [32, 64, 128, 256, 512]
    n_for_h = max(4 * max(harmonics), config["contour"]["samples"])
    cases = (
        [("image", w, image_sets(config, w)) for w in sizes]
        + [("harmonics", h, ["contour.harmonics=%d" % h, "contour.samples=%d" % n_for_h]) for h in harmonics]
        + [("samples", n, ["contour.samples=%d" % n]) for n in samples]
    )
    rows, table = [], []
    for kind, x, sets in cases:
        log("scaling: %s = %d" % (kind, x))
        runs = repeated(args, iterations, sets, repeat)
        j = runs[0]
        steps = int(np.median([r["contour"]["steps_median"] for r in runs]))
        row = {
            "kind": kind,
            "x": x,
            "image": j["image_px"][0],
            "h": j["contour"]["harmonics"],
            "N": j["contour"]["samples"],
            "steps": steps,
            "status": j["status"],
            "band_rings": reported(j, "contour", "band_rings"),
            "kernel_taps": reported(j, "preprocess", "kernel_taps"),
            "ms": {s: best_of(runs, s) for s in stage_names(j)},
            "tracking_ms": min(reported(r, "tracking", "median_ms") for r in runs),
        }
        rows.append(row)
        table.append(
            [
                "%d²" % row["image"],
                row["h"],
                row["N"],
                "%.3f" % row["ms"]["slice"],
                "%.3f" % row["ms"]["preprocess"],
                "%.3f" % row["ms"]["contour"],
                row["steps"],
                "%.1f" % (1e3 * row["ms"]["contour"] / max(row["steps"], 1)),
                "%.3f" % row["ms"][ITERATION],
                "%.0f×" % (BUDGET_MS / row["ms"][ITERATION]),
                row["status"],
            ]
        )
    rep.add(
        "## Scaling",
        "",
        "`usvs bench --iterations %d`, each time the least of %d run(s)' medians. Image sizes over the same "
        "field of view (%.1f mm square: `image.pixel_mm` = %g × %d / width); the contour's lengths are in mm, so "
        "it sees the same physical scales at every size; the harmonics at N = %d; the samples at h = %d."
        % (
            iterations,
            repeat,
            REF_WIDTH_PX * REF_PIXEL_MM,
            REF_PIXEL_MM,
            REF_WIDTH_PX,
            n_for_h,
            config["contour"]["harmonics"],
        ),
        "",
    )
    rep.table(
        [
            "image",
            "h",
            "N",
            "slice ms",
            "preprocess ms",
            "contour ms",
            "steps",
            "µs per step",
            "iteration ms",
            "inside 40 ms",
            "status",
        ],
        table,
    )

    def exponent(kind, stage, per_step=False):
        rs = [r for r in rows if r["kind"] == kind]
        y = [r["ms"][stage] / (max(r["steps"], 1) if per_step else 1) for r in rs]
        return growth_exponent([r["x"] for r in rs], y)

    ref = next(r for r in rows if r["kind"] == "image" and r["image"] == REF_WIDTH_PX)
    big = sorted((s for s in ref["ms"] if s != ITERATION), key=lambda s: -ref["ms"][s])[:2]
    rep.add(
        "**How it grows.** Fitted as cost ∝ x^p over each sweep. Against the image width the iteration grows "
        "with p = %.2f. The slice (p = %.2f) touches every pixel: p = 2 is its model, fixed costs pull it below "
        "on small images. The preprocessing (p = %.2f) blurs every pixel with taps that grow with the scaled σ: "
        "its model is pixels × taps, p = 3. The contour (p = %.2f, per step p = %.2f) reads the image only at "
        "its samples, so its flops do not depend on the image; what grows is the cost of those reads once the "
        "float image (4 bytes a pixel) outgrows the caches, and its fixed per-frame work spread over fewer "
        "steps. Against the harmonics h the contour per step grows with p = %.2f and the iteration with "
        "p = %.2f: only the products N × (2h+1) grow with h. Against the samples N the contour per step grows "
        "with p = %.2f (linear in N above a fixed cost) and the iteration with p = %.2f. At the default size "
        "the largest stages are the %s (%.0f %%) and the %s (%.0f %%), so the image size is what the "
        "iteration's cost follows."
        % (
            exponent("image", ITERATION),
            exponent("image", "slice"),
            exponent("image", "preprocess"),
            exponent("image", "contour"),
            exponent("image", "contour", True),
            exponent("harmonics", "contour", True),
            exponent("harmonics", ITERATION),
            exponent("samples", "contour", True),
            exponent("samples", ITERATION),
            big[0],
            100 * ref["ms"][big[0]] / ref["ms"][ITERATION],
            big[1],
            100 * ref["ms"][big[1]] / ref["ms"][ITERATION],
        ),
        "",
    )
    return rows


#: The contour's speed targets (issue 16): a frame's tracking update (preprocess + contour) at
#: 256² and at 1024² over the same field, a cold start from a seed at 256² [ms, median].
TRACKING_TARGET_MS = {256: 0.3, 1024: 1.0}
COLD_START_TARGET_MS = 1.0
#: The config for other scanners' images, whose contour keys (log grey levels, the rank edge fit)
#: the targets are also measured with, on the same scene.
REAL_BMODE_CONFIG = ROOT / "config" / "segment" / "real_bmode.yaml"


def contour_sets(path: Path) -> list[str]:
    """The --set overrides of the keys of a config's contour section, as dotted paths."""

    def flat(prefix: str, node: Any) -> list[str]:
        if isinstance(node, dict):
            return [s for key, value in node.items() for s in flat("%s.%s" % (prefix, key), value)]
        return ["%s=%s" % (prefix, json.dumps(node) if isinstance(node, list) else node)]

    return flat("contour", yaml.safe_load(path.read_text())["contour"])


def target_rows(label, tracking, runs):
    """The rows of one contour config: tracking per image width (runs of `usvs bench` at that width),
    and the cold starts of the 256² runs."""

    def least(start, key):
        return min(reported(r, "cold_start", start, key) for r in runs)

    def met(value, target):
        return "yes" if value <= target else "**no**"

    rows = []
    for width, target in TRACKING_TARGET_MS.items():
        if width in tracking:
            rows.append(
                [
                    label,
                    "tracking update",
                    "%d²" % width,
                    "%.3f" % tracking[width],
                    "≤ %g" % target,
                    met(tracking[width], target),
                ]
            )
        else:
            rows.append([label, "tracking update", "%d²" % width, "not measured (--quick)", "≤ %g" % target, ""])
    seed_ms = least("seed", "median_ms")
    rows.append(
        [
            label,
            "cold start from a seed (%d steps)" % runs[0]["cold_start"]["seed"]["steps_median"],
            "%d²" % REF_WIDTH_PX,
            "%.3f" % seed_ms,
            "≤ %g" % COLD_START_TARGET_MS,
            met(seed_ms, COLD_START_TARGET_MS),
        ]
    )
    rows.append(
        [
            label,
            "cold start from a far circle (%d steps)" % runs[0]["cold_start"]["far"]["steps_median"],
            "%d²" % REF_WIDTH_PX,
            "%.3f" % least("far", "median_ms"),
            "",
            "",
        ]
    )
    return rows


def targets_section(rep, args, stage_runs, scaling_rows):
    """The contour's speed against its targets: the config's, from the stage runs (256²) and the
    image sweep; real_bmode.yaml's contour, from runs of its own."""
    tracking = {r["image"]: r["tracking_ms"] for r in scaling_rows if r["kind"] == "image"}
    tracking[REF_WIDTH_PX] = min(reported(r, "tracking", "median_ms") for r in stage_runs)
    rows = target_rows(args.config.name, tracking, stage_runs)
    iterations, repeat = (20, 1) if args.quick else (200, 3)
    widths = [REF_WIDTH_PX] if args.quick else list(TRACKING_TARGET_MS)
    sets = contour_sets(REAL_BMODE_CONFIG)
    log("targets: the contour of %s" % REAL_BMODE_CONFIG.name)
    real = {w: repeated(args, iterations, sets + image_sets(None, w), repeat) for w in widths}
    real_tracking = {w: min(reported(r, "tracking", "median_ms") for r in runs) for w, runs in real.items()}
    rows += target_rows("segment/%s's contour" % REAL_BMODE_CONFIG.name, real_tracking, real[REF_WIDTH_PX])
    rep.add(
        "## The contour against its speed targets",
        "",
        "From the runs above, each figure the least of the runs' medians. *Tracking update*: a frame's "
        "preprocess and contour stages together, frame by frame (`usvs bench`'s `tracking`), at %d² and at 1024² "
        "over the same field (0.05 mm pixels). *Cold start*: the preprocessing and the contour's segmentation of "
        "one of %d fresh B-scans at the taught pose, as `usvs segment` times it (`cold_start`), from the circle a "
        "click at the taught section's centroid gives (`seed`), and from a circle 1.75 times the section's "
        "equivalent radius, off-centre by a fifth of it (`far`, the paper's Fig. 2a). The second config is the "
        "same scene with the contour keys of `config/segment/%s` (%s; %d × %d iterations per size), the contour "
        "for other scanners' images."
        % (
            REF_WIDTH_PX,
            reported(stage_runs[0], "cold_start", "seed", "count"),
            REAL_BMODE_CONFIG.name,
            ", ".join("`%s`" % s for s in sets),
            repeat,
            iterations,
        ),
        "",
    )
    rep.table(["contour", "measure", "image", "median ms", "target ms", "met"], rows)
    return rows


def bounds_section(rep, config, roofs, stage_runs, scaling_rows):
    rep.add(
        "## What bounds each stage",
        "",
        "Roofs from above: %.1f GB/s streaming, %.1f GFLOP/s float32 (one core)."
        % (roofs["bandwidth_gb_s"], roofs["sgemm_gflop_s"]),
        "",
    )
    images = [x for x in scaling_rows if x["kind"] == "image"]
    hz = cpu_hz()
    slice_rows, ratios, cycles = [], [], []
    for r in images:
        w = r["image"]
        requested, touched = slice_traffic(config, w, w, REF_PIXEL_MM * REF_WIDTH_PX / w)
        bound_ms = touched / roofs["bandwidth_gb_s"] / 1e6
        ratios.append(bound_ms / r["ms"]["slice"])
        cycles.append(r["ms"]["slice"] * 1e-3 * hz / (w * w))
        slice_rows.append(
            [
                "%d²" % w,
                "%.2f" % (requested / 1e6),
                "%.2f" % (touched / 1e6),
                "yes" if touched < cache_bytes(2) else "no",
                "%.3f" % bound_ms,
                "%.3f" % r["ms"]["slice"],
                "%.0f %%" % (100 * ratios[-1]),
                "%.1f" % (1e6 * r["ms"]["slice"] / (w * w)),
                "%.0f" % cycles[-1],
            ]
        )
    rep.add(
        "**Slice: memory traffic.** Each pixel blends 8 voxels (1 byte each) of a %s-voxel volume (%.0f MB) "
        "that does not fit in the private caches; the bytes that must come from memory are the distinct 64-byte "
        "lines of the volume that the 8 × pixels reads fall in, plus the image written and the noise read "
        "(computed for the B-scan at `probe.desired`, replicating Slicer.cpp's geometry). At the streaming "
        "bandwidth they would take the bound below; bound / measured is how close the slice runs to it (100 %% "
        "= at the roof). Where those lines fit in the L2 cache (%g MiB) most of them are still there from the "
        "previous frame (the probe moves little between frames), so the slice may beat the bound there. Cycles "
        "at the nominal %.0f MHz."
        % (
            " × ".join(str(n) for n in volume_geometry(config)[0]),
            np.prod(volume_geometry(config)[0]) / 1e6,
            cache_bytes(2) / 2**20,
            hz / 1e6,
        ),
        "",
    )
    rep.table(
        [
            "image",
            "MB requested",
            "MB from memory",
            "fits in L2",
            "memory bound ms",
            "measured ms",
            "bound / measured",
            "ns per pixel",
            "cycles per pixel",
        ],
        slice_rows,
    )
    near = [r["image"] for r, x in zip(images, ratios, strict=True) if x >= 0.7]
    work = [r["image"] for r, x in zip(images, ratios, strict=True) if x < 0.5]
    verdict = "Bound / measured: %s." % ", ".join(
        "%.0f %% at %d²" % (100 * x, r["image"]) for r, x in zip(images, ratios, strict=True)
    )
    if near:
        verdict += " Near its memory bound (≥ 70 %%) at %s." % ", ".join("%d²" % w for w in near)
    if work:
        verdict += (
            " Below half of it at %s, where the work per pixel bounds the slice: %.0f–%.0f cycles a pixel "
            "over the sizes for 8 byte loads at computed addresses and 7 fixed-point blends, scalar (the "
            "gathers do not vectorise), then the noise."
            % (", ".join("%d²" % w for w in work), min(cycles), max(cycles))
        )
    rep.add(verdict + " Either way its cost follows the pixel count.", "")

    pre_rows = []
    for r in images:
        w, taps = r["image"], r["kernel_taps"]
        sigma = config["contour"]["smoothing_mm"] / (REF_PIXEL_MM * REF_WIDTH_PX / w)
        flops = preprocess_flops(taps, w, w)
        rate = flops / r["ms"]["preprocess"] / 1e6
        pre_rows.append(
            [
                "%d²" % w,
                "%g" % sigma,
                taps,
                "%.1f" % (flops / 1e6),
                "%.3f" % r["ms"]["preprocess"],
                "%.1f" % rate,
                "%.0f %%" % (100 * rate / roofs["sgemm_gflop_s"]),
            ]
        )
    rep.add(
        "**Preprocessing: arithmetic.** A LUT to the linear intensity, then a separable Gaussian blur in float32 "
        "(2 passes × 2 flops per tap per pixel; σ scales with the image, and the taps, as `usvs bench` reports "
        "them, with it). Its traffic, about 17 bytes a pixel (1 read, 4 written by the LUT; 4 read and 4 written "
        "by each pass), is small next to its 4 × taps flops a pixel, so its bound is arithmetic; its rate "
        "against the float32 roof:",
        "",
    )
    rep.table(["image", "σ px", "taps", "MFLOP", "measured ms", "GFLOP/s", "of float32 roof"], pre_rows)

    default = stage_runs[0]
    band_rings = reported(default, "contour", "band_rings")
    interior_rings = reported(default, "contour", "interior_rings")
    table, per_sample_ns = [], []
    for r in scaling_rows:
        if r["kind"] == "image":
            continue
        per_step_ms = r["ms"]["contour"] / max(r["steps"], 1)
        per_sample_ns.append(1e6 * per_step_ms / r["N"])
        table.append(
            [
                r["h"],
                r["N"],
                tracking_reads(r["N"], r["band_rings"]),
                "%.1f" % (1e3 * per_step_ms),
                "%.0f" % per_sample_ns[-1],
                "%.0f" % (per_sample_ns[-1] * 1e-9 * hz),
            ]
        )
    rep.add(
        "**Contour: the reads' scalar chain.** A tracking step reads the smoothed image bilinearly "
        "N × (1 + 2 × %d) times (at each sample the force's read and %d equal-area rings in each band mean; a "
        "capture step of a cold start takes %d rings inside), a few kB out of an image that fits in L2 at the "
        "default size, so memory does not bound it. Per step (the contour stage over its median steps, so the "
        "fixed per-frame work, re-centring and the final checks, is included) and per sample, cycles at the "
        "nominal %.0f MHz:" % (band_rings, band_rings, interior_rings, hz / 1e6),
        "",
    )
    rep.table(["h", "N", "reads per step", "µs per step", "ns per sample", "cycles per sample"], table)
    rest = [s for s in stage_names(default) if s not in (*MODELLED_STAGES, ITERATION)]
    rep.add(
        "A sample costs %.0f–%.0f ns a step over the sweeps: its vectors are short (N = %d, 2h + 1 = %d), so the "
        "time goes to the dependent scalar chain of each sample (a square root, a bilinear gather at a "
        "data-dependent address, a division, a clamp) rather than to arithmetic throughput; the products with "
        "the basis are the part that grows with h."
        % (
            min(per_sample_ns),
            max(per_sample_ns),
            config["contour"]["samples"],
            2 * config["contour"]["harmonics"] + 1,
        ),
        "",
        "**The rest** (%s at the default): fixed costs of O(N) sums, 5 × 6 matrices (the pseudo-inverse in "
        "vpServo) and one CSV row formatted and flushed per iteration (one write system call), bound by call, "
        "allocation and system-call overhead, not by memory or arithmetic."
        % ", ".join("%s %.3f ms" % (s, best_of(stage_runs, s)) for s in rest),
        "",
    )


def igtl_section(rep, args):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench_igtl

    frames, repeat, widths = (50, 1, (256,)) if args.quick else (600, 3, (256, 1024))
    log("OpenIGTLink latency: %d frames per run, %d round(s)" % (frames, repeat))
    with tempfile.TemporaryDirectory() as scratch:
        rows = bench_igtl.measure(Path(args.usvs), frames, args.cache, Path(scratch), repeat, widths)
    rep.add(*bench_igtl.section(rows, frames, repeat))


def segmentation_section(rep, args):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench_segmentation  # scikit-image: bench/requirements.txt

    seg_args = argparse.Namespace(usvs=args.usvs, images=args.images, cache=str(args.cache))
    log("segmentation: %d images per scene" % args.images)
    results, failures = bench_segmentation.compare(seg_args)
    rep.add(
        "## Segmentation: ours against scikit-image",
        "",
        "`bench/bench_segmentation.py`: %d simulated 256 × 256 B-scan(s) per scene, every method from the same "
        "far initial circle (1.75 × the section's equivalent radius, offset by 20 %% of it), Dice against the "
        "true section. Ours is `usvs segment`'s own `time_ms` (preprocessing and cold start, its buffers set up "
        "beforehand as in the loop, median of 5 runs); scikit-image's is the best of 3 calls (1 for "
        "active_contour) in this process, same core. These peers run with fixed settings, not tuned, so the "
        "ratios below overstate ours: [PEERS.md](PEERS.md) (`bench/bench_peers.py`) compares them tuned to "
        "their best and run to convergence, on real images and on B-scans of an independent generator." % args.images,
        "",
    )
    ours = bench_segmentation.METHODS[0][0]
    for scene, rows in results.items():
        t_ours = float(np.median(rows[ours][0])) if rows[ours][0] else float("nan")
        table = []
        for name, _ in bench_segmentation.METHODS:
            t, d = rows[name]
            if d:
                table.append(
                    [
                        name,
                        "%.2f" % np.median(t),
                        "%.0f×" % (np.median(t) / t_ours) if name != ours else "1×",
                        "%.4f" % np.mean(d),
                        "%.4f" % np.min(d),
                    ]
                )
        rep.add("**%s**" % scene, "")
        rep.table(["method", "median ms", "time / ours", "mean Dice", "min Dice"], table)
        fastest = min((float(np.median(rows[n][0])), n) for n in bench_segmentation.SKIMAGE_CONTOURS if rows[n][0])
        rep.add(
            "Ours is %.0f times faster than the fastest scikit-image contour (%s) here."
            % (fastest[0] / t_ours, fastest[1]),
            "",
        )
    for failure in failures:
        rep.add("- ours failed: " + failure)
    if failures:
        rep.add("")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--usvs", default=str(ROOT / "build" / "usvs"), help="the usvs binary (default build/usvs)")
    ap.add_argument(
        "--config",
        type=Path,
        default=ROOT / "config" / "egg_simulation.yaml",
        help="the config every bench runs on (synthetic volume)",
    )
    ap.add_argument("--cache", type=Path, default=ROOT / ".usvs_cache", help="volume.cache_dir")
    ap.add_argument(
        "--out", type=Path, default=ROOT / "bench" / "RESULTS.md", help="the report (default bench/RESULTS.md)"
    )
    ap.add_argument("--images", type=int, default=4, help="B-scans per scene in the segmentation comparison")
    ap.add_argument("--quick", action="store_true", help="few iterations and two sizes: checks that it runs")
    ap.add_argument("--no-segmentation", action="store_true", help="skip the scikit-image comparison")
    args = ap.parse_args()
    args.usvs = str(Path(args.usvs).resolve())
    args.config = args.config.resolve()
    if not Path(args.usvs).is_file():
        ap.error("--usvs %s: no such file (build it: scripts/build.sh)" % args.usvs)
    if not args.config.is_file():
        ap.error("--config %s: no such file" % args.config)
    if args.images < 1:
        ap.error("--images %d: expected at least 1" % args.images)
    config = yaml.safe_load(args.config.read_text())
    if config.get("volume", {}).get("source", "synthetic") != "synthetic":
        ap.error(
            "--config %s: volume.source must be synthetic (the slice's traffic model needs its grid)" % args.config
        )
    if not args.no_segmentation and importlib.util.find_spec("skimage") is None:
        ap.error(
            "scikit-image is missing: run in the bench venv (see the top of %s) or pass --no-segmentation"
            % Path(__file__).name
        )
    load_before = os.getloadavg()
    args.cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {args.cpu})
    started = time.time()

    rep = Report()
    rep.add(
        "# usvs performance report",
        "",
        "Generated by `bench/run_all.py%s%s`; regenerate it with the command at the top of "
        "`bench/run_all.py`. All times are wall-clock on one core (CPU %d)."
        % (" --quick" if args.quick else "", " --no-segmentation" if args.no_segmentation else "", args.cpu),
        "",
    )
    if load_before[0] >= IDLE_LOAD:
        rep.add(
            "**Measured on a shared machine** (load average %.2f before the run): the times are contended, "
            "upper bounds of the idle ones." % load_before[0],
            "",
        )
    machine_section(rep, args, load_before)
    roofs = roofs_section(rep, args, config)
    stage_runs = stages_section(rep, args)
    scaling_rows = scaling_section(rep, args, config)
    targets_section(rep, args, stage_runs, scaling_rows)
    bounds_section(rep, config, roofs, stage_runs, scaling_rows)
    igtl_section(rep, args)
    if not args.no_segmentation:
        segmentation_section(rep, args)
    rep.add(
        "## Other benchmarks",
        "",
        "Each written by its own script, apart from this report: [VOLUMES.md](VOLUMES.md) "
        "(`bench/bench_volumes.py`: volume files and the reconstruction of a tracked sweep), [PEERS.md](PEERS.md) "
        "(`bench/bench_peers.py`: the contour against tuned peers on real and independent images).",
        "",
    )
    rep.add("The report took %.0f s to generate." % (time.time() - started))
    rep.write(args.out)
    log("wrote %s" % args.out)


if __name__ == "__main__":
    main()
