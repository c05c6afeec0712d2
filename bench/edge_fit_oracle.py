#!/usr/bin/env python3
"""A bound on the rank edge fit's area error on the independent generator's images (issue 16, point 5).

The oracle is the fit of eq. E_r (include/usvs/EdgeFit.h) with one free parameter instead of the
curve's 2h + 1: the scale s of the true curve about its own polar centre, r_m = s r(ψ_m). It is
started at the truth (s = 1) and iterated to the Gauss–Newton fixed point

    Σ_m Σ_k w_k (U(x(ψ_m) + t_k e_m) − E[U](t_k)) ∂E[U]/∂δ(t_k) r(ψ_m) = 0,

with eq. E_r's bands (band_mm wide, band_mm beyond the curve on each side), depth trend, mid-ranks
among the bright band, ρ = p / (1 − p), profile, weights, t_k, step and nearest-pixel sampling,
on 4N = 256 rays. Its area error is s² − 1. Everything the contour must find besides one number
is given to it, so the spread of s² − 1 over a case's images is the noise of eq. E_r itself, which a
fit of the whole curve adds to rather than removes. With --power the same one-parameter fit reads the
power instead of the ranks, the generator's display undone (oracle_power_area_error): a second
estimator, to tell the speckle's limit from the rank transform's.

    .venv/bin/python bench/edge_fit_oracle.py [--band-times 1] [--reach-mm 0.28] [--centre | --power]

prints, per case of python_tests/test_independent_bmode.py (10 images each), the mean signed area
error, its standard deviation over the images and the worst |error| [%], and the count of cases whose
worst exceeds the 2 % target; with --centre the fit frees the centre's shift too (3 parameters) and
the last column gives the worst centroid error [px]. About a minute on one core.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from usvs_tools import bmode_generator as gen

#: The cases and images of python_tests/test_independent_bmode.py.
PIXELS_MM = (0.1, 0.3)
IMAGES_PER_CASE = 10
#: real_bmode.yaml's keys of eq. E_r: band_mm, edge_fit.sigma_mm, edge_fit.step_mm [mm].
BAND_MM, SIGMA_MM, STEP_MM = 1.6, 0.14, 0.1
#: The least step along a ray (kMinEdgeStepPx) [px], the rays (4N), the weights' floor.
MIN_STEP_PX, RAYS, VARIANCE_FLOOR = 0.5, 256, 0.01
AREA_TARGET_PERCENT = 2.0


def mid_ranks(reference: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """The mid-rank of each level among the sorted reference (ties counted half) [1]."""
    return (np.searchsorted(reference, levels, "left") + np.searchsorted(reference, levels, "right")) / (
        2.0 * len(reference)
    )


class Rays:
    """The 4N rays of one image from the true curve's polar centre, the bands' offsets along them and
    eq. E_r's t_k and erf profile, in pixels, with real_bmode.yaml's lengths."""

    def __init__(self, image: gen.BModeImage) -> None:
        self.rows, self.cols = image.grey.shape
        p, self.shape = image.pixel_mm, image.shape
        self.pixel_mm = p
        self.u_c, self.v_c = self.shape.centre_mm[0] / p + 0.5 * (self.cols - 1), self.shape.centre_mm[1] / p
        self.psi = np.arange(RAYS) * (2.0 * math.pi / RAYS)
        self.r_true = self.shape.radius(self.psi - self.shape.rotation_rad) / p
        self.gap, self.step, self.sigma = BAND_MM / p, max(STEP_MM / p, MIN_STEP_PX), SIGMA_MM / p

    def sample(
        self, values: np.ndarray, radii: np.ndarray, shift: tuple[float, float] = (0.0, 0.0)
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`values` at the nearest pixel of each radius along its ray about the centre shifted by `shift`
        [px], the pixel's row, and whether it lies on the image."""
        u = self.u_c + shift[0] + radii * np.cos(self.psi)[:, None]
        v = self.v_c + shift[1] + radii * np.sin(self.psi)[:, None]
        on = (u >= 0) & (v >= 0) & (u <= self.cols - 1) & (v <= self.rows - 1)
        row = np.clip((v + 0.5).astype(int), 0, self.rows - 1)
        return values[row, np.clip((u + 0.5).astype(int), 0, self.cols - 1)], row, on

    def band_offsets(self, band_times: float) -> np.ndarray:
        """The bands' distances from the curve, band_mm to (1 + band_times) band_mm [px], one row."""
        return np.arange(self.gap, (1.0 + band_times) * self.gap + 1e-9, self.step)[None, :]

    def profile(self, reach_mm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """t_k [px] on ±reach_mm, Φ(t_k/σ_e) and dΦ(t/σ_e)/dt at t_k [1/px]."""
        reach = math.ceil(reach_mm / self.pixel_mm / self.step - 1e-9)
        t = np.arange(-reach, reach + 1) * self.step
        phi = np.array([0.5 * math.erfc(-x / (self.sigma * math.sqrt(2.0))) for x in t])
        dphi = np.exp(-0.5 * t * t / self.sigma**2) / (self.sigma * math.sqrt(2.0 * math.pi))
        return t, phi, dphi


def oracle_errors(
    image: gen.BModeImage, band_times: float, reach_mm: float, free_centre: bool, iterations: int = 20
) -> tuple[float, float]:
    """The area error s² − 1 [%] and the centroid error [px] of the fit of eq. E_r on one image: of the
    scale s alone, or with `free_centre` of s and the centre's shift d, δ_m = (s − 1) r(ψ_m) + d · e_m,
    whose centroid is off by d + (s − 1)(c* − c) (c the polar centre, c* the true centroid)."""
    grey = image.grey.astype(np.int64)
    rays = Rays(image)
    r_true = rays.r_true
    offsets = rays.band_offsets(band_times)
    g_in, row_in, on_in = rays.sample(grey, r_true[:, None] - offsets)
    g_out, row_out, on_out = rays.sample(grey, r_true[:, None] + offsets)
    g_in, row_in, g_out, row_out = g_in[on_in], row_in[on_in], g_out[on_out], row_out[on_out]
    d_in, d_out = row_in - row_in.mean(), row_out - row_out.mean()
    slope = float(
        ((d_in * (g_in - g_in.mean())).sum() + (d_out * (g_out - g_out.mean())).sum())
        / ((d_in**2).sum() + (d_out**2).sum())
    )

    def level(g: np.ndarray, row: np.ndarray) -> np.ndarray:
        return g - np.round(slope * (row - rays.v_c))

    level_in, level_out = np.sort(level(g_in, row_in)), np.sort(level(g_out, row_out))
    p_in = float(mid_ranks(level_out, level_in).mean())
    bright_outside = p_in < 0.5
    bright = level_out if bright_outside else level_in
    mean_rank = min(p_in, 1.0 - p_in)
    ratio = mean_rank / (1.0 - mean_rank)

    t, phi, dphi = rays.profile(reach_mm)
    side = 1.0 if bright_outside else -1.0
    s_mix = ratio + (1.0 - ratio) * (phi if bright_outside else 1.0 - phi)
    mu = s_mix / (1.0 + s_mix)
    dmu = -side * (1.0 - ratio) * dphi / (1.0 + s_mix) ** 2
    weight = 1.0 / (1.0 - 2.0 / (1.0 + s_mix) + 1.0 / (1.0 + 2.0 * s_mix) - mu**2 + VARIANCE_FLOOR)

    # q = (s, d_u, d_v); ∂δ_m/∂q = (r(ψ_m), cos ψ_m, sin ψ_m), each step at most 1 % and 1 px.
    q, limit = np.array([1.0, 0.0, 0.0]), np.array([0.01, 1.0, 1.0])
    free = 3 if free_centre else 1
    basis = np.stack([r_true, np.cos(rays.psi), np.sin(rays.psi)], axis=1)[:, :free]
    for _ in range(iterations):
        g, row, on = rays.sample(grey, q[0] * r_true[:, None] + t[None, :], (float(q[1]), float(q[2])))
        residual = (mid_ranks(bright, level(g, row)) - mu) * on
        per_ray = (weight * dmu * residual).sum(axis=1)  # Σ_k w r ∂μ/∂δ
        curvature = (weight * dmu * dmu * on).sum(axis=1)  # Σ_k w (∂μ/∂δ)²
        dq = np.linalg.solve(basis.T @ (curvature[:, None] * basis), basis.T @ per_ray)
        q[:free] += np.clip(dq, -limit[:free], limit[:free])
    shape = image.shape
    area, (x_mm, z_mm) = shape.area_centroid_mm()
    offset = np.array([x_mm - shape.centre_mm[0], z_mm - shape.centre_mm[1]]) / image.pixel_mm
    return 100.0 * (q[0] * q[0] - 1.0), float(np.hypot(*(q[1:] + (q[0] - 1.0) * offset)))


def oracle_power_area_error(image: gen.BModeImage, iterations: int = 20) -> float:
    """s² − 1 of the one-parameter quasi-likelihood fit on the power itself [%]: the generator's display
    undone (gen.Scanner: dynamic range, gamma), exponential speckle, μ(t) = μ_b (ρ + (1 − ρ) Φ_b) with
    μ_b, ρ the bands' mean powers, the score Σ (P/μ − 1) (∂μ/∂δ / μ) r(ψ_m) = 0 on the same rays and t_k."""
    scanner = gen.Scanner()
    power = 10.0 ** (scanner.dynamic_range_db * (image.grey / 255.0) ** (1.0 / scanner.gamma) / 10.0)
    rays = Rays(image)
    r_true = rays.r_true
    offsets = rays.band_offsets(1.0)
    p_in, _, on_in = rays.sample(power, r_true[:, None] - offsets)
    p_out, _, on_out = rays.sample(power, r_true[:, None] + offsets)
    mean_in, mean_out = float(p_in[on_in].mean()), float(p_out[on_out].mean())
    bright_outside = mean_out > mean_in
    mu_b, ratio = max(mean_in, mean_out), min(mean_in, mean_out) / max(mean_in, mean_out)
    t, phi, dphi = rays.profile(2 * SIGMA_MM)
    side = 1.0 if bright_outside else -1.0
    mu = mu_b * (ratio + (1.0 - ratio) * (phi if bright_outside else 1.0 - phi))
    dlog_mu = -side * mu_b * (1.0 - ratio) * dphi / mu
    scale = 1.0
    for _ in range(iterations):
        P, _, on = rays.sample(power, scale * r_true[:, None] + t[None, :])
        score = ((P / mu - 1.0) * dlog_mu * r_true[:, None] * on).sum()
        information = ((dlog_mu * r_true[:, None]) ** 2 * on).sum()
        scale += float(np.clip(score / information, -0.01, 0.01))
    return 100.0 * (scale * scale - 1.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--band-times", type=float, default=1.0, help="the bands' width in band_mm [1]")
    parser.add_argument("--reach-mm", type=float, default=2 * SIGMA_MM, help="the fit's half-window, 2 σ_e [mm]")
    parser.add_argument("--centre", action="store_true", help="fit the centre's shift too (3 parameters)")
    parser.add_argument(
        "--power", action="store_true", help="the fit on the power, the generator's display undone (not eq. E_r)"
    )
    args = parser.parse_args()
    print("%-34s %8s %6s %6s %12s" % ("case", "mean %", "sd %", "worst", "centroid px"))
    missing = 0
    for contrast in gen.CONTRASTS_DB:
        for kind in gen.SHAPES:
            for pixel_mm in PIXELS_MM:
                images = [gen.case_image(kind, contrast, pixel_mm, i) for i in range(IMAGES_PER_CASE)]
                if args.power:
                    errors = np.array([[oracle_power_area_error(image), math.nan] for image in images])
                else:
                    errors = np.array(
                        [oracle_errors(image, args.band_times, args.reach_mm, args.centre) for image in images]
                    )
                area, centroid = errors[:, 0], errors[:, 1]
                worst = float(np.abs(area).max())
                missing += worst > AREA_TARGET_PERCENT
                name = "%s-%s-%gmm" % (contrast, kind, pixel_mm)
                print(
                    "%-34s %+8.2f %6.2f %6.2f %12.2f" % (name, area.mean(), area.std(ddof=1), worst, centroid.max()),
                    flush=True,
                )
    print("cases whose worst area error exceeds %g %%: %d" % (AREA_TARGET_PERCENT, missing))


if __name__ == "__main__":
    main()
