"""``bsc/UR5SurfaceTracking-RTDE-v0`` and ``bsc/UR5MaterialHandling-RTDE-v0``: the UR5 rigs.

Each factory composes a UR5 RTDE world (:mod:`bsc_gym.backends.ur`) with the task of the
simulation id, in a :class:`~bsc_gym.backends.base.HardwareTaskEnv`. Made with
``gym.make(id, host="192.168.1.10")`` on a rig (RTDE 30004, Net F/T 49152, no rig
channel) or, against ``bsc-gym emulate rtde --port 0`` printing ``listening on
127.0.0.1:PORT``, with ``host="127.0.0.1", rtde_port=PORT, netft_port=PORT,
rig_port=PORT + 1``. The RTDE and Net F/T clients are this package's own (no optional
client is needed; the ``ur`` extra installs nothing and exists for symmetry).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from ..validation import as_config, check_int
from .base import HardwareTaskEnv
from .ros_envs import _no_render
from .ur import DEFAULT_HOST, URRtdeConfig


def _config(config: Any, netft_port: int, **defaults: Any) -> URRtdeConfig:
    if config is None and defaults:
        config = URRtdeConfig(**defaults)
    cfg = as_config(URRtdeConfig, config, "config")
    port = check_int("netft_port", netft_port, low=1, high=65535)
    return replace(cfg, netft=replace(cfg.netft, port=port))


def make_surface_tracking_rtde_env(host: str = DEFAULT_HOST, rtde_port: int = 30004,
                                   netft_port: int = 49152, rig_port: int | None = None,
                                   config: Any = None, task: Any = None,
                                   render_mode: str | None = None) -> HardwareTaskEnv:
    """The L-on-a-surface task on a UR5 over RTDE with an ATI Net F/T sensor (§7.2.3.1).

    ## Description
    The task of ``bsc/UR5SurfaceTracking-v0`` (same observation, action, reward, events
    and metrics; see :func:`~bsc_gym.envs.ur5_surface.ur5_surface_v0.make_surface_tracking_env`)
    on a real or emulated UR5: joint speeds through RTDE input registers to the
    controller's ``ur_speedj.script`` (``speedj(qd, a, t)``, its watchdog armed), state
    from the RTDE output stream at 125 Hz, the wrist force from the Net F/T (tared at each
    reset, tool weight compensated). The ISNA force loop
    (:class:`~bsc_gym.wrappers.HybridForceMotion`) reads ``force_z`` from it.

    ## What the controller must be set up with
    Its IP (``host``); RTDE enabled (port 30004, the default); ``ur_speedj.script``
    (``bsc_gym.backends.rtde.control_script()``) loaded and playing; the Net F/T's IP
    (``config.netft.host``, default the robot's) and its counts per unit; the tool's mass
    on the sensor (``payload_kg``); the workpiece surveyed (``config.survey``) unless a rig
    channel (``rig_port``) reports it and resets the scene.

    ## Arguments
    ``host``, ``rtde_port``, ``netft_port``, ``rig_port`` (``None``: none; a reset then
    only stops the arm: reset with the tool above the L's start, out of contact);
    ``config``: :class:`~bsc_gym.backends.ur.URRtdeConfig` or a mapping of its fields;
    ``task``: :class:`~bsc_gym.envs.ur5_surface.task.SurfaceTaskConfig`; ``render_mode``
    must be ``None``.

    ## Info
    As the simulation id, plus ``overrun_s``, ``overruns`` and ``guarded``.

    ## Version History
    - v0: first version.
    """
    from ..envs.ur5_surface.task import SurfaceTask, SurfaceTaskConfig
    from .ur import UR5SurfaceRtdeWorld

    _no_render(render_mode)
    task_cfg = as_config(SurfaceTaskConfig, task, "task")
    world = UR5SurfaceRtdeWorld(host, rtde_port, rig_port, _config(config, netft_port))
    try:
        return HardwareTaskEnv(world, SurfaceTask(task_cfg))
    except BaseException:
        world.close()
        raise


def make_material_handling_rtde_env(host: str = DEFAULT_HOST, rtde_port: int = 30004,
                                    netft_port: int = 49152, rig_port: int | None = None,
                                    config: Any = None, task: Any = None,
                                    render_mode: str | None = None) -> HardwareTaskEnv:
    """The keyed-cavity block task on a UR5 over RTDE (§7.2.3.2).

    ## Description
    The task of ``bsc/UR5MaterialHandling-v0`` (see
    :func:`~bsc_gym.envs.ur5_surface.material_handling_v0.make_material_handling_env`) on
    a real or emulated UR5 as ``bsc/UR5SurfaceTracking-RTDE-v0``; the gripper closes on
    the controller's standard digital output ``gripper_output`` and reports a held block
    on digital input ``gripper_input``; the block's pose comes from the rig channel
    (``rig_port``, required: a motion-capture system on a rig, the emulator's MuJoCo).

    ## Arguments
    As ``bsc/UR5SurfaceTracking-RTDE-v0``; ``task``:
    :class:`~bsc_gym.envs.ur5_surface.handling_task.HandlingTaskConfig`.

    ## Version History
    - v0: first version.
    """
    from ..envs.ur5_surface.handling import PAD_PAYLOAD_KG
    from ..envs.ur5_surface.handling_task import HandlingTask, HandlingTaskConfig
    from .ur import UR5HandlingRtdeWorld

    _no_render(render_mode)
    task_cfg = as_config(HandlingTaskConfig, task, "task")
    world = UR5HandlingRtdeWorld(host, rtde_port, rig_port,
                                 _config(config, netft_port, payload_kg=PAD_PAYLOAD_KG))
    try:
        return HardwareTaskEnv(world, HandlingTask(task_cfg))
    except BaseException:
        world.close()
        raise
