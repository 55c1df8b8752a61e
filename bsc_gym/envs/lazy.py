"""Lazy package attributes and kernels: what a task needs is imported on first use.

``import bsc_gym`` reads every task bundle; with lazy package ``__init__`` modules that
costs no MuJoCo or numba import (PEP 562 module ``__getattr__``). Kernels written as
plain functions are compiled by numba only when asked for (:func:`jit_functions`).
"""

from __future__ import annotations

import importlib
import types
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_attributes(package: str, names: Mapping[str, str]) -> Callable[[str], object]:
    """A module ``__getattr__`` importing ``names[attr]`` (a relative module) on first use."""

    def __getattr__(attr: str) -> object:
        if attr in names:
            return getattr(importlib.import_module(names[attr], package), attr)
        raise AttributeError(f"module {package!r} has no attribute {attr!r}")

    return __getattr__


def on_first_use(module: str, package: str) -> Callable[[], types.ModuleType]:
    """A function returning the module ``module`` (relative to ``package``).

    The module is imported on the first call (e.g. numba kernels a process may never
    need); later calls return it at the cost of a list lookup.
    """
    cache: list[types.ModuleType] = []

    def get() -> types.ModuleType:
        if not cache:
            cache.append(importlib.import_module(module, package))
        return cache[0]

    return get


def jit_functions(module: types.ModuleType, names: Sequence[str],
                  specific: Mapping[str, Mapping[str, Any]] | None = None, **options: Any
                  ) -> dict[str, Any]:
    """Numba dispatchers of ``module``'s plain functions ``names``, calling one another.

    Each function's own code is compiled (``numba.njit(**options)``, on its first call,
    as any dispatcher), with globals where every name in ``names`` is the dispatcher of
    that function, so a compiled kernel calls the compiled helpers. ``specific[name]``
    adds options for one function; its ``"signature"`` (if any) compiles that one
    eagerly, for that signature only. The module itself is left as it is: its functions
    stay plain Python, which the interpreter runs (the same source, the same
    operations) until the dispatchers are asked for. numba is imported here, not with
    the module.
    """
    from numba import njit

    scope = dict(vars(module))
    out: dict[str, Any] = {}
    for name in names:
        fn = getattr(module, name)
        rebound = types.FunctionType(fn.__code__, scope, fn.__name__, fn.__defaults__,
                                     fn.__closure__)
        rebound.__qualname__ = fn.__qualname__
        rebound.__doc__ = fn.__doc__
        own = {**options, **(specific or {}).get(name, {})}
        signature = own.pop("signature", None)
        jit = njit(signature, **own) if signature is not None else njit(**own)
        out[name] = scope[name] = jit(rebound)
    return out


def module_attribute(module: str, name: str) -> Any:
    """The attribute ``name`` of the module ``module`` (imported if need be)."""
    return getattr(importlib.import_module(module), name)


class Kernels:
    """A module of plain kernel functions, and the same compiled by numba on first use.

    The module (``module`` relative to ``package``) names its kernels in ``KERNELS``
    (helpers first) and may give per-kernel numba options in ``JIT_OPTIONS`` (see
    :func:`jit_functions`); ``options`` apply to all of them (e.g. ``cache=True``).

    One per module and process, kept as a module attribute ``home`` (``(module name,
    attribute)``): it pickles as a reference to that attribute, so what holds it (a soil
    grid, through :class:`InterpretedFirst`) pickles too and shares the process's
    dispatchers when unpickled.

    Args:
        module: the module's name, relative to ``package``.
        package: the package it belongs to.
        home: where this object is kept, ``(module name, attribute)``.
        **options: numba options of every kernel.
    """

    def __init__(self, module: str, package: str, home: tuple[str, str], **options: Any
                 ) -> None:
        self.plain = on_first_use(module, package)
        self.home = home
        self._options = options
        self._compiled: types.SimpleNamespace | None = None

    def __reduce__(self) -> tuple[Callable[[str, str], Any], tuple[str, str]]:
        return module_attribute, self.home

    @property
    def built(self) -> bool:
        """Whether :meth:`compiled` has made the dispatchers in this process."""
        return self._compiled is not None

    def compiled(self) -> types.SimpleNamespace:
        """The kernels as numba dispatchers (numba imported now; each compiles when called)."""
        if self._compiled is None:
            m = self.plain()
            self._compiled = types.SimpleNamespace(**jit_functions(
                m, m.KERNELS, getattr(m, "JIT_OPTIONS", None), **self._options))
        return self._compiled


class InterpretedFirst:
    """One user's kernels: the plain source for its first ``budget`` calls, then compiled.

    The interpreter runs a kernel's own source, the same operations on the same float64
    values, so the results do not change at the switch (tested); what changes is the
    cost: no numba import or compilation for a user who needs few calls (e.g. a first
    dig), against some 10-30x the compiled time per call until the switch. A user made
    once the process has the compiled kernels (another user switched) uses them at once.

    Args:
        kernels: the kernel module.
        budget: interpreted calls before the switch (0: compiled from the first call).

    Attributes:
        compiled: whether calls now go to the compiled kernels.
        calls: interpreted calls so far.
    """

    def __init__(self, kernels: Kernels, budget: int) -> None:
        self.kernels = kernels
        self.budget = budget
        self.calls = 0
        self.compiled = kernels.built or budget <= 0

    def __call__(self) -> Any:
        """The kernels to call now (one interpreted call counted, while interpreted)."""
        if self.compiled:
            return self.kernels.compiled()
        self.calls += 1
        if self.calls > self.budget:
            self.compiled = True
            return self.kernels.compiled()
        return self.kernels.plain()
