"""UR5 surface tracking and material handling (dissertation §7.2).

Numbers: UR5 CB-series lengths of the Modern Robotics text (SPEC §5); link masses from
Universal Robots' published dynamics (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg); joint
speed limit 180 deg/s, torque limits 150 / 28 N m (UR5 data sheet); speedJ at 125 Hz.
Force sensing: a wrist F/T sensor (ATI Axia80-class, 0.05 N noise per axis), the weight
of the 0.47 kg it carries removed. The marker's spring-loaded tip (2,000 N/m) is our
choice: a compliant tip is what lets a velocity-controlled arm regulate contact force.
Surface: a cylinder patch, radius 0.2-0.4 m, heading +-0.25 rad, drawn per episode.
"""

from .handling import HandlingConfig, UR5HandlingWorld
from .material_handling_v0 import HandlingTaskConfig, UR5MaterialHandlingEnv
from .surface import CylinderPatch, SurfaceConfig
from .task import SurfacePlan, SurfaceTaskConfig
from .ur5_surface_v0 import UR5SurfaceTrackingEnv
from .world_mujoco import UR5Config, UR5SurfaceWorld

__all__ = ["CylinderPatch", "HandlingConfig", "HandlingTaskConfig", "SurfaceConfig",
           "SurfacePlan", "SurfaceTaskConfig", "UR5Config", "UR5HandlingWorld",
           "UR5MaterialHandlingEnv", "UR5SurfaceTrackingEnv", "UR5SurfaceWorld"]
