"""DICOM B-mode files through ``usvs segment``: grey levels, pixel size, frames and scan mask
against pydicom as the independent reader (include/usvs/BModeImage.h gives the rules checked).

Three sources: the real ultrasound files of the PyPI package pydicom-data (uncompressed, JPEG
baseline and lossless, JPEG 2000, RLE; grey, RGB, YBR, palette; single and multi-frame), small
files pydicom writes here for exact checks, and the vessel phantom of ../shared/data/real (read in
place, skipped where absent).
"""

from __future__ import annotations

import importlib.util
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pydicom
import pytest
from PIL import Image
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.pixels import apply_color_lut
from pydicom.sequence import Sequence as DicomSequence
from pydicom.uid import ExplicitVRLittleEndian, UltrasoundImageStorage, generate_uid

from usvs_tools import cli


def pydicom_data() -> Path:
    """The data folder of the PyPI package pydicom-data (its module is data_store)."""
    spec = importlib.util.find_spec("data_store")
    assert spec is not None and spec.origin is not None, "pydicom-data is not installed (python/requirements.txt)"
    return Path(spec.origin).parent / "data"


PYDICOM_DATA = pydicom_data()
REAL = cli.SOURCE_ROOT.parent / "shared" / "data" / "real"
PHANTOM = REAL / "vascular_phantom_redwood"
LUMA = np.array([0.299, 0.587, 0.114])  # ITU-R BT.601


@dataclass
class Segmented:
    """What ``usvs segment --write-image`` wrote: features.json, the grey frame and its scan mask."""

    features: dict[str, Any]
    grey: np.ndarray
    scan: np.ndarray  # bool, True where scan


def segment(usvs: Callable[..., cli.UsvsResult], image: Path, out: Path, *args: object) -> Segmented:
    """Runs ``usvs segment IMAGE --write-image --out OUT ARGS`` (a seed circle at the image's centre
    unless ARGS give --init); the segmentation itself may fail (exit 1), the reading may not."""
    if "--init" not in args:
        ds = pydicom.dcmread(image, stop_before_pixels=True)
        args = (*args, "--init", f"{ds.Columns // 2},{ds.Rows // 2},10")
    r = usvs("segment", image, "--write-image", "--out", out, *args)
    assert r.returncode in (0, 1), r.stderr
    return Segmented(
        json.loads((out / "features.json").read_text()),
        np.asarray(Image.open(out / "image.png")),
        np.asarray(Image.open(out / "scan.png")) > 0,
    )


def scaled(values: np.ndarray, bits: int) -> np.ndarray:
    """The documented rule for samples of `bits` bits: round(v·255 / (2^bits − 1))."""
    return np.asarray(np.round(values.astype(np.float64) * 255.0 / (2**bits - 1)))


def reference_grey(path: Path, frame: int) -> np.ndarray:
    """The grey frame by BModeImage.h's rules, decoded by pydicom (float, not rounded for colour)."""
    ds = pydicom.dcmread(path)
    pixels = ds.pixel_array  # YBR is returned as RGB, JPEG 2000 as RGB
    if int(ds.get("NumberOfFrames", 1)) > 1:
        pixels = pixels[frame]
    interpretation = ds.PhotometricInterpretation
    if interpretation == "PALETTE COLOR":
        pixels = apply_color_lut(pixels, ds)
        bits = int(ds.RedPaletteColorLookupTableDescriptor[2])
    else:
        bits = int(ds.BitsStored)
        if int(ds.PixelRepresentation) == 1:
            pixels = pixels.astype(np.int64) + 2 ** (bits - 1)
    grey = scaled(pixels, bits)
    if grey.ndim == 3:
        return np.asarray(grey @ LUMA)
    return 255 - grey if interpretation == "MONOCHROME1" else grey


