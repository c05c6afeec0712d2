"""Reading the outputs of ``usvs run``: log.csv and summary.json."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from usvs_tools.cli import StrPath

#: The columns of log.csv that ../shared/contract.md guarantees, in order (more follow).
CONTRACT_COLUMNS = (
    "iter,time_s,xg,yg,alpha,area,l1,xg_d,yg_d,alpha_d,area_d,l1_d,vx,vy,vz,wx,wy,wz,tx,ty,tz,tux,tuy,tuz"
).split(",")


def read_log(path: StrPath) -> dict[str, np.ndarray]:
    """The columns of a log.csv by name, as float arrays (one entry per control iteration)."""
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float, ndmin=1)
    if data.dtype.names is None:
        raise ValueError(f"{path}: no header row of column names")
    return {name: np.asarray(data[name]) for name in data.dtype.names}


def read_summary(path: StrPath) -> dict[str, Any]:
    """The summary.json of a run as a dict."""
    summary: dict[str, Any] = json.loads(Path(path).read_text())
    return summary
