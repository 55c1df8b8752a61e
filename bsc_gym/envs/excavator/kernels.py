"""Opting out of the interpreted first calls: compiled soil kernels from the first step.

A soil grid runs its kernels interpreted for its first calls (about one scripted
dig-and-dump cycle), then compiled (:class:`bsc_gym.envs.lazy.InterpretedFirst`): a
short run pays no numba import or compilation. A process that will step for long and
has a warm numba cache (benchmarks of the per-step speed, long training runs) loses
some 0.4 s of CPU to those interpreted calls; :func:`compile_kernels` skips them.
"""

from __future__ import annotations


def compile_kernels() -> None:
    """From now on, new soil grids (v0 and v1) call the compiled kernels from their first call.

    numba is imported now; each kernel compiles (or loads from numba's cache) on its
    first call, and a v1 circuit compiles at its first step along with its soil's.
    Grids made before keep their own budget of interpreted calls.
    """
    from .soil import KERNELS
    from .soil_v1 import KERNELS_V1

    KERNELS.compiled()
    KERNELS_V1.compiled()
