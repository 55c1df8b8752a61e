"""Benchmarks: run specs, a resumable result store, a parallel runner, statistics, plots.

A run = (env id, operator spec, assistance condition, seed); see :mod:`.protocol`.
"""

from .protocol import CONDITIONS, OperatorSpec, RunSpec, execute
from .runner import run_all
from .stats import Paired, mean_ci, paired
from .store import ResultStore

__all__ = [
    "CONDITIONS",
    "OperatorSpec",
    "Paired",
    "ResultStore",
    "RunSpec",
    "execute",
    "mean_ci",
    "paired",
    "run_all",
]
