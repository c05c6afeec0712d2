"""Volume files against an independent implementation (SimpleITK, the ITK behind 3D Slicer):
what SimpleITK writes in each format, voxel type and orientation, usvs reads at the same
physical place; what usvs writes, SimpleITK reads back with that geometry; the slice of a
rotated volume is the slice of the unrotated one with the pose rotated; and a tracked sweep
(the real liver sweep of ../shared/data/real, written as a PLUS sequence at test time) is
reconstructed into a volume that reproduces a frame it was not given."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import SimpleITK as sitk
from PIL import Image

from conftest import LIVER, needs_liver
from usvs_tools.imf_sweep import read_sweep, write_plus_sequence

#: Orientations: identity, a rotation about an oblique axis, and a flip (det −1) as LPS/RAS changes make.
ORIENTATIONS = {
    "identity": np.eye(3),
    "oblique": None,  # filled below
    "flipped": np.diag([-1.0, 1.0, -1.0]) @ np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
}


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: the rotation of ``angle`` radians about ``axis``."""
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.asarray(np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx)


ORIENTATIONS["oblique"] = rotation(np.array([1.0, 2.0, 3.0]), 0.7)

#: numpy dtype → the mapping usvs applies (8-bit unsigned as is, others by the data's range).
TYPES = {"uint8": np.uint8, "int16": np.int16, "uint16": np.uint16, "float32": np.float32}
#: (file name, compressed): the formats 3D Slicer and ITK write.
FORMATS = [("v.mhd", False), ("v.mhd", True), ("v.mha", True), ("v.nrrd", True), ("v.nhdr", False), ("v.nii.gz", True)]


def pattern(dtype: type, shape: tuple[int, int, int] = (12, 16, 20)) -> np.ndarray:
    """A voxel array (numpy order z, y, x) spanning a type-dependent range."""
    z, y, x = np.indices(shape)
    base = ((x * 7 + y * 13 + z * 29) % 97).astype(np.float64)
    ranges: dict[str, tuple[float, float]] = {"uint8": (2, 0), "int16": (40, -1500), "uint16": (600, 0)}
    scale, offset = ranges.get(np.dtype(dtype).name, (0.37, -11.0))
    return np.asarray(base * scale + offset).astype(dtype)


def expected_grey(a: np.ndarray) -> np.ndarray:
    """usvs's window with the data's range (docs/volumes.md)."""
    if a.dtype == np.uint8:
        return a
    lo, hi = float(a.min()), float(a.max())
    return np.asarray(np.clip(np.floor((a.astype(np.float64) - lo) * (255.0 / (hi - lo)) + 0.5), 0, 255)).astype(
        np.uint8
    )


def sitk_image(
    a: np.ndarray,
    direction: np.ndarray,
    origin: tuple[float, ...] = (-12.5, 3.25, 40.0),
    spacing: tuple[float, ...] = (0.3, 0.45, 0.6),
) -> sitk.Image:
    img = sitk.GetImageFromArray(a)
    img.SetOrigin(origin)
    img.SetSpacing(spacing)
    img.SetDirection(direction.flatten().tolist())
    return img


def geometry(img: sitk.Image) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.array(img.GetOrigin()), np.array(img.GetSpacing()), np.array(img.GetDirection()).reshape(3, 3)


def volume_args(path: Path) -> list[str]:
    return ["--set", "volume.source=file", "--set", f"volume.path={path}"]


