"""Quantities read off a run: normalised feature errors and their exponential decay rate."""

from __future__ import annotations

from typing import Any

import numpy as np

FEATURES = ("xg", "yg", "alpha", "area", "l1")


def normalised_errors(log: dict[str, np.ndarray], tolerance: dict[str, float]) -> np.ndarray:
    """(iterations × 5) feature errors s - s*, each divided by its convergence tolerance
    (the area's relative to a*), α wrapped modulo π; dimensionless."""
    cols = []
    for name in FEATURES:
        e = log[name] - log[name + "_d"]
        if name == "alpha":
            e = (e + np.pi / 2) % np.pi - np.pi / 2
        if name == "area":
            e = e / log["area_d"]
        cols.append(e / tolerance[name])
    return np.column_stack(cols)


def tolerances_si(config: dict[str, Any]) -> dict[str, float]:
    """The convergence tolerances of a config.yaml written by ``usvs run``, in the units of
    :func:`normalised_errors` (m, rad, fraction of a*, m)."""
    c = config["servo"]["convergence"]
    return {
        "xg": c["xg_mm"] * 1e-3,
        "yg": c["yg_mm"] * 1e-3,
        "alpha": np.radians(c["alpha_deg"]),
        "area": c["area_percent"] / 100,
        "l1": c["l1_mm"] * 1e-3,
    }


def decay_rate(time_s: np.ndarray, error_norm: np.ndarray) -> float:
    """Least-squares slope of log‖e‖ against time [1/s]: −λ for v = −λ L⁺ e with an exact L."""
    ok = np.isfinite(error_norm) & (error_norm > 0)
    slope, _ = np.polyfit(time_s[ok], np.log(error_norm[ok]), 1)
    return float(slope)


def first_half_decay(log: dict[str, np.ndarray], config: dict[str, Any]) -> tuple[float, float]:
    """(slope of log‖e‖ over the first half of a run [1/s], the run's gain λ [1/s]), e the
    normalised feature errors: the pair the closed-loop tests require within 30 % of each other."""
    e = np.linalg.norm(normalised_errors(log, tolerances_si(config)), axis=1)
    half = len(e) // 2
    return decay_rate(log["time_s"][:half], e[:half]), float(config["servo"]["gain"])
