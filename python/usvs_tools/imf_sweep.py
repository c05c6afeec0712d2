"""The ImFusion liver sweep as a PLUS sequence metafile, for ``usvs reconstruct`` and
``volume.source: sequence`` (config/liver_sweep.yaml).

``python -m usvs_tools.imf_sweep FOLDER --out SWEEP.seq.mha`` reads ``FOLDER/liver_sweep.imf``
with the decoder that ships beside it (``FOLDER/decode_imf_sweep.py``, read in place: numpy and
PyAV) and writes its frames with their pixel → world [mm] matrices as a PLUS sequence metafile
(``Seq_Frame####_ImageToReferenceTransform``, status ``OK``, timestamps 34 ms apart). FOLDER is
``liver_sweep_imfusion/`` of the real data set (ImFusion GmbH, CC BY 4.0); nothing of it is
kept here.

Exit status: 0 written; 2 no such folder, no .imf or no decoder in it (a message on stderr).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np

#: The sweep's pixel size in x and y [mm] (the .imf's image header).
PIXEL_MM = 0.31481779
#: Frame period [s] of the sweep (6.08 s for 140 frames).
FRAME_PERIOD_S = 0.034


def read_sweep(folder: Path) -> tuple[np.ndarray, np.ndarray]:
    """The frames (n, rows, cols) uint8 and their pixel (column, row, 0, 1) → world [mm]
    matrices (n, 4, 4), decoded by ``folder/decode_imf_sweep.py`` (its matrices map image mm
    with the origin at the image centre; the pixel scale and centring are composed here)."""
    spec = importlib.util.spec_from_file_location("decode_imf_sweep", folder / "decode_imf_sweep.py")
    if spec is None or spec.loader is None:
        raise FileNotFoundError(f"{folder / 'decode_imf_sweep.py'}: no decoder")
    decoder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(decoder)
    frames, T = decoder.read_imf(str(folder / "liver_sweep.imf"))
    rows, cols = frames.shape[1:]
    s = PIXEL_MM
    pixel_to_image = np.array(
        [[s, 0, 0, -(cols - 1) / 2 * s], [0, s, 0, -(rows - 1) / 2 * s], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    return np.asarray(frames), np.asarray(T @ pixel_to_image)


def write_plus_sequence(path: Path, frames: np.ndarray, rMi: np.ndarray, status: list[str]) -> None:
    """A PLUS sequence metafile: frames (n, rows, cols) uint8, rMi (n, 4, 4) pixel → mm,
    one transform status per frame. Written beside the target, then renamed: whole or not at all."""
    n, rows, cols = frames.shape
    header = [
        "ObjectType = Image",
        "NDims = 3",
        "AnatomicalOrientation = RAI",
        "BinaryData = True",
        "BinaryDataByteOrderMSB = False",
        "CompressedData = False",
        f"DimSize = {cols} {rows} {n}",
        "ElementSpacing = 1 1 1",
        "Offset = 0 0 0",
        "TransformMatrix = 1 0 0 0 1 0 0 0 1",
        "ElementType = MET_UCHAR",
        "UltrasoundImageOrientation = MF",
    ]
    for k in range(n):
        key = f"Seq_Frame{k:04d}_"
        header.append(f"{key}FrameNumber = {k}")
        header.append(f"{key}ImageToReferenceTransform = " + " ".join(f"{v:.10g}" for v in rMi[k].ravel()))
        header.append(f"{key}ImageToReferenceTransformStatus = {status[k]}")
        header.append(f"{key}Timestamp = {FRAME_PERIOD_S * k:.3f}")
    header.append("ElementDataFile = LOCAL")
    part = path.with_name(f".{path.name}.part{os.getpid()}")
    with open(part, "wb") as f:
        f.write(("\n".join(header) + "\n").encode())
        f.write(np.ascontiguousarray(frames, dtype=np.uint8).tobytes())
    part.replace(path)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m usvs_tools.imf_sweep",
        description="write the ImFusion liver sweep (liver_sweep.imf and its decoder in FOLDER) "
        "as a PLUS sequence metafile",
    )
    p.add_argument("folder", type=Path, help="the folder holding liver_sweep.imf and decode_imf_sweep.py")
    p.add_argument("--out", type=Path, required=True, help="the sequence file to write (.seq.mha)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    for name in ("liver_sweep.imf", "decode_imf_sweep.py"):
        if not (args.folder / name).is_file():
            print(
                f"usvs_tools.imf_sweep: {args.folder / name}: no such file (FOLDER must hold {name})", file=sys.stderr
            )
            return 2
    if not args.out.parent.is_dir() and str(args.out.parent):
        print(f"usvs_tools.imf_sweep: --out {args.out}: the folder {args.out.parent} does not exist", file=sys.stderr)
        return 2
    frames, rMi = read_sweep(args.folder)
    write_plus_sequence(args.out, frames, rMi, ["OK"] * len(frames))
    print(f"{args.out}: {len(frames)} frames of {frames.shape[2]} x {frames.shape[1]} px")
    return 0


if __name__ == "__main__":
    sys.exit(main())