@pytest.mark.parametrize("orientation", sorted(ORIENTATIONS))
@pytest.mark.parametrize("type_name", sorted(TYPES))
@pytest.mark.parametrize("name,compressed", FORMATS, ids=[f"{n}{'-z' if c else ''}" for n, c in FORMATS])
def test_usvs_reads_what_simpleitk_writes_and_simpleitk_reads_what_usvs_writes(
    usvs, tmp_path, name, compressed, type_name, orientation
):
    a = pattern(TYPES[type_name])
    written = tmp_path / name
    sitk.WriteImage(sitk_image(a, ORIENTATIONS[orientation]), str(written), useCompression=compressed)
    # The peer's own reading of the file it wrote is the reference (NIfTI keeps 32-bit floats).
    reference = sitk.ReadImage(str(written))
    # The three formats 3D Slicer opens, in turn by voxel type.
    out = tmp_path / ["back.nrrd", "back.mha", "back.mhd", "back.nrrd"][sorted(TYPES).index(type_name)]
    r = usvs("volume", *volume_args(written), "--out", out)
    assert r.returncode == 0, r.stderr
    back = sitk.ReadImage(str(out))
    assert back.GetPixelID() == sitk.sitkUInt8
    for mine, theirs in zip(geometry(back), geometry(reference), strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(sitk.GetArrayFromImage(back), expected_grey(a))
    # A world point falls in the same voxel in both.
    for point in ((-10.0, 6.0, 42.0), (-9.1, 4.7, 44.3), tuple(np.array(reference.GetOrigin()) + 1.234)):
        assert back.TransformPhysicalPointToIndex(point) == reference.TransformPhysicalPointToIndex(point)


def test_usvs_writes_nifti_that_simpleitk_reads_in_place(usvs, tmp_path):
    written = tmp_path / "v.nrrd"
    sitk.WriteImage(sitk_image(pattern(np.uint8), ORIENTATIONS["oblique"]), str(written))
    out = tmp_path / "back.nii.gz"
    assert usvs("volume", *volume_args(written), "--out", out).returncode == 0
    back, reference = sitk.ReadImage(str(out)), sitk.ReadImage(str(written))
    for mine, theirs in zip(geometry(back), geometry(reference), strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-6)  # NIfTI's qform is 32-bit
    np.testing.assert_array_equal(sitk.GetArrayFromImage(back), pattern(np.uint8))


def test_window_keys_map_other_voxel_types(usvs, tmp_path):
    a = np.array([-1000, 0, 500, 1000, 3000], dtype=np.int16).reshape(1, 1, 5)
    written = tmp_path / "ct.nrrd"
    sitk.WriteImage(sitk_image(a, np.eye(3)), str(written))
    out = tmp_path / "back.mha"
    args = [*volume_args(written), "--set", "volume.window_min=0", "--set", "volume.window_max=1000"]
    assert usvs("volume", *args, "--out", out).returncode == 0
    np.testing.assert_array_equal(sitk.GetArrayFromImage(sitk.ReadImage(str(out))).ravel(), [0, 0, 128, 255, 255])


def pose_text(R: np.ndarray, t_mm: np.ndarray) -> str:
    """--pose x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg with theta-u of R."""
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2)))
    if angle < 1e-12:
        tu = np.zeros(3)
    else:
        tu = angle / (2 * math.sin(angle)) * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return ",".join(f"{v:.12f}" for v in (*t_mm, *np.degrees(tu)))


def test_slice_of_a_rotated_volume_is_the_slice_of_the_unrotated_one_with_the_pose_rotated(usvs, tmp_path):
    rng = np.random.default_rng(3)
    a = rng.integers(0, 256, size=(40, 60, 60)).astype(np.uint8)  # z, y, x: 30 × 30 × 20 mm of 0.5 mm
    o_a, o_b = np.array([-15.0, 0.0, -10.0]), np.array([20.0, -5.0, 7.0])
    R = rotation(np.array([0.3, -1.0, 0.5]), 0.9)
    sitk.WriteImage(sitk_image(a, np.eye(3), tuple(o_a), (0.5, 0.5, 0.5)), str(tmp_path / "a.nrrd"))
    sitk.WriteImage(sitk_image(a, R, tuple(o_b), (0.5, 0.5, 0.5)), str(tmp_path / "b.nrrd"))
    # World of b = o_b + R (world of a − o_a): a pose wMp in a is (R, o_b − R o_a) wMp in b.
    R_p = rotation(np.array([0.2, 0.1, 1.0]), 0.35)
    t_p = np.array([0.7, 2.1, 0.4])
    images = []
    for name, pose in (("a", pose_text(R_p, t_p)), ("b", pose_text(R @ R_p, o_b + R @ (t_p - o_a)))):
        out = tmp_path / f"{name}.png"
        r = usvs("slice", "--no-noise", *volume_args(tmp_path / f"{name}.nrrd"), "--pose", pose, "--out", out)
        assert r.returncode == 0, r.stderr
        images.append(np.asarray(Image.open(out)).astype(int))
    assert (images[0] > 0).mean() > 0.2  # the plane crosses the volume
    diff = np.abs(images[0] - images[1])
    assert diff.max() <= 1 and diff.mean() < 0.01, (diff.max(), diff.mean())


