"""Saved SB3 policies loaded by path: what surrogates, copilots and clones share.

A policy file is an ordinary Stable-Baselines3 ``.zip`` (PPO or SAC, told apart by its
stored policy class); loading one needs the ``rl`` extra and says so when it is missing.
"""

from __future__ import annotations

import pathlib
from typing import Any

from . import require_rl


def load_policy(policy: Any) -> Any:
    """An SB3 model from a path (``.zip``) or as given; a clear error without the extra."""
    if not isinstance(policy, (str, pathlib.Path)):
        return policy
    require_rl(f"loading the policy {policy}")
    import zipfile

    from stable_baselines3 import PPO, SAC

    path = pathlib.Path(policy)
    if not path.is_file():
        raise FileNotFoundError(f"policy: {str(path)!r} does not exist")
    with zipfile.ZipFile(path) as z:
        data = z.read("data").decode()
    cls = SAC if '"actor"' in data or "SACPolicy" in data else PPO
    return cls.load(path, device="cpu")
