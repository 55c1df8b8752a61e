"""The learned task model: temporally ordered subgoals (SPEC §1.3, eq. 2.10)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import FloatArray, as_array

FORMAT = "bsc_gym.SubgoalModel"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class SubgoalModel:
    """Subgoals learned from a demonstration, in execution order.

    Attributes:
        means: ``(n, m)`` subgoal positions in normalized coordinates (the cluster means).
        covariances: ``(n, m, m)`` member covariance of each subgoal's cluster (zeros for a
            single-member cluster).
        counts: ``(n,)`` number of extracted points assigned to each subgoal.
        labels: ``(N,)`` subgoal index of every clustered point, ``-1`` for points in
            clusters dropped by ``min_size``; empty when unknown.
        meta: JSON-serialisable provenance (method, parameters, sweep history).
    """

    means: FloatArray
    covariances: FloatArray
    counts: np.ndarray
    labels: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        means = as_array("means", self.means, ndim=2)
        n, m = means.shape
        if n < 1 or m < 1:
            raise ValueError(f"means: expected shape (n>=1, m>=1), got {means.shape}")
        cov = as_array("covariances", self.covariances, shape=(n, m, m))
        counts = np.asarray(self.counts)
        if counts.shape != (n,):
            raise ValueError(f"counts: expected shape ({n},), got {counts.shape}")
        if not np.issubdtype(counts.dtype, np.number) or np.any(counts < 1) or np.any(
            counts != np.round(counts)
        ):
            raise ValueError(f"counts: expected positive integers, got {counts}")
        labels = np.asarray(self.labels)
        if labels.ndim != 1 or (labels.size and np.any((labels < -1) | (labels >= n))):
            raise ValueError(f"labels: expected a 1-D array of values in [-1, {n - 1}]")
        if not isinstance(self.meta, dict):
            raise ValueError(f"meta: expected a dict, got {type(self.meta).__name__}")
        means.setflags(write=False)
        cov.setflags(write=False)
        object.__setattr__(self, "means", means)
        object.__setattr__(self, "covariances", cov)
        object.__setattr__(self, "counts", counts.astype(np.int64))
        object.__setattr__(self, "labels", labels.astype(np.int64))

    @property
    def n_subgoals(self) -> int:
        """Number of subgoals ``n``."""
        return int(self.means.shape[0])

    @property
    def dim(self) -> int:
        """Dimension ``m`` of the subgoal space."""
        return int(self.means.shape[1])

    @classmethod
    def from_means(cls, means: Any, spread: float = 0.0) -> SubgoalModel:
        """Build a model from known subgoal positions with isotropic spread ``spread``."""
        arr = as_array("means", means, ndim=2)
        n, m = arr.shape
        cov = np.repeat((spread**2 * np.eye(m))[None], n, axis=0)
        return cls(arr, cov, np.ones(n, dtype=np.int64), meta={"method": "given"})

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-serialisable dict of the model."""
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "means": self.means.tolist(),
            "covariances": self.covariances.tolist(),
            "counts": self.counts.tolist(),
            "labels": self.labels.tolist(),
            "meta": self.meta,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "data") -> SubgoalModel:
        """Rebuild a model from :meth:`to_dict` output, validating every field."""
        if not isinstance(data, dict):
            raise ValueError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format") != FORMAT:
            raise ValueError(
                f"{source}: expected format {FORMAT!r}, got {data.get('format')!r}"
            )
        if data.get("version") != FORMAT_VERSION:
            raise ValueError(
                f"{source}: expected version {FORMAT_VERSION}, got {data.get('version')!r}"
            )
        missing = [k for k in ("means", "covariances", "counts") if k not in data]
        if missing:
            raise ValueError(f"{source}: missing field(s) {missing}")
        try:
            return cls(
                means=np.asarray(data["means"], dtype=np.float64),
                covariances=np.asarray(data["covariances"], dtype=np.float64),
                counts=np.asarray(data["counts"]),
                labels=np.asarray(data.get("labels", []), dtype=np.int64),
                meta=data.get("meta", {}),
            )
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from exc

    def save_json(self, path: str | PathLike[str]) -> None:
        """Write the model to ``path`` as JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load_json(cls, path: str | PathLike[str]) -> SubgoalModel:
        """Read a model written by :meth:`save_json`.

        Raises:
            ValueError: if the file is not valid JSON or not a subgoal model.
        """
        text = Path(path).read_text()
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: not valid JSON ({exc})") from exc
        return cls.from_dict(data, source=str(path))
