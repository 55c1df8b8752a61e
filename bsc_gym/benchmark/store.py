"""Result store: one parquet file per finished run, written atomically, never rewritten.

An interrupted benchmark loses at most the runs in flight; a rerun skips every run whose
file exists, so nothing is redone, dropped or duplicated.
"""

from __future__ import annotations

import os
import pathlib
import uuid

import pandas as pd


class ResultStore:
    """A folder of per-run parquet files (a parquet dataset pandas reads in one call).

    Args:
        root: output folder; runs go to ``root/runs/<run_id>.parquet``.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = pathlib.Path(root)
        self.runs = self.root / "runs"
        self.runs.mkdir(parents=True, exist_ok=True)

    def done(self) -> set[str]:
        """Ids of the finished runs."""
        return {p.stem for p in self.runs.glob("*.parquet")}

    def __contains__(self, run_id: str) -> bool:
        return (self.runs / f"{run_id}.parquet").exists()

    def write(self, run_id: str, rows: pd.DataFrame) -> bool:
        """Store a finished run; ``False`` (and nothing written) if it is already there."""
        final = self.runs / f"{run_id}.parquet"
        if final.exists():
            return False
        tmp = self.runs / f".{run_id}.{uuid.uuid4().hex}.tmp"
        rows.to_parquet(tmp, index=False)
        os.replace(tmp, final)  # atomic on POSIX: readers see all of it or nothing
        return True

    def load(self) -> pd.DataFrame:
        """All finished runs' rows (empty frame if none)."""
        files = sorted(self.runs.glob("*.parquet"))
        if not files:
            return pd.DataFrame()
        return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