# ---------------------------------------------------------------------------------------------
# Tracked sequences


def sample_trilinear(volume: sitk.Image, points_mm: np.ndarray) -> np.ndarray:
    """The volume at world points (n, 3) by trilinear interpolation; NaN outside."""
    a = sitk.GetArrayFromImage(volume).astype(np.float64)  # z, y, x
    origin, spacing, direction = geometry(volume)
    q = ((points_mm - origin) @ direction) / spacing  # continuous (i, j, k)
    out = np.full(len(q), np.nan)
    i0 = np.floor(q).astype(int)
    inside = np.all((i0 >= 0) & (i0 + 1 < np.array(a.shape[::-1])), axis=1)
    f = q[inside] - i0[inside]
    i, j, k = i0[inside].T
    acc = np.zeros(len(i))
    for c in range(8):
        dx, dy, dz = c & 1, (c >> 1) & 1, c >> 2
        w = np.where(dx, f[:, 0], 1 - f[:, 0]) * np.where(dy, f[:, 1], 1 - f[:, 1]) * np.where(dz, f[:, 2], 1 - f[:, 2])
        acc += w * a[k + dz, j + dy, i + dx]
    out[inside] = acc
    return out


@needs_liver
def test_reconstructed_liver_sweep_reproduces_a_frame_it_was_not_given(usvs, tmp_path, record_property):
    frames, rMi = read_sweep(LIVER)
    left_out = 70
    status = ["OK"] * len(frames)
    status[left_out] = "INVALID"  # skipped: the volume must predict it from its neighbours
    sequence = tmp_path / "liver.seq.mha"
    write_plus_sequence(sequence, frames, rMi, status)
    out = tmp_path / "liver.nrrd"
    r = usvs("reconstruct", sequence, "--out", out, "--spacing-mm", "0.8")
    assert r.returncode == 0, r.stderr
    m = re.search(
        r"from (\d+) frames \((\d+) skipped.*holes: ([\d.e+-]+) % .* before filling, ([\d.e+-]+) % after", r.stdout
    )
    assert m, r.stdout
    assert (int(m.group(1)), int(m.group(2))) == (len(frames) - 1, 1)
    assert float(m.group(4)) < 1.0
    volume = sitk.ReadImage(str(out))
    # Frame 70's fan pixels, at their world points, against the volume made without it.
    rows, cols = frames.shape[1:]
    v, u = np.mgrid[0:rows:4, 0:cols:4]
    grey = frames[left_out][v, u].astype(np.float64).ravel()
    points = (rMi[left_out] @ np.stack([u.ravel(), v.ravel(), np.zeros(u.size), np.ones(u.size)]))[:3].T
    predicted = sample_trilinear(volume, points)
    fan = (grey > 0) & np.isfinite(predicted) & (predicted > 0)
    assert fan.mean() > 0.3
    mean_abs = float(np.mean(np.abs(predicted[fan] - grey[fan])))
    ncc = float(np.corrcoef(predicted[fan], grey[fan])[0, 1])
    record_property(
        "summary_row",
        {
            "table": "liver sweep reconstruction",
            "row": {
                "left-out frame": str(left_out),
                "mean |Δgrey|": f"{mean_abs:.1f}",
                "NCC": f"{ncc:.3f}",
                "holes before/after %": f"{m.group(3)}/{m.group(4)}",
            },
        },
    )
    # Measured 3.4 grey levels and 0.98 (frames 34 ms apart, 0.49 mm at the image centre).
    assert mean_abs < 8 and ncc > 0.9, (mean_abs, ncc)


