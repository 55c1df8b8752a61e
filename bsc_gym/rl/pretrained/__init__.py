"""Small policies shipped with the package (see ``MANIFEST.json`` for how each was made).

Each ``<task>_<role>.zip`` is a Stable-Baselines3 model; :func:`expert_path` and
:func:`copilot_path` find them, and loading them needs the ``rl`` extra
(:func:`~bsc_gym.rl.surrogate.load_policy` says so when it is missing).
"""

from __future__ import annotations

import json
import pathlib
from typing import Any

from ...errors import ConfigError

HERE = pathlib.Path(__file__).parent


def manifest() -> dict[str, Any]:
    """``MANIFEST.json``: per file, the command that reproduces it, its score, its size."""
    path = HERE / "MANIFEST.json"
    return json.loads(path.read_text()) if path.exists() else {}


def _path(name: str) -> pathlib.Path:
    path = HERE / f"{name}.zip"
    if not path.is_file():
        shipped = sorted(p.stem for p in HERE.glob("*.zip"))
        raise ConfigError(f"pretrained: no policy {name!r} is shipped; shipped: {shipped}")
    return path


def expert_path(task: str) -> pathlib.Path:
    """The shipped expert policy of ``task`` (the surrogates' default policy)."""
    return _path(f"{task}_expert")


def copilot_path(task: str, kind: str) -> pathlib.Path:
    """The shipped copilot ``kind`` (``"residual"`` or ``"reddy"``) of ``task``."""
    return _path(f"{task}_copilot_{kind}")