def tissue_region(path: Path) -> Dataset | None:
    """The ultrasound region the reader must choose: the largest of 2D tissue, the first of equal ones."""
    ds = pydicom.dcmread(path, stop_before_pixels=True)
    best: Dataset | None = None
    best_area = 0
    for r in ds.get("SequenceOfUltrasoundRegions", []):
        if r.RegionSpatialFormat == 1 and r.RegionDataType == 1:
            width = r.RegionLocationMaxX1 - r.RegionLocationMinX0 + 1
            area = width * (r.RegionLocationMaxY1 - r.RegionLocationMinY0 + 1)
            if best is None or area > best_area:
                best, best_area = r, area
    return best


def bounds(region: Dataset, columns: int, rows: int) -> list[int]:
    """The region's bounds clipped to the image (OBXXXX1A's MaxX1 is its width, one too many)."""
    return [
        int(region.RegionLocationMinX0),
        int(region.RegionLocationMinY0),
        min(int(region.RegionLocationMaxX1), columns - 1),
        min(int(region.RegionLocationMaxY1), rows - 1),
    ]


def assert_grey_matches(ours: np.ndarray, reference: np.ndarray, share_within_1: float = 1.0) -> None:
    """Every pixel (or the share given) within ±1 grey level of the rounded reference."""
    assert ours.shape == reference.shape
    within = np.abs(ours.astype(np.float64) - np.round(reference)) <= 1
    assert within.mean() >= share_within_1, f"{within.mean():.5f} of the pixels within ±1, {share_within_1} expected"


# (file, frame, the file whose pydicom decoding is the reference, share of pixels within ±1, least
# share of the region that is scan). The scan shares are what the mask rule gives on these files,
# with a margin: the lymph node (US1) and the echo cines fill about 0.6 and 0.3 of their frames,
# the bladder panel (ALOKA) about 0.94, the Philips water phantom (OBXXXX1A) shows a band of echo
# only, 0.07.
REAL_FILES = [
    ("US1_UNCR.dcm", 0, "US1_UNCR.dcm", 1.0, 0.5),  # RGB, no region
    ("US1_J2KR.dcm", 0, "US1_J2KR.dcm", 1.0, 0.5),  # JPEG 2000 lossless, YBR_RCT
    ("US1_J2KI.dcm", 0, "US1_J2KI.dcm", 1.0, 0.5),  # JPEG 2000 lossy, YBR_ICT
    # JPEG baseline YBR_FULL_422, 120 frames. Grey is Y; pydicom's RGB is clipped to 0..255, so
    # the luma of saturated colour pixels (the few coloured markers) differs from Y by a few levels.
    ("color3d_jpeg_baseline.dcm", 0, "color3d_jpeg_baseline.dcm", 0.999, 0.5),
    ("color3d_jpeg_baseline.dcm", 119, "color3d_jpeg_baseline.dcm", 0.999, 0.5),
    ("gdcm-US-ALOKA-16.dcm", 0, "gdcm-US-ALOKA-16.dcm", 1.0, 0.9),  # 16-bit palette, implicit VR
    ("gdcm-US-ALOKA-16_big.dcm", 0, "gdcm-US-ALOKA-16.dcm", 1.0, 0.9),  # the same, big endian
    ("JPGLosslessP14SV1_1s_1f_8b.dcm", 0, "JPGLosslessP14SV1_1s_1f_8b.dcm", 1.0, 0.3),  # MONOCHROME2
    ("OBXXXX1A.dcm", 0, "OBXXXX1A.dcm", 1.0, 0.05),  # 8-bit palette
    ("OBXXXX1A_rle_2frame.dcm", 1, "OBXXXX1A_rle_2frame.dcm", 1.0, 0.05),  # RLE, 2 frames
    # Big endian, 2 frames: pydicom's palette on this file's big-endian LUT differs from its
    # little-endian twin's, whose decoding is then the reference.
    ("OBXXXX1A_expb_2frame.dcm", 1, "OBXXXX1A_2frame.dcm", 1.0, 0.05),
    ("color-pl.dcm", 0, "color-pl.dcm", 1.0, 0.8),  # RGB by plane
]


