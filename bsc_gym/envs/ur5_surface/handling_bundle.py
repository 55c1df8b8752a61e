"""The UR5 material-handling task's bundle (see :mod:`bsc_gym.envs.bundle`).

No synthetic operator or experiment drives it yet (a scripted pick-and-place is its test).
"""

from __future__ import annotations

from ..bundle import EnvEntry, TaskBundle

BUNDLE = TaskBundle(
    name="ur5_handling",
    entries=(
        EnvEntry("bsc/UR5MaterialHandling-v0",
                 "bsc_gym.envs.ur5_surface.material_handling_v0:make_material_handling_env",
                 max_episode_steps=7_500,
                 description="UR5 moves a block into a cavity that only takes it turned by "
                             "90 deg"),
        EnvEntry("bsc/UR5MaterialHandling-RTDE-v0",
                 "bsc_gym.backends.ur_envs:make_material_handling_rtde_env", kind="hardware",
                 max_episode_steps=7_500,
                 description="the material-handling task on a UR5 over RTDE"),
    ),
    task_config="bsc_gym.envs.ur5_surface.handling_task:HandlingTaskConfig",
)