@needs_liver
def test_sequence_source_reconstructs_once_then_reads_the_cache(usvs, tmp_path):
    frames, rMi = read_sweep(LIVER)
    sequence = tmp_path / "liver.seq.mha"
    write_plus_sequence(sequence, frames[::4], rMi[::4], ["OK"] * len(frames[::4]))
    args = [
        "--set",
        "volume.source=sequence",
        "--set",
        f"volume.path={sequence}",
        "--set",
        "volume.sequence_spacing_mm=1.0",
        "--set",
        f"volume.cache_dir={tmp_path / 'cache'}",
    ]
    rows, cols = frames.shape[1:]
    top = (rMi[len(rMi) // 2] @ np.array([cols / 2, rows / 4, 0, 1]))[:3]  # in the middle frame's fan
    pose = ",".join(f"{c:.3f}" for c in top) + ",0,0,0"
    first = usvs("slice", *args, "--pose", pose, "--no-noise", "--out", tmp_path / "a.png", cache=False)
    assert first.returncode == 0, first.stderr
    assert "reconstructed" in first.stderr and "cached as" in first.stderr
    second = usvs("slice", *args, "--pose", pose, "--no-noise", "--out", tmp_path / "b.png", cache=False)
    assert second.returncode == 0, second.stderr
    assert "reconstructed" not in second.stderr
    a, b = np.asarray(Image.open(tmp_path / "a.png")), np.asarray(Image.open(tmp_path / "b.png"))
    assert np.array_equal(a, b) and (a > 0).mean() > 0.1


def tiny_sweep(n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """n frames of 20 × 16 pixels of 0.5 mm, 0.5 mm apart along z."""
    frames = np.full((n, 16, 20), 100, dtype=np.uint8)
    rMi = np.stack([np.array([[0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0.5 * k], [0, 0, 0, 1]]) for k in range(n)])
    return frames, rMi


@pytest.mark.parametrize(
    "case,names",
    [
        ("garbled_transform", ["seq.mha: Seq_Frame0002_ImageToReferenceTransform", "16 finite numbers"]),
        ("no_valid_frame", ["seq.mha", "none among 6 frames"]),
        ("unknown_transform_name", ["seq.mha", "Seq_Frame0000_ProbeToTrackerTransform"]),
        ("output_not_a_volume", ["--out", "out.png", ".nrrd"]),
        ("too_large", ["seq.mha", "volume.max_memory_mb"]),
    ],
)
def test_bad_sequences_exit_2_naming_the_file_and_write_nothing(usvs, tmp_path, case, names):
    frames, rMi = tiny_sweep()
    status = ["INVALID"] * 6 if case == "no_valid_frame" else ["OK"] * 6
    sequence = tmp_path / "seq.mha"
    write_plus_sequence(sequence, frames, rMi, status)
    if case == "garbled_transform":
        sequence.write_bytes(
            sequence.read_bytes().replace(
                b"Seq_Frame0002_ImageToReferenceTransform = 0.5", b"Seq_Frame0002_ImageToReferenceTransform = x"
            )
        )
    out = tmp_path / ("out.png" if case == "output_not_a_volume" else "out.nrrd")
    extra = {"unknown_transform_name": ["--transform", "ProbeToTracker"], "too_large": ["--spacing-mm", "0.005"]}
    r = usvs("reconstruct", sequence, "--out", out, *extra.get(case, []))
    assert r.returncode == 2, r.stderr
    for part in names:
        assert part in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seq.mha"]


def test_reconstruct_counts_skipped_frames_and_fills_the_sweep(usvs, tmp_path):
    frames, rMi = tiny_sweep()
    sequence = tmp_path / "seq.mha"
    write_plus_sequence(sequence, frames, rMi, ["OK", "OK", "INVALID", "OK", "OK", "OK"])
    out = tmp_path / "out.mha"
    r = usvs("reconstruct", sequence, "--out", out, "--splat", "nearest")
    assert r.returncode == 0, r.stderr
    assert "from 5 frames (1 skipped" in r.stdout, r.stdout
    back = sitk.ReadImage(str(out))
    np.testing.assert_allclose(back.GetSpacing(), (0.5, 0.5, 0.5), atol=1e-12)  # the frames' pixel size
    np.testing.assert_allclose(back.GetOrigin(), (0.0, 0.0, 0.0), atol=1e-12)
    a = sitk.GetArrayFromImage(back)
    assert np.all(a[:6, :16, :20] == 100)  # the skipped frame's plane filled from its neighbours