@pytest.mark.parametrize("name, frame, reference, share_within_1, scan_share", REAL_FILES)
def test_real_ultrasound_files_read_as_pydicom_reads_them(
    usvs, tmp_path, name, frame, reference, share_within_1, scan_share
):
    path = PYDICOM_DATA / name
    ds = pydicom.dcmread(path, stop_before_pixels=True)
    s = segment(usvs, path, tmp_path / "out", "--frame", frame, "--set", "image.pixel_mm=0.3")
    f = s.features
    assert f["image_size_px"] == [ds.Columns, ds.Rows]
    assert f["frame"] == frame and f["frame_count"] == int(ds.get("NumberOfFrames", 1))
    region = tissue_region(path)
    if region is not None:
        assert f["pixel_mm_source"] == "dicom_region"
        assert f["pixel_mm"] == pytest.approx(10 * (region.PhysicalDeltaX + region.PhysicalDeltaY) / 2, rel=1e-12)
        assert f["scan_region_px"] == bounds(region, ds.Columns, ds.Rows)
    else:
        assert f["pixel_mm_source"] == "config" and f["pixel_mm"] == pytest.approx(0.3)
        assert f["scan_region_px"] == [0, 0, ds.Columns - 1, ds.Rows - 1]
    assert_grey_matches(s.grey, reference_grey(PYDICOM_DATA / reference, frame), share_within_1)
    x0, y0, x1, y1 = f["scan_region_px"]
    inside = s.scan[y0 : y1 + 1, x0 : x1 + 1]
    assert inside.sum() == s.scan.sum(), "scan outside the ultrasound region"
    assert inside.mean() >= scan_share
    assert f["scan_fraction"] == pytest.approx(s.scan.mean())


def test_frames_of_a_cine_differ_and_the_frame_count_bounds_frame(usvs, tmp_path):
    path = PYDICOM_DATA / "color3d_jpeg_baseline.dcm"
    first = segment(usvs, path, tmp_path / "a", "--frame", 0)
    later = segment(usvs, path, tmp_path / "b", "--frame", 60)
    assert first.features["frame_count"] == 120
    assert np.abs(first.grey.astype(int) - later.grey).mean() > 1
    r = usvs("segment", path, "--frame", 120, "--init", "320,240,10", "--out", tmp_path / "c")
    assert r.returncode == 2
    assert str(path) in r.stderr and "--frame 120" in r.stderr and "120 frame(s)" in r.stderr
    assert not (tmp_path / "c").exists()


# --- Small files written here: exact checks of each rule ------------------------------------


def region_item(
    box: Sequence[int], delta_cm: tuple[float, float] = (0.01, 0.01), data_type: int = 1, units: int = 3
) -> Dataset:
    """An item of the Sequence of Ultrasound Regions: bounds x0, y0, x1, y1 [px], 2D."""
    r = Dataset()
    r.RegionSpatialFormat = 1 if data_type == 1 else 0
    r.RegionDataType = data_type
    r.RegionFlags = 0
    r.RegionLocationMinX0, r.RegionLocationMinY0, r.RegionLocationMaxX1, r.RegionLocationMaxY1 = box
    r.PhysicalUnitsXDirection = units
    r.PhysicalUnitsYDirection = units
    r.PhysicalDeltaX, r.PhysicalDeltaY = delta_cm
    return r


def write_dicom(
    path: Path,
    pixels: np.ndarray,
    interpretation: str = "MONOCHROME2",
    bits_stored: int = 8,
    regions: Sequence[Dataset] = (),
    pixel_spacing_mm: Sequence[float] | None = None,
) -> Path:
    """A DICOM ultrasound file (explicit VR little endian) of `pixels` (frames first if 3-D grey
    or 4-D colour)."""
    ds = Dataset()
    ds.file_meta = FileMetaDataset()
    ds.file_meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds.file_meta.MediaStorageSOPClassUID = UltrasoundImageStorage
    ds.file_meta.MediaStorageSOPInstanceUID = generate_uid()
    ds.SOPClassUID = ds.file_meta.MediaStorageSOPClassUID
    ds.SOPInstanceUID = ds.file_meta.MediaStorageSOPInstanceUID
    ds.Modality = "US"
    ds.set_pixel_data(pixels, interpretation, bits_stored)
    if regions:
        ds.SequenceOfUltrasoundRegions = DicomSequence(list(regions))
    if pixel_spacing_mm is not None:
        ds.PixelSpacing = list(pixel_spacing_mm)
    ds.save_as(path, enforce_file_format=True)
    return path


