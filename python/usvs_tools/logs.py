"""Reading the outputs of ``usvs run``: log.csv and summary.json."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

#: The columns of log.csv that ../shared/contract.md guarantees, in order (more follow).
CONTRACT_COLUMNS = (
    "iter,time_s,xg,yg,alpha,area,l1,xg_d,yg_d,alpha_d,area_d,l1_d,vx,vy,vz,wx,wy,wz,tx,ty,tz,tux,tuy,tuz"
).split(",")


def read_log(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The columns of a log.csv by name, as float arrays (one entry per control iteration)."""
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float, ndmin=1)
    return {name: np.asarray(data[name]) for name in data.dtype.names}


def read_summary(path: str | os.PathLike) -> dict:
    """The summary.json of a run as a dict."""
    return json.loads(Path(path).read_text())
