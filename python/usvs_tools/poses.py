"""Probe poses as the configs write them (position in mm, θu rotation in degrees, world
frame), random starts around a desired pose, and whether a start shows the object."""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from usvs_tools.cli import StrPath, run_usvs


def rotation_from_thetau(thetau: np.ndarray) -> np.ndarray:
    """Rotation matrix of a θu vector [rad] (Rodrigues)."""
    theta = float(np.linalg.norm(thetau))
    if theta < 1e-12:
        return np.eye(3)
    k = thetau / theta
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]], dtype=np.float64)
    return np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K


def thetau_from_rotation(R: np.ndarray) -> np.ndarray:
    """θu vector [rad] of a rotation matrix (angle in [0, π))."""
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    theta = math.acos(float(c))
    if theta < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return theta * w / (2 * math.sin(theta))


@dataclass(frozen=True)
class ProbePose:
    """A probe pose in the world frame: position [mm], θu rotation [deg]."""

    position_mm: tuple[float, float, float]
    rotation_deg: tuple[float, float, float]

    def as_config(self) -> str:
        """The YAML flow mapping of a probe pose key, for ``--set probe.initial=...``."""
        p = ", ".join(f"{x:.6f}" for x in self.position_mm)
        r = ", ".join(f"{x:.6f}" for x in self.rotation_deg)
        return f"{{position_mm: [{p}], rotation_deg: [{r}]}}"

    def as_argument(self) -> str:
        """The POSE argument of the CLI: x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg."""
        return ",".join(f"{x:.6f}" for x in (*self.position_mm, *self.rotation_deg))


def perturbed(desired: ProbePose, dt_mm: np.ndarray, dr_deg: np.ndarray) -> ProbePose:
    """The desired pose moved by dt_mm in the world and turned by the θu vector dr_deg
    about the probe's own axes (wRp' = wRp · R(dr))."""
    R = rotation_from_thetau(np.radians(desired.rotation_deg)) @ rotation_from_thetau(np.radians(dr_deg))
    position = np.asarray(desired.position_mm, float) + dt_mm
    return ProbePose(tuple(position.tolist()), tuple(np.degrees(thetau_from_rotation(R)).tolist()))


def section_in_image(
    config: StrPath, pose: ProbePose, extra_args: tuple[str, ...] = (), min_area_px: int = 1000
) -> bool:
    """Whether the true section at ``pose`` lies wholly inside the image, with at least
    ``min_area_px`` pixels (from ``usvs slice --truth``). 1000 px (40 mm² at 0.2 mm) keeps
    out planes that only graze the object: through a 1 mm thick slice such a section is a
    faint smudge that no segmentation can start on."""
    with tempfile.TemporaryDirectory() as tmp:
        truth = Path(tmp) / "truth.png"
        r = run_usvs(
            "slice",
            config,
            "--pose",
            pose.as_argument(),
            "--no-noise",
            "--out",
            Path(tmp) / "b.png",
            "--truth",
            truth,
            *extra_args,
        )
        if r.returncode != 0:
            raise RuntimeError(f"usvs slice failed: {r.stderr}")
        mask = np.asarray(Image.open(truth)) > 0
    border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]])
    return bool(mask.sum() >= min_area_px and not border.any())


def random_starts(
    config: StrPath,
    desired: ProbePose,
    count: int,
    seed: int,
    max_mm: float = 8.0,
    max_deg: float = 15.0,
    extra_args: tuple[str, ...] = (),
) -> list[ProbePose]:
    """``count`` initial poses drawn uniformly within ±max_mm and ±max_deg of ``desired``
    (seeded), keeping only those whose true section lies wholly inside the image."""
    rng = np.random.default_rng(seed)
    starts: list[ProbePose] = []
    while len(starts) < count:
        pose = perturbed(desired, rng.uniform(-max_mm, max_mm, 3), rng.uniform(-max_deg, max_deg, 3))
        if section_in_image(config, pose, extra_args):
            starts.append(pose)
    return starts