RNG = np.random.default_rng(16)


def speckle(shape: tuple[int, ...], low: int = 30, high: int = 256, dtype: type = np.uint8) -> np.ndarray:
    return RNG.integers(low, high, size=shape).astype(dtype)


def test_grey_8_bit_with_a_region_is_exact_with_the_region_as_scan(usvs, tmp_path):
    pixels = speckle((60, 80))
    path = write_dicom(tmp_path / "a.dcm", pixels, regions=[region_item([5, 4, 74, 55])])
    s = segment(usvs, path, tmp_path / "out")
    np.testing.assert_array_equal(s.grey, pixels)
    assert s.features["pixel_mm"] == pytest.approx(0.1) and s.features["pixel_mm_source"] == "dicom_region"
    assert s.features["scan_region_px"] == [5, 4, 74, 55]
    expected = np.zeros_like(s.scan)
    expected[4:56, 5:75] = True
    np.testing.assert_array_equal(s.scan, expected)
    assert s.features["scan_fraction"] == pytest.approx(70 * 52 / (80 * 60))


@pytest.mark.parametrize(
    "interpretation, bits, dtype, low, high",
    [
        ("MONOCHROME2", 12, np.uint16, 0, 4096),
        ("MONOCHROME2", 16, np.uint16, 0, 65536),
        ("MONOCHROME2", 16, np.int16, -32768, 32768),
        ("MONOCHROME1", 8, np.uint8, 0, 256),
    ],
)
def test_grey_samples_are_mapped_by_their_stored_bits(usvs, tmp_path, interpretation, bits, dtype, low, high):
    pixels = speckle((40, 50), low, high, dtype)
    path = write_dicom(tmp_path / "g.dcm", pixels, interpretation, bits)
    s = segment(usvs, path, tmp_path / "out")
    offset = 2 ** (bits - 1) if dtype == np.int16 else 0
    expected = scaled(pixels.astype(np.int64) + offset, bits)
    np.testing.assert_array_equal(s.grey, 255 - expected if interpretation == "MONOCHROME1" else expected)


def test_rgb_is_read_as_its_luma(usvs, tmp_path):
    pixels = speckle((40, 50, 3))
    path = write_dicom(tmp_path / "c.dcm", pixels, "RGB")
    s = segment(usvs, path, tmp_path / "out")
    assert_grey_matches(s.grey, pixels.astype(np.float64) @ LUMA)


def test_ybr_full_is_read_as_its_y(usvs, tmp_path):
    pixels = speckle((40, 50, 3))
    pixels[..., 1:] = RNG.integers(112, 144, size=(40, 50, 2))  # near-grey chroma
    path = write_dicom(tmp_path / "y.dcm", pixels, "YBR_FULL")
    s = segment(usvs, path, tmp_path / "out")
    np.testing.assert_array_equal(s.grey, pixels[..., 0])


def test_multi_frame_gives_the_frame_asked_for(usvs, tmp_path):
    pixels = speckle((3, 30, 40))
    path = write_dicom(tmp_path / "m.dcm", pixels)
    s = segment(usvs, path, tmp_path / "out", "--frame", 2)
    np.testing.assert_array_equal(s.grey, pixels[2])
    assert s.features["frame"] == 2 and s.features["frame_count"] == 3


