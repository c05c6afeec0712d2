"""The command-line contract (../shared/contract.md): help, version, exit statuses, messages."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from conftest import DEFAULT_CONFIG

SUBCOMMANDS = ["run", "slice", "segment", "features", "bench", "volume", "reconstruct", "serve"]


def test_help_and_version(usvs):
    r = usvs("--help", cache=False)
    assert r.returncode == 0
    assert all(sub in r.stdout for sub in SUBCOMMANDS)
    r = usvs("--version", cache=False)
    assert r.returncode == 0 and r.stdout.startswith("usvs ")


@pytest.mark.parametrize("sub", SUBCOMMANDS)
def test_every_subcommand_has_help(usvs, sub):
    r = usvs(sub, "--help", cache=False)
    assert r.returncode == 0
    assert "--set" in r.stdout and "--help" in r.stdout


def test_unknown_subcommand_is_bad_input(usvs):
    r = usvs("fly", cache=False)
    assert r.returncode == 2


def test_slice_writes_the_bscan(usvs, tmp_path):
    out = tmp_path / "desired.png"
    r = usvs("slice", "--out", out)
    assert r.returncode == 0, r.stderr
    image = np.asarray(Image.open(out))
    assert image.shape == (256, 256) and image.dtype == np.uint8
    # The hypoechoic egg: a dark region in bright speckle.
    assert image.mean() > 80 and image.min() < 40


def test_slice_at_named_and_explicit_poses_differ(usvs, tmp_path):
    a, b = tmp_path / "initial.png", tmp_path / "explicit.png"
    assert usvs("slice", "--pose", "initial", "--out", a).returncode == 0
    assert usvs("slice", "--pose", "0,5,4,4,-6,0", "--no-noise", "--out", b).returncode == 0
    assert not np.array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b)))


def test_set_overrides_the_image_size(usvs, tmp_path):
    out = tmp_path / "small.png"
    r = usvs("slice", "--set", "image.width_px=100", "--set", "image.height_px=80", "--out", out)
    assert r.returncode == 0, r.stderr
    assert np.asarray(Image.open(out)).shape == (80, 100)


@pytest.mark.parametrize(
    "args, must_name",
    [
        (["--set", "servo.gain=-1"], "servo.gain"),
        (["--set", "servo.gian=1"], "servo.gian"),
        (["--set", "image.width_px=abc"], "image.width_px"),
        (["--pose", "1,2,3"], "--pose"),
        (["/nonexistent.yaml"], "/nonexistent.yaml"),
    ],
)
def test_bad_input_exits_2_names_the_culprit_and_writes_nothing(usvs, tmp_path, args, must_name):
    out = tmp_path / "never.png"
    r = usvs("slice", *args, "--out", out)
    assert r.returncode == 2
    assert must_name in r.stderr
    assert "expected" in r.stderr
    assert not out.exists()


def test_malformed_yaml_names_the_file_and_line(usvs, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("servo: {gain: [0.3\n")
    r = usvs("slice", bad, "--out", tmp_path / "x.png")
    assert r.returncode == 2
    assert str(bad) in r.stderr and "line" in r.stderr


def test_exported_mhd_slices_like_the_synthetic_volume(usvs, tmp_path):
    mhd = tmp_path / "egg.mhd"
    assert usvs("volume", "--out", mhd).returncode == 0
    assert (tmp_path / "egg.raw").stat().st_size > 0
    header = mhd.read_text()
    fields = dict(line.split(" = ", 1) for line in header.splitlines())
    assert fields["ElementType"] == "MET_UCHAR"
    assert np.allclose([float(v) for v in fields["ElementSpacing"].split()], [0.15, 0.05, 0.3], rtol=0, atol=1e-12)
    synthetic, loaded = tmp_path / "synthetic.png", tmp_path / "loaded.png"
    assert usvs("slice", "--no-noise", "--out", synthetic).returncode == 0
    r = usvs("slice", "--no-noise", "--set", "volume.source=mhd", "--set", f"volume.path={mhd}", "--out", loaded)
    assert r.returncode == 0, r.stderr
    assert np.array_equal(np.asarray(Image.open(synthetic)), np.asarray(Image.open(loaded)))


def test_png_stack_volume_is_sliced(usvs, tmp_path):
    stack = tmp_path / "stack"
    stack.mkdir()
    rng = np.random.default_rng(0)
    for k in range(40):
        Image.fromarray(rng.integers(60, 200, size=(300, 260), dtype=np.uint8)).save(stack / f"b{k:03d}.png")
    out = tmp_path / "from_stack.png"
    r = usvs(
        "slice",
        "--set",
        "volume.source=png_stack",
        "--set",
        f"volume.path={stack}",
        "--set",
        "volume.stack_origin_mm=[-26, 0, -10]",
        "--pose",
        "0,0,0,0,0,0",
        "--out",
        out,
    )
    assert r.returncode == 0, r.stderr
    image = np.asarray(Image.open(out))
    assert 60 <= image[10:200, 10:240].mean() <= 200


def test_png_stack_with_mismatched_sizes_is_refused(usvs, tmp_path):
    stack = tmp_path / "stack"
    stack.mkdir()
    Image.fromarray(np.zeros((30, 20), np.uint8)).save(stack / "a.png")
    Image.fromarray(np.zeros((31, 20), np.uint8)).save(stack / "b.png")
    r = usvs("slice", "--set", "volume.source=png_stack", "--set", f"volume.path={stack}", "--out", tmp_path / "x.png")
    assert r.returncode == 2 and "b.png" in r.stderr


def test_default_config_is_the_documented_one():
    assert DEFAULT_CONFIG.is_file()
