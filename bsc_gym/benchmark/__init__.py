"""Benchmarks: run specs, a resumable result store, a parallel runner, statistics, plots.

A run = (env id, operator spec, assistance condition, seed); see :mod:`.protocol`.
The names below are imported on first use (:mod:`bsc_gym.envs.lazy`): a worker process
that only executes and stores runs never imports the statistics (scipy.stats) or plots.
"""

from ..envs.lazy import lazy_attributes

_NAMES = {
    "CONDITIONS": ".protocol",
    "OperatorSpec": ".protocol",
    "RunSpec": ".protocol",
    "execute": ".protocol",
    "run_all": ".runner",
    "Paired": ".stats",
    "mean_ci": ".stats",
    "paired": ".stats",
    "ResultStore": ".store",
}
__getattr__ = lazy_attributes(__name__, _NAMES)
__all__ = sorted(_NAMES)
