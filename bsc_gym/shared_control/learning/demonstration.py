"""Recorded demonstrations: time stamps, normalized configurations, operator inputs."""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from typing import Any

import numpy as np

from .._checks import FloatArray, as_array


@dataclass(frozen=True)
class Demonstration:
    """A demonstration of a task.

    Attributes:
        t: ``(K,)`` strictly increasing time stamps [s].
        q: ``(K, m)`` configurations, each DOF normalized to [-1, 1] (SPEC conventions).
        u: ``(K, m_u)`` operator inputs (joystick axes in [-1, 1]), or ``None`` when the
            inputs were not recorded (learning then falls back to joint velocities).
        events: ``K`` strings, the task events of each sample joined by ``;`` (empty
            when none), or ``None``.
    """

    t: FloatArray
    q: FloatArray
    u: FloatArray | None = None
    events: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        t = as_array("t", self.t, ndim=1)
        if t.size < 2:
            raise ValueError(f"t: expected at least 2 samples, got {t.size} (empty demonstration)")
        q = as_array("q", self.q, shape=(t.size, None))
        if q.shape[1] < 1:
            raise ValueError(f"q: expected at least one DOF, got shape {q.shape}")
        steps = np.diff(t)
        if np.any(steps <= 0):
            k = int(np.flatnonzero(steps <= 0)[0])
            raise ValueError(
                f"t: expected strictly increasing time stamps, got t[{k}]={t[k]:g} "
                f"and t[{k + 1}]={t[k + 1]:g}"
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)
        if self.u is not None:
            u = as_array("u", self.u, shape=(t.size, None))
            object.__setattr__(self, "u", u)
        if self.events is not None:
            events = tuple(self.events)
            if len(events) != t.size or not all(isinstance(e, str) for e in events):
                raise ValueError(f"events: expected {t.size} strings, got {len(events)} items")
            object.__setattr__(self, "events", events)

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def dim(self) -> int:
        """Number of configuration DOF ``m``."""
        return int(self.q.shape[1])

    def velocities(self) -> FloatArray:
        """Joint velocities ``dq/dt`` by central differences [normalized units / s]."""
        return np.gradient(self.q, self.t, axis=0)

    def to_frame(self) -> Any:
        """Return a :class:`pandas.DataFrame` with columns ``t``, ``q0..``, ``u0..``."""
        import pandas as pd

        cols: dict[str, np.ndarray] = {"t": self.t}
        cols.update({f"q{j}": self.q[:, j] for j in range(self.q.shape[1])})
        if self.u is not None:
            cols.update({f"u{j}": self.u[:, j] for j in range(self.u.shape[1])})
        frame = pd.DataFrame(cols)
        if self.events is not None:
            frame["events"] = list(self.events)
        return frame

    @classmethod
    def from_frame(cls, frame: Any, source: str = "frame") -> Demonstration:
        """Rebuild a demonstration from :meth:`to_frame` output, validating its columns."""
        columns = [str(c) for c in frame.columns]
        if "t" not in columns:
            raise ValueError(f"{source}: missing column 't' (columns: {columns})")
        q_cols = _indexed(columns, "q", source)
        u_cols = _indexed(columns, "u", source)
        if not q_cols:
            raise ValueError(f"{source}: expected columns q0, q1, ... (columns: {columns})")
        try:
            return cls(
                t=frame["t"].to_numpy(dtype=np.float64),
                q=frame[q_cols].to_numpy(dtype=np.float64),
                u=frame[u_cols].to_numpy(dtype=np.float64) if u_cols else None,
                events=tuple(str(e) for e in frame["events"]) if "events" in columns else None,
            )
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{source}: {exc}") from exc

    def to_parquet(self, path: str | PathLike[str]) -> None:
        """Write the demonstration to a parquet file."""
        self.to_frame().to_parquet(path, index=False)

    @classmethod
    def from_parquet(cls, path: str | PathLike[str]) -> Demonstration:
        """Read a demonstration written by :meth:`to_parquet`.

        Raises:
            ValueError: if the file is not parquet or its columns are malformed.
        """
        import pandas as pd

        try:
            frame = pd.read_parquet(path)
        except FileNotFoundError:
            raise
        except (OSError, ValueError) as exc:
            raise ValueError(f"{path}: not a readable parquet file ({exc})") from exc
        return cls.from_frame(frame, source=str(path))


def _indexed(columns: list[str], prefix: str, source: str) -> list[str]:
    """Return ``prefix0, prefix1, ...`` in order, checking the indices are contiguous."""
    found = sorted(
        (int(c[len(prefix) :]), c)
        for c in columns
        if c.startswith(prefix) and c[len(prefix) :].isdigit()
    )
    indices = [i for i, _ in found]
    if indices != list(range(len(indices))):
        raise ValueError(f"{source}: columns {prefix}0.. are not contiguous: {indices}")
    return [c for _, c in found]
