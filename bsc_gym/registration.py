"""The one table of environment ids: simulation and hardware ids side by side.

Ids follow DESIGN.md: ``bsc/<Task>-v<N>`` for simulation and
``bsc/<Task>-<Backend>-v<N>`` for hardware backends. Entry points are strings, so
registering an id imports nothing heavy; :mod:`bsc_gym` registers the table on import,
which is what makes ``gym.make("bsc_gym:bsc/<Task>-v0")`` work from a bare interpreter.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import gymnasium as gym

NAMESPACE = "bsc"
SIM_ID = re.compile(r"^bsc/(?P<task>[A-Z][A-Za-z0-9]*)-v(?P<version>\d+)$")
HARDWARE_ID = re.compile(
    r"^bsc/(?P<task>[A-Z][A-Za-z0-9]*)-(?P<backend>[A-Z][A-Za-z0-9]*)-v(?P<version>\d+)$"
)
Kind = Literal["sim", "hardware"]


@dataclass(frozen=True)
class EnvEntry:
    """One registered environment id.

    Attributes:
        id: ``bsc/<Task>-v<N>`` (sim) or ``bsc/<Task>-<Backend>-v<N>`` (hardware).
        entry_point: ``"module.path:ClassName"``.
        kind: ``"sim"`` or ``"hardware"``.
        max_episode_steps: passed to gymnasium's ``TimeLimit``; ``None`` for none.
        kwargs: default constructor arguments.
        description: one line for ``bsc-gym list``.
    """

    id: str
    entry_point: str
    kind: Kind = "sim"
    max_episode_steps: int | None = None
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self) -> None:
        pattern = SIM_ID if self.kind == "sim" else HARDWARE_ID
        if self.kind not in ("sim", "hardware"):
            raise ValueError(f"kind: expected 'sim' or 'hardware', got {self.kind!r}")
        if not pattern.match(self.id):
            form = "bsc/<Task>-v<N>" if self.kind == "sim" else "bsc/<Task>-<Backend>-v<N>"
            raise ValueError(f"id: expected the form {form} for a {self.kind} id, got {self.id!r}")
        if ":" not in self.entry_point:
            raise ValueError(
                f"entry_point: expected 'module.path:ClassName', got {self.entry_point!r}"
            )


#: Every id bsc_gym provides. Each task adds its sim id and its hardware ids here.
ENV_TABLE: tuple[EnvEntry, ...] = (
    EnvEntry(
        "bsc/ExcavatorTrenchLoad-v0",
        "bsc_gym.envs.excavator.excavator_v0:ExcavatorTrenchLoadEnv",
        max_episode_steps=12_000,
        description="1/12 hydraulic excavator digs a trench and loads a truck (MuJoCo)",
    ),
    EnvEntry(
        "bsc/QuadrotorAcrobatics-v0",
        "bsc_gym.envs.quadrotor.quadrotor_v0:QuadrotorAcrobaticsEnv",
        max_episode_steps=12_000,
        description="planar quadrotor flies a diamond with a flip and an inverted flip",
    ),
    EnvEntry(
        "bsc/UR5SurfaceTracking-v0",
        "bsc_gym.envs.ur5_surface.ur5_surface_v0:UR5SurfaceTrackingEnv",
        max_episode_steps=7_500,
        description="UR5 with a wrist F/T sensor draws an L on an unknown curved surface",
    ),
    EnvEntry(
        "bsc/UR5MaterialHandling-v0",
        "bsc_gym.envs.ur5_surface.material_handling_v0:UR5MaterialHandlingEnv",
        max_episode_steps=7_500,
        description="UR5 moves a block into a cavity that only takes it turned by 90 deg",
    ),
    EnvEntry(
        "bsc/ABBTrophyInspection-v0",
        "bsc_gym.envs.abb_inspection.abb_inspection_v0:ABBTrophyInspectionEnv",
        max_episode_steps=3_000,
        description="ABB IRB 4600 with a gripper camera inspects an object and grasps it",
    ),
)


def register_envs(table: Iterable[EnvEntry] = ENV_TABLE) -> list[str]:
    """Register the entries of ``table`` with gymnasium; idempotent.

    Returns:
        The ids of the table.

    Raises:
        ValueError: if an id is already registered with a different entry point.
    """
    ids = []
    for entry in table:
        existing = gym.registry.get(entry.id)
        if existing is not None:
            if existing.entry_point != entry.entry_point:
                raise ValueError(
                    f"id: {entry.id!r} is already registered with entry point "
                    f"{existing.entry_point!r}, not {entry.entry_point!r}"
                )
        else:
            gym.register(
                id=entry.id,
                entry_point=entry.entry_point,
                max_episode_steps=entry.max_episode_steps,
                kwargs=dict(entry.kwargs),
            )
        ids.append(entry.id)
    return ids


def kind_of(env_id: str) -> Kind:
    """Classify a ``bsc/`` id as ``"sim"`` or ``"hardware"``.

    Raises:
        ValueError: if the id does not follow either form.
    """
    if SIM_ID.match(env_id):
        return "sim"
    if HARDWARE_ID.match(env_id):
        return "hardware"
    raise ValueError(
        f"env_id: expected bsc/<Task>-v<N> or bsc/<Task>-<Backend>-v<N>, got {env_id!r}"
    )


def registered_ids(kind: Kind | None = None) -> list[str]:
    """Sorted ``bsc/`` ids currently in gymnasium's registry, optionally of one kind."""
    ids = sorted(i for i in gym.registry if i.startswith(NAMESPACE + "/"))
    ids = [i for i in ids if SIM_ID.match(i) or HARDWARE_ID.match(i)]
    return ids if kind is None else [i for i in ids if kind_of(i) == kind]
