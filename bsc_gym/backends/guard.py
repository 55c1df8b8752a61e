"""The command guard between a task env and the wire (DESIGN.md, *Backend*).

Every command a hardware world sends passes :class:`CommandGuard` first, in this order:

1. **finite**: a command (or a measured position) with NaN/inf never reaches the robot:
   the guard sends the stop command through its ``stop`` hook, then raises
   :class:`~bsc_gym.errors.SafetyStop`;
2. **device limits**: each axis is clipped to ``[low, high]``;
3. **rate and acceleration limits**: the change of each axis per control period is at
   most ``max_rate * dt`` and the change of that change at most ``max_accel * dt**2``
   (for a velocity command, ``max_rate`` is an acceleration limit and ``max_accel`` a
   jerk limit);
4. **box**: axis ``i`` drives coordinate ``i`` of the robot (a joint, or a workspace
   coordinate) in its positive direction; at or beyond ``box_high[i]`` a command above the
   stop value is replaced by the stop value, at or below ``box_low[i]`` one below it.
   The box overrides the rate limits (safety before smoothness);
5. the result is clipped to ``[low, high]`` once more (an acceleration limit may carry a
   command past its target).

:meth:`CommandGuard.stop` resets the limiter to the stop command at once: stopping is
never rate limited. No output of :meth:`CommandGuard.filter` is ever non-finite or outside
``[low, high]``.

Example:
    >>> import numpy as np
    >>> guard = CommandGuard(GuardConfig(low=(-1.0, -1.0), high=(1.0, 1.0),
    ...                                  max_rate=(10.0, 10.0)), dt=0.05)
    >>> guard.filter(np.array([2.0, -0.2])).tolist()   # clipped, then 10/s * 0.05 s
    [0.5, -0.2]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ConfigError, SafetyStop
from ..validation import FloatArray, check_real


def _floats(name: str, value: Sequence[float] | None, n: int | None,
            *, allow_inf: bool = False, positive: bool = False) -> tuple[float, ...] | None:
    if value is None:
        return None
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name}: expected a sequence of numbers, got {value!r}") from exc
    if n is not None and len(out) != n:
        raise ConfigError(f"{name}: expected {n} values (one per axis), got {len(out)}: {value!r}")
    for i, v in enumerate(out):
        if math.isnan(v) or (math.isinf(v) and not allow_inf):
            raise ConfigError(f"{name}[{i}]: expected a finite number, got {v}")
        if positive and not v > 0.0:
            raise ConfigError(f"{name}[{i}]: expected a value > 0 (inf: no limit), got {v}")
    return out


@dataclass(frozen=True)
class GuardConfig:
    """Limits of one robot's commands (one entry per command axis).

    Attributes:
        low: device lower limits (e.g. ``-1`` for a valve fully open one way).
        high: device upper limits.
        max_rate: largest change per second of each axis [units/s]; ``None`` or ``inf``:
            no limit.
        max_accel: largest change per second of that rate [units/s²]; ``None``/``inf``:
            none.
        box_low: lower edge of the box of the coordinate each axis drives (``-inf``: open);
            ``None``: no box.
        box_high: upper edge of that box (``inf``: open).
        stop: the stop command (zero valve opening, zero velocity); default zeros; it
            must lie within ``[low, high]``.
    """

    low: tuple[float, ...]
    high: tuple[float, ...]
    max_rate: tuple[float, ...] | None = None
    max_accel: tuple[float, ...] | None = None
    box_low: tuple[float, ...] | None = None
    box_high: tuple[float, ...] | None = None
    stop: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        low = _floats("low", self.low, None)
        assert low is not None
        n = len(low)
        if n == 0:
            raise ConfigError("low: expected at least one axis, got none")
        high = _floats("high", self.high, n)
        assert high is not None
        for i, (lo, hi) in enumerate(zip(low, high, strict=True)):
            if not lo < hi:
                raise ConfigError(f"axis {i}: expected low < high, got {lo} >= {hi}")
        _floats("max_rate", self.max_rate, n, allow_inf=True, positive=True)
        _floats("max_accel", self.max_accel, n, allow_inf=True, positive=True)
        if (self.box_low is None) != (self.box_high is None):
            raise ConfigError("box_low/box_high: give both or neither, got "
                              f"{self.box_low!r} and {self.box_high!r}")
        bl = _floats("box_low", self.box_low, n, allow_inf=True)
        bh = _floats("box_high", self.box_high, n, allow_inf=True)
        if bl is not None and bh is not None:
            for i, (lo, hi) in enumerate(zip(bl, bh, strict=True)):
                if not lo < hi:
                    raise ConfigError(f"box axis {i}: expected box_low < box_high, got "
                                      f"{lo} >= {hi}")
        stop = _floats("stop", self.stop, n)
        if stop is not None:
            for i, (s, lo, hi) in enumerate(zip(stop, low, high, strict=True)):
                if not lo <= s <= hi:
                    raise ConfigError(f"stop[{i}]: expected a value in [{lo}, {hi}], got {s}")

    @property
    def dim(self) -> int:
        """Number of command axes."""
        return len(self.low)


@dataclass
class GuardReport:
    """What the guard did to the last command (all counts are components).

    Attributes:
        clipped: components clipped to the device limits.
        rate_limited: components changed by the rate or acceleration limit.
        boxed: components set to the stop value at the edge of the box.
    """

    clipped: int = 0
    rate_limited: int = 0
    boxed: int = 0

    @property
    def changed(self) -> int:
        """Components the guard changed for any reason."""
        return self.clipped + self.rate_limited + self.boxed


class CommandGuard:
    """Makes a command safe to send (see the module docstring for the order of checks).

    Args:
        config: the limits.
        dt: control period [s] (the robot's time, not the wall clock's).
        stop: called with the stop command before a :class:`SafetyStop` is raised (a
            hardware world passes its sender); ``None``: nothing is sent.
    """

    def __init__(self, config: GuardConfig, dt: float,
                 stop: Callable[[FloatArray], Any] | None = None) -> None:
        if not isinstance(config, GuardConfig):
            raise ConfigError(f"config: expected a GuardConfig, got {type(config).__name__}")
        self.config = config
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self._stop_hook = stop
        n = config.dim
        self.low = np.array(config.low, dtype=np.float64)
        self.high = np.array(config.high, dtype=np.float64)
        self.stop_command = (np.zeros(n) if config.stop is None
                             else np.array(config.stop, dtype=np.float64))
        inf = np.full(n, np.inf)
        self.max_step = (inf if config.max_rate is None
                         else np.array(config.max_rate, dtype=np.float64) * self.dt)
        # per period, the step (rate x dt) may change by accel x dt²
        self.max_step_change = (inf if config.max_accel is None
                                else np.array(config.max_accel, dtype=np.float64) * self.dt**2)
        self.box_low = None if config.box_low is None else np.array(config.box_low, float)
        self.box_high = None if config.box_high is None else np.array(config.box_high, float)
        self.report = GuardReport()
        self.reset()

    @property
    def dim(self) -> int:
        """Number of command axes."""
        return self.config.dim

    def reset(self) -> None:
        """The robot is at rest on the stop command (the next command ramps from it)."""
        self.last = self.stop_command.copy()
        self._last_step = np.zeros(self.dim)
        self.report = GuardReport()

    def stop(self) -> FloatArray:
        """The stop command; the limiter jumps to it at once (stopping is not rate limited)."""
        self.reset()
        return self.stop_command.copy()

    def _refuse(self, message: str) -> SafetyStop:
        stop = self.stop()
        if self._stop_hook is not None:
            self._stop_hook(stop)
        return SafetyStop(message + "; the stop command was sent")

    def filter(self, command: Any, position: Any = None) -> FloatArray:
        """The guarded command for ``command`` with the robot at ``position``.

        Args:
            command: ``(dim,)`` command.
            position: ``(dim,)`` coordinates the axes drive (for the box); ``None``
                skips the box.

        Returns:
            A fresh finite ``(dim,)`` float64 array within ``[low, high]``; what was
            changed is in :attr:`report`.

        Raises:
            SafetyStop: for a non-finite command or position (after the stop hook ran).
            ConfigError: for a command or position of the wrong shape or type.
        """
        n = self.dim
        try:
            cmd = np.array(command, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"command: expected {n} numbers, got {command!r}") from exc
        if cmd.shape != (n,):
            raise ConfigError(f"command: expected shape ({n},), got {cmd.shape}")
        if not np.isfinite(cmd).all():
            raise self._refuse(f"command: non-finite value(s) {cmd.tolist()} refused")
        report = GuardReport()
        clipped = np.minimum(np.maximum(cmd, self.low), self.high)
        report.clipped = int(np.count_nonzero(clipped != cmd))
        step = clipped - self.last
        limited = np.minimum(np.maximum(step, -self.max_step), self.max_step)
        limited = np.minimum(np.maximum(limited, self._last_step - self.max_step_change),
                             self._last_step + self.max_step_change)
        limited = np.minimum(np.maximum(limited, -self.max_step), self.max_step)
        # where no limit acted, pass the command through bit for bit
        out = np.where(limited == step, clipped,
                       np.minimum(np.maximum(self.last + limited, self.low), self.high))
        report.rate_limited = int(np.count_nonzero(np.abs(out - clipped) > 1e-12))
        if self.box_low is not None and position is not None:
            try:
                pos = np.array(position, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"position: expected {n} numbers, got {position!r}") from exc
            if pos.shape != (n,):
                raise ConfigError(f"position: expected shape ({n},), got {pos.shape}")
            if not np.isfinite(pos).all():
                raise self._refuse(f"position: non-finite value(s) {pos.tolist()}: the robot's "
                                   "state cannot be trusted")
            assert self.box_high is not None
            s = self.stop_command
            outward = ((pos >= self.box_high) & (out > s)) | ((pos <= self.box_low) & (out < s))
            report.boxed = int(np.count_nonzero(outward))
            out = np.where(outward, s, out)
        # a box stop may jump further than a period's step: the limiter's memory may not
        self._last_step = np.minimum(np.maximum(out - self.last, -self.max_step), self.max_step)
        self.last = out
        self.report = report
        return out.copy()


def limit_speeds(config: GuardConfig, scale: Sequence[float], limits: Sequence[float]
                 ) -> GuardConfig:
    """``config`` with velocity axis ``i`` held to ``|u| scale[i] <= limits[i]`` (the first ones).

    A velocity command ``u`` in [-1, 1] reaches the robot as ``u * scale`` [rad/s]; this
    tightens ``low``/``high`` so that no command exceeds the robot's joint speed limit
    (its product specification), whatever scale or guard a config asks for.

    Example:
        >>> g = limit_speeds(GuardConfig(low=(-1.0,), high=(1.0,)), [2 * math.pi], [math.pi])
        >>> g.low, g.high
        ((-0.5,), (0.5,))
    """
    low, high = list(config.low), list(config.high)
    if len(scale) != len(limits) or len(limits) > len(low):
        raise ConfigError(f"limits: expected at most {len(low)} axes with one scale each, got "
                          f"{len(limits)} limits and {len(scale)} scales")
    for i, (s, lim) in enumerate(zip(scale, limits, strict=True)):
        if not (s > 0 and lim > 0):
            raise ConfigError(f"axis {i}: expected scale and speed limit > 0, got {s}, {lim}")
        bound = lim / s
        low[i], high[i] = max(low[i], -bound), min(high[i], bound)
    stop = config.stop
    return GuardConfig(low=tuple(low), high=tuple(high), max_rate=config.max_rate,
                       max_accel=config.max_accel, box_low=config.box_low,
                       box_high=config.box_high, stop=stop)
