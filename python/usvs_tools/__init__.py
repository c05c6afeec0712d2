"""Python side of usvs: run the ``usvs`` binary, read its outputs, sweep campaigns, draw figures.

The binary is found through the ``USVS_BIN`` environment variable, else at
``build/usvs`` of the source tree this package lives in.
"""

from usvs_tools.cli import UsvsResult, binary, run_usvs
from usvs_tools.logs import read_log, read_summary

__all__ = ["UsvsResult", "binary", "run_usvs", "read_log", "read_summary"]
