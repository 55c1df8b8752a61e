"""What every joint-velocity arm world shares: servos, the robot's own chain, IK placement."""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from ..shared_control.manipulation import ScrewChain
from ..validation import FloatArray
from .core import DofSet, DofSpec, consecutive
from .rendering import RendersOffscreen

#: Standard normals drawn at a time for the per-step sensor noise (:meth:`ArmWorld._gauss`).
NOISE_BLOCK = 768


class ArmWorld(RendersOffscreen):
    """A MuJoCo arm whose first ``n`` actuators take joint velocities (speedJ-like).

    Args:
        model: the compiled scene.
        joints: the arm's joint names, base first.
        limits: ``(low, high)`` per joint [rad] (they normalize ``q``).
        speeds: speed limit per joint [rad/s] (commands are fractions of it).
        chain: the robot's own kinematics to its tool frame {b}.
        seed_q: the posture IK starts from.
        control_hz: control rate.
    """

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str],
                 limits: Sequence[tuple[float, float]], speeds: Sequence[float],
                 chain: ScrewChain, seed_q: Sequence[float], control_hz: float) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.frame_skip = max(1, int(round(1.0 / (control_hz * model.opt.timestep))))
        self.dt = self.frame_skip * model.opt.timestep
        self.dofs = DofSet([DofSpec(n, lo, hi, v)
                            for n, (lo, hi), v in zip(joints, limits, speeds, strict=True)])
        self.chain = chain
        self.n_arm = len(joints)
        self.speeds = np.asarray(speeds, dtype=np.float64)
        self.seed_q = np.asarray(seed_q, dtype=np.float64)
        self._qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
        self._vadr = np.array([model.jnt_dofadr[model.joint(j).id] for j in joints])
        self._qsel = consecutive(self._qadr.tolist())  # ``qpos[_qsel]``: the joints (copy)
        self._vsel = consecutive(self._vadr.tolist())
        self._rng = np.random.default_rng(0)
        self._z: list[float] = []  # standard normals of self._rng drawn ahead (_gauss)
        self._z_at = 0
        self._z_rng: np.random.Generator | None = None

    def _place_arm(self, target: FloatArray) -> None:
        """Reset the data with the tool at pose ``target`` (IK from the seed posture)."""
        q, ok = self.chain.ik(target, self.seed_q, tol_rad=1e-10, tol_m=1e-10)
        if not ok:
            raise RuntimeError(f"IK failed for the start pose {target[:3, 3]}")
        q = (q + math.pi) % (2 * math.pi) - math.pi
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._qadr] = q
        d.act[: self.n_arm] = q  # the servos' set-points

    def _gauss(self, scale: float) -> float:
        """The next ``float(self._rng.normal(0, scale))``: the per-step sensor noise.

        numpy's normal is ``0 + scale * z`` of the rng's standard-normal stream; ``z``
        is drawn :data:`NOISE_BLOCK` at a time and taken in order, so the values are
        those of the per-call draws. A new ``self._rng`` (a reset) starts a new block;
        the noise must be the only per-step draw from it.
        """
        if self._z_rng is not self._rng or self._z_at >= len(self._z):
            self._z_rng = self._rng
            self._z = self._rng.standard_normal(NOISE_BLOCK).tolist()
            self._z_at = 0
        k = self._z_at
        self._z_at = k + 1
        return 0.0 + scale * self._z[k]

    def _drive(self, command: FloatArray) -> None:
        """Servo set-point rates ``speeds * command[:n]`` for one control period."""
        n = self.n_arm
        # the product written straight into MuJoCo's ctrl (no temporary)
        np.multiply(self.speeds, np.asarray(command[:n], dtype=np.float64),
                    out=self.data.ctrl[:n])
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)

    def render(self, width: int, height: int, camera: str = "side",
               depth: bool = False) -> np.ndarray:
        """RGB (or depth) frame of the scene from ``camera``."""
        renderer, _ = self.offscreen(width, height)
        return renderer.render(self.data, camera, depth=depth)
