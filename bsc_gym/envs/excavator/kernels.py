"""Opting out of the interpreted first calls: compiled soil kernels from the first step.

A soil grid runs its kernels interpreted for its first calls (about one scripted
dig-and-dump cycle), then compiled (:class:`bsc_gym.envs.lazy.InterpretedFirst`): a
short run pays no numba import or compilation. A process that will step for long and
has a warm numba cache (benchmarks of the per-step speed, long training runs) loses
some 0.4 s of CPU to those interpreted calls; :func:`compile_kernels` skips them.
"""

from __future__ import annotations

from collections.abc import Sequence

from ...validation import check_int


def compile_kernels(versions: Sequence[int] = (0, 1)) -> None:
    """From now on, new soil grids of ``versions`` call the compiled kernels from their first call.

    numba is imported now; each kernel compiles (or loads from numba's cache) on its
    first call, but for v0's helpers with explicit signatures, which compile now (0.45
    s CPU on an empty cache); a v1 circuit compiles at its first step along with its
    soil's kernels. Grids made before keep their own budget of interpreted calls.

    Args:
        versions: the task versions (0: ``soil_kernels``, 1: ``soil_kernels_v1``).
    """
    from .soil import KERNELS
    from .soil_v1 import KERNELS_V1

    for version in versions:
        (KERNELS, KERNELS_V1)[check_int("versions", version, low=0, high=1)].compiled()