@pytest.mark.parametrize(
    "regions, spacing, pixel_mm, source",
    [
        ([], [0.25, 0.25], 0.25, "pixel_spacing"),
        ([], None, 0.37, "config"),
        ([], [0, 0], 0.37, "config"),  # 0\0: unknown
        ([region_item([0, 0, 39, 29], (0.01, 0.01005))], None, 0.10025, "dicom_region"),  # within 1 %: the mean
        ([region_item([0, 0, 39, 29], units=0)], [0.25, 0.25], 0.25, "pixel_spacing"),  # region not in cm
    ],
)
def test_pixel_size_comes_from_the_region_else_the_spacing_else_the_config(
    usvs, tmp_path, regions, spacing, pixel_mm, source
):
    path = write_dicom(tmp_path / "p.dcm", speckle((30, 40)), regions=regions, pixel_spacing_mm=spacing)
    s = segment(usvs, path, tmp_path / "out", "--set", "image.pixel_mm=0.37")
    assert s.features["pixel_mm"] == pytest.approx(pixel_mm, rel=1e-12)
    assert s.features["pixel_mm_source"] == source


def test_largest_tissue_region_is_chosen_and_a_grey_bar_region_is_not_scan(usvs, tmp_path):
    regions = [
        region_item([0, 0, 19, 19], (0.02, 0.02)),
        region_item([20, 5, 79, 54], (0.01, 0.01)),
        region_item([22, 8, 29, 30], (0, 0), data_type=13, units=0),  # a grey bar drawn on the scan
    ]
    path = write_dicom(tmp_path / "r.dcm", speckle((60, 80)), regions=regions)
    s = segment(usvs, path, tmp_path / "out", "--init", "50,30,8")
    assert s.features["scan_region_px"] == [20, 5, 79, 54]
    assert s.features["pixel_mm"] == pytest.approx(0.1)
    expected = np.zeros_like(s.scan)
    expected[5:55, 20:80] = True
    expected[8:31, 22:30] = False
    np.testing.assert_array_equal(s.scan, expected)


def test_sector_surroundings_and_colour_overlays_are_not_scan(usvs, tmp_path):
    """A sector of speckle on black, a white label in the black and a red Doppler patch in the
    sector: the scan is the sector without the patch."""
    size = (120, 160)
    v, u = np.mgrid[0 : size[0], 0 : size[1]]
    radius = np.hypot(u - 80, v)
    angle = np.degrees(np.arctan2(u - 80, v))
    sector = (radius <= 115) & (np.abs(angle) <= 40)
    grey = np.where(sector, speckle(size), 0).astype(np.uint8)
    rgb = np.repeat(grey[..., None], 3, axis=2)
    rgb[5:12, 5:30] = 255  # label
    rgb[60:70, 70:90] = [200, 20, 20]  # Doppler colour
    path = write_dicom(tmp_path / "s.dcm", rgb, "RGB", regions=[region_item([0, 0, size[1] - 1, size[0] - 1])])
    s = segment(usvs, path, tmp_path / "out", "--init", "80,90,8")
    assert not s.scan[5:12, 5:30].any() and not s.scan[60:70, 70:90].any()
    expected = sector.copy()
    expected[60:70, 70:90] = False
    # The scan is the sector's convex hull: the sector, give or take its rasterised edge.
    assert (s.scan != expected).sum() <= 0.02 * expected.sum()


# --- Bad files: exit 2, the file named, nothing written -------------------------------------


def no_pixel_data(d: Path) -> Path:
    path = write_dicom(d / "nopix.dcm", speckle((20, 20)))
    ds = pydicom.dcmread(path)
    del ds.PixelData
    ds.save_as(path)
    return path


