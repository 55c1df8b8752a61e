"""Hardware backends: worlds over wire protocols, behind a command guard (DESIGN.md).

- :mod:`.guard`: :class:`CommandGuard` (finite, clipped, rate/acceleration limited,
  box-bounded commands);
- :mod:`.pacing`: :class:`Pacer` (the control period by the wall clock, overruns);
- :mod:`.base`: :class:`HardwareWorld` (stop on close, error, exit and signal; timeouts;
  no silent reconnect; the robot-side watchdog contract) and :class:`HardwareTaskEnv`;
- :mod:`.ros`: the excavator and quadrotor rigs over rosbridge (extra ``ros``);
- :mod:`.ros_envs`: the ``bsc/<Task>-ROS-v0`` env factories;
- :mod:`.rtde`, :mod:`.netft`, :mod:`.ur`, :mod:`.ur_envs`: the UR5 over RTDE with an ATI
  Net F/T (``bsc/UR5*-RTDE-v0``; extra ``ur``, no dependency);
- :mod:`.egm`, :mod:`.abb`, :mod:`.camera`, :mod:`.abb_envs`: the IRB 4600 over EGM with
  its gripper camera (``bsc/ABBTrophyInspection-EGM-v0``; extra ``abb``);
- :mod:`.rig`: the rig channel (reset, gripper, scene, camera frames; JSON lines);
- :mod:`.emulators`: the robot side of each protocol, backed by the MuJoCo worlds.

Nothing here imports an optional dependency until a backend connects.
"""

from .base import HardwareTaskEnv, HardwareWorld, LinkConfig
from .guard import CommandGuard, GuardConfig
from .pacing import Pacer

__all__ = ["CommandGuard", "GuardConfig", "HardwareTaskEnv", "HardwareWorld", "LinkConfig",
           "Pacer"]
