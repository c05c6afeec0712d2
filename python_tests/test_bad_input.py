"""Bad input through the binary: every case exits with status 2, prints one
message on stderr that names the file at fault and the key or what was expected, does not
crash, and writes nothing (no output image, no run folder, so no summary.json that could
pass for a finished run).

Each case builds its own small input in a temporary folder: a copy of the default config
with one key changed (written to ``bad.yaml``), or a small volume file. Its ``names`` are
strings stderr must contain; ``{dir}`` stands for the case's folder.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from conftest import DEFAULT_CONFIG

CRASH_SIGNS = ("Traceback", "terminate called", "Aborted", "core dumped", "Segmentation fault", "std::")


def config_with(folder: Path, **changes: object) -> Path:
    """The default config with each ``a__b=value`` set at key a.b, written to folder/bad.yaml."""
    config = yaml.safe_load(DEFAULT_CONFIG.read_text())
    for dotted, value in changes.items():
        *path, last = dotted.split("__")
        node = config
        for key in path:
            node = node.setdefault(key, {})
        node[last] = value
    out = folder / "bad.yaml"
    out.write_text(yaml.safe_dump(config, sort_keys=False))
    return out


def raw_config(folder: Path, text: str) -> Path:
    out = folder / "bad.yaml"
    out.write_text(text)
    return out


def mhd(folder: Path, header: str, raw: bytes | None = None) -> Path:
    """A MetaImage header (and its .raw data file when ``raw`` is given)."""
    path = folder / "v.mhd"
    path.write_text(header)
    if raw is not None:
        (folder / "v.raw").write_bytes(raw)
    return path


MHD_4X4X4 = (
    "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
    "ElementSpacing = 1 1 1\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = v.raw\n"
)


NRRD_4X4X4 = b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\nendian: little\n\n"


def _bytes(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def mhd_volume(header: str, raw: bytes | None = None) -> Callable[[Path], list[str]]:
    def args(d: Path) -> list[str]:
        return ["--set", "volume.source=mhd", "--set", f"volume.path={mhd(d, header, raw)}"]

    return args


def png_stack(sizes: list[tuple[int, int]], corrupt: bool = False) -> Callable[[Path], list[str]]:
    def args(d: Path) -> list[str]:
        stack = d / "stack"
        stack.mkdir()
        for k, (h, w) in enumerate(sizes):
            Image.fromarray(np.full((h, w), 100, np.uint8)).save(stack / f"b{k:03d}.png")
        if corrupt:
            (stack / f"b{len(sizes):03d}.png").write_bytes(b"\x89PNG\r\n\x1a\n not an image")
        return ["--set", "volume.source=png_stack", "--set", f"volume.path={stack}"]

    return args


def config_args(**changes: object) -> Callable[[Path], list[str]]:
    return lambda d: [str(config_with(d, **changes))]


@dataclass(frozen=True)
class Case:
    command: str  # run | slice
    args: Callable[[Path], list[str]]  # the arguments after the command, given the case's folder
    names: tuple[str, ...]  # what stderr must contain; {dir} is the case's folder
    extra: tuple[str, ...] = field(default=())


CASES = {
    "malformed_yaml": Case(
        "slice", lambda d: [str(raw_config(d, "servo: {gain: [0.3\n"))], ("{dir}/bad.yaml", "valid YAML", "line")
    ),
    "top_level_not_mapping": Case("slice", lambda d: [str(raw_config(d, "- 1\n- 2\n"))], ("{dir}/bad.yaml", "mapping")),
    "missing_config": Case("run", lambda d: [str(d / "absent.yaml")], ("{dir}/absent.yaml", "no such file")),
    "unknown_key": Case("run", config_args(servo__gian=0.3), ("{dir}/bad.yaml", "servo.gian", "unknown key")),
    "unknown_section": Case("slice", config_args(sevro={"gain": 1}), ("{dir}/bad.yaml", "sevro", "unknown key")),
    "wrong_type_number": Case(
        "run", config_args(servo__gain="fast"), ("{dir}/bad.yaml", "servo.gain", "finite number", "fast")
    ),
    "wrong_type_integer": Case(
        "slice", config_args(image__height_px=12.5), ("{dir}/bad.yaml", "image.height_px", "integer")
    ),
    "section_not_mapping": Case("run", config_args(servo=3), ("{dir}/bad.yaml", "servo", "mapping")),
    "bad_choice": Case("slice", config_args(object__shape="cube"), ("{dir}/bad.yaml", "object.shape", "egg", "cube")),
    "short_vector": Case(
        "slice", config_args(object__center_mm=[0, 40]), ("{dir}/bad.yaml", "object.center_mm", "3 numbers")
    ),
    "nan_in_vector": Case(
        "run",
        config_args(probe__initial={"position_mm": [0, float("nan"), 0], "rotation_deg": [0, 0, 0]}),
        ("{dir}/bad.yaml", "probe.initial.position_mm", "finite"),
    ),
    "nan_gain": Case("run", config_args(servo__gain=float("nan")), ("{dir}/bad.yaml", "servo.gain", "finite")),
    "infinite_pixel": Case(
        "slice", config_args(image__pixel_mm=float("inf")), ("{dir}/bad.yaml", "image.pixel_mm", "finite")
    ),
    "negative_size": Case("slice", config_args(image__width_px=-5), ("{dir}/bad.yaml", "image.width_px", "[16, 4096]")),
    "zero_size": Case("slice", config_args(image__height_px=0), ("{dir}/bad.yaml", "image.height_px", "[16, 4096]")),
    "zero_semi_axis": Case(
        "slice", config_args(object__semi_axes_mm=[20, 0, 10]), ("{dir}/bad.yaml", "object.semi_axes_mm", "> 0")
    ),
    "zero_gain": Case("run", config_args(servo__gain=0), ("{dir}/bad.yaml", "servo.gain", "> 0")),
    "negative_gain": Case("run", config_args(servo__gain=-0.3), ("{dir}/bad.yaml", "servo.gain", "> 0")),
    "zero_rate": Case("run", config_args(servo__rate_hz=0), ("{dir}/bad.yaml", "servo.rate_hz", "[0.1, 10000]")),
    "negative_seed": Case("slice", config_args(seed=-1), ("{dir}/bad.yaml", "seed", "non-negative integer")),
    "empty_value": Case("run", config_args(servo__max_iterations=None), ("{dir}/bad.yaml", "servo.max_iterations")),
    "inverted_volume_extent": Case(
        "slice",
        config_args(volume__min_mm=[0, 0, 0], volume__max_mm=[10, -1, 10]),
        ("{dir}/bad.yaml", "volume.max_mm", "greater"),
    ),
    "synthetic_volume_too_large": Case(
        "slice",
        config_args(volume__voxel_mm=[0.005, 0.005, 0.005]),
        ("{dir}/bad.yaml", "volume", "volume.max_memory_mb"),
    ),
    "mhd_missing": Case(
        "slice",
        lambda d: ["--set", "volume.source=mhd", "--set", f"volume.path={d}/none.mhd"],
        ("{dir}/none.mhd", "expected"),
    ),
    "mhd_corrupt_header": Case(
        "slice", mhd_volume("this is not a MetaImage header\n"), ("{dir}/v.mhd", "MetaImage header")
    ),
    "mhd_unsupported_voxel_type": Case(
        "slice",
        mhd_volume(MHD_4X4X4.replace("MET_UCHAR", "MET_LONG_LONG"), bytes(512)),
        ("{dir}/v.mhd", "voxels of 8, 16 or 32-bit integers"),
    ),
    "mhd_2d": Case(
        "slice",
        mhd_volume(
            MHD_4X4X4.replace("NDims = 3", "NDims = 2").replace("4 4 4", "4 4").replace("1 1 1", "1 1"), bytes(16)
        ),
        ("{dir}/v.mhd", "3 dimensions", "got 2 dimensions"),
    ),
    "mhd_4d": Case(
        "slice",
        mhd_volume(
            MHD_4X4X4.replace("NDims = 3", "NDims = 4").replace("4 4 4", "4 4 4 2").replace("1 1 1", "1 1 1 1"),
            bytes(128),
        ),
        ("{dir}/v.mhd", "3 dimensions", "got 4 dimensions"),
    ),
    "mhd_colour": Case(
        "slice",
        mhd_volume(MHD_4X4X4.replace("ElementType", "ElementNumberOfChannels = 3\nElementType"), bytes(192)),
        ("{dir}/v.mhd", "one value per voxel", "3 components"),
    ),
    "volume_unknown_extension": Case(
        "slice",
        lambda d: ["--set", "volume.source=file", "--set", f"volume.path={_file(d / 'v.vol')}"],
        ("{dir}/v.vol", "format ITK reads", "'.vol'"),
    ),
    "nrrd_truncated": Case(
        "slice",
        lambda d: [
            "--set",
            "volume.source=file",
            "--set",
            f"volume.path={_bytes(d / 'v.nrrd', NRRD_4X4X4 + bytes(40))}",
        ],
        ("{dir}/v.nrrd", "8-bit unsigned voxels", "40"),
    ),
    "mhd_too_large": Case(
        "slice", mhd_volume(MHD_4X4X4.replace("4 4 4", "100000 100000 1000")), ("{dir}/v.mhd", "volume.max_memory_mb")
    ),
    "raw_missing": Case("slice", mhd_volume(MHD_4X4X4), ("{dir}/v.mhd", "voxels", "Cannot open data file")),
    "raw_short": Case("slice", mhd_volume(MHD_4X4X4, bytes(63)), ("{dir}/v.mhd", "voxels", "ideal = 64 : actual = 63")),
    "png_stack_mismatched_sizes": Case("slice", png_stack([(30, 20), (31, 20)]), ("{dir}/stack/b001.png", "30 px")),
    "png_stack_corrupt_slice": Case(
        "slice", png_stack([(30, 20)], corrupt=True), ("{dir}/stack/b001.png", "readable PNG")
    ),
    "ground_truth_without_simulated_object": Case(
        "run",
        lambda d: [
            str(config_with(d, model__kind="ground_truth")),
            "--set",
            "volume.source=mhd",
            "--set",
            f"volume.path={d}/v.mhd",
        ],
        ("{dir}/bad.yaml", "model.kind", "volume.source synthetic", "ground_truth"),
    ),
    "png_stack_missing": Case(
        "slice",
        lambda d: ["--set", "volume.source=png_stack", "--set", f"volume.path={d}/no"],
        ("{dir}/no", "folder of PNG slices"),
    ),
    "desired_plane_misses_object": Case(
        "run",
        config_args(probe__desired={"position_mm": [0, 12, 22], "rotation_deg": [0, 0, 0]}),
        ("{dir}/bad.yaml", "probe.desired", "shows the object"),
    ),
    "bad_pose_argument": Case("slice", lambda d: ["--pose", "1,2,3"], ("--pose", "expected")),
    "contour_samples_below_4h": Case(
        "run",
        config_args(contour__harmonics=64, contour__samples=8),
        ("{dir}/bad.yaml", "contour.samples", "4 × contour.harmonics = 256"),
    ),
    "edge_fit_without_width": Case(
        "run", config_args(contour__edge_fit__sigma_mm=0), ("{dir}/bad.yaml", "contour.edge_fit.sigma_mm", "[0.01, 4]")
    ),
}

#: Bad output paths: the case's own --out replaces the test's.
OUTPUT_CASES = {
    "run_out_is_a_file": Case("run", lambda d: ["--out", str(_file(d / "taken"))], ("--out {dir}/taken", "a folder")),
    "run_out_under_a_file": Case(
        "run",
        lambda d: ["--out", str(_file(d / "taken") / "x")],
        ("--out {dir}/taken/x", "a folder that can be created"),
    ),
    "slice_out_not_png": Case("slice", lambda d: ["--out", str(d / "b.txt")], ("--out {dir}/b.txt", ".png")),
    "slice_out_folder_missing": Case(
        "slice", lambda d: ["--out", str(d / "no" / "b.png")], ("--out {dir}/no/b.png", "existing folder")
    ),
    "slice_truth_not_png": Case(
        "slice", lambda d: ["--out", str(d / "b.png"), "--truth", str(d / "t.jpeg")], ("--truth {dir}/t.jpeg", ".png")
    ),
}


def _file(path: Path) -> Path:
    path.write_text("a file, not a folder\n")
    return path


@pytest.mark.parametrize("name", sorted(CASES) + sorted(OUTPUT_CASES))
def test_bad_input_exits_2_names_the_culprit_and_writes_nothing(usvs, tmp_path, name):
    case = CASES.get(name) or OUTPUT_CASES[name]
    case_dir = tmp_path / "case"
    case_dir.mkdir()
    args = case.args(case_dir)
    out = tmp_path / ("out.png" if case.command == "slice" else "out")
    if name not in OUTPUT_CASES:
        args += ["--out", str(out)]
    before = sorted(case_dir.rglob("*"))
    r = usvs(case.command, *args, *(["--no-plots"] if case.command == "run" else []))
    context = f"{name}: usvs {case.command} {' '.join(args)}\nexit {r.returncode}\nstderr: {r.stderr}"
    assert r.returncode == 2, context
    for part in case.names:
        assert part.format(dir=case_dir) in r.stderr, f"missing {part!r} in the message of {context}"
    assert "expected" in r.stderr, context
    assert not any(sign in r.stderr for sign in CRASH_SIGNS), context
    assert len(r.stderr.strip().splitlines()) == 1, f"{context}\nmore than usvs's one message on stderr"
    assert r.stdout == "", context
    assert not out.exists(), f"{context}\n{out} was written"
    assert sorted(case_dir.rglob("*")) == before, f"{context}\nfiles were written in {case_dir}"


def test_at_least_twenty_distinct_cases():
    assert len(CASES) + len(OUTPUT_CASES) >= 20