def truncated(d: Path) -> Path:
    data = (PYDICOM_DATA / "US1_UNCR.dcm").read_bytes()
    path = d / "truncated.dcm"
    path.write_bytes(data[: len(data) // 2])
    return path


def truncated_jpeg(d: Path) -> Path:
    data = (PYDICOM_DATA / "JPGLosslessP14SV1_1s_1f_8b.dcm").read_bytes()
    path = d / "truncated_jpeg.dcm"
    path.write_bytes(data[: len(data) // 2])
    return path


def text_named_dcm(d: Path) -> Path:
    path = d / "notes.dcm"
    path.write_text("not a DICOM file\n")
    return path


def unknown_bytes(d: Path) -> Path:
    path = d / "image.bin"
    path.write_bytes(bytes(range(256)) * 4)
    return path


def non_square(d: Path) -> Path:
    return write_dicom(d / "non_square.dcm", speckle((30, 40)), regions=[region_item([0, 0, 39, 29], (0.01, 0.0102))])


BAD_FILES: dict[str, tuple[Callable[[Path], Path], tuple[str, ...], tuple[str, ...]]] = {
    # name: (the file, extra arguments, what stderr names besides the file)
    "truncated": (truncated, (), ("truncated",)),
    "truncated_jpeg": (truncated_jpeg, (), ("truncated",)),
    "not_dicom_but_named_dcm": (text_named_dcm, (), ("DICOM",)),
    "neither_png_nor_dicom": (unknown_bytes, (), ("PNG or DICOM", "DICM at byte 128")),
    "no_pixel_data": (no_pixel_data, (), ("Pixel Data",)),
    "frame_out_of_range": (lambda d: write_dicom(d / "one.dcm", speckle((20, 20))), ("--frame", "1"), ("1 frame(s)",)),
    "negative_frame": (lambda d: write_dicom(d / "one.dcm", speckle((20, 20))), ("--frame", "-1"), ("--frame -1",)),
    "non_square_pixels": (non_square, (), ("square pixels", "PhysicalDeltaX")),
    "too_small": (lambda d: write_dicom(d / "small.dcm", speckle((12, 40))), (), ("16x16",)),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_file_exits_2_naming_it_and_writes_nothing(usvs, tmp_path, name):
    make, extra, names = BAD_FILES[name]
    folder = tmp_path / "in"
    folder.mkdir()
    path = make(folder)
    out = tmp_path / "out"
    r = usvs("segment", path, "--init", "5,5,3", "--out", out, *extra)
    context = f"{name}: exit {r.returncode}, stderr: {r.stderr}"
    assert r.returncode == 2, context
    assert str(path) in r.stderr and "expected" in r.stderr, context
    for part in names:
        assert part in r.stderr, context
    assert len(r.stderr.strip().splitlines()) == 1, context
    assert not out.exists(), context


# --- The vessel phantom of ../shared/data/real -----------------------------------------------


@pytest.mark.skipif(not PHANTOM.is_dir(), reason=f"no real data at {PHANTOM} (../shared/data/real)")
@pytest.mark.parametrize("name", ["IM-0001-0003", "IM-0001-0004"])
def test_vessel_phantom_gives_its_pixel_size_and_its_b_mode_part(usvs, tmp_path, name):
    path = PHANTOM / f"{name}.dcm"
    s = segment(usvs, path, tmp_path / "out")
    f = s.features
    assert f["pixel_mm_source"] == "dicom_region"
    assert f["pixel_mm"] == pytest.approx(0.0607, abs=5e-5)
    assert f["scan_region_px"] == [113, 0, 1038, 693]
    assert_grey_matches(s.grey, reference_grey(path, 0))
    # The folder's grey PNG of the region (luminance, made with other tools) is our frame's crop.
    derived = np.asarray(Image.open(PHANTOM / f"{name}_grey_bmode.png"))
    assert_grey_matches(s.grey[0:694, 113:1039], derived.astype(np.float64))
    # The scan: the B-mode rectangle inside the region (columns 268..883, rows 18..675 by eye on
    # the image), its dark left edge (a shadow as black as the surroundings) included.
    rows, columns = np.nonzero(s.scan)
    assert abs(columns.min() - 268) <= 2 and abs(columns.max() - 883) <= 2
    assert abs(rows.min() - 18) <= 2 and abs(rows.max() - 675) <= 2
    assert s.scan[rows.min() : rows.max() + 1, columns.min() : columns.max() + 1].mean() > 0.99
