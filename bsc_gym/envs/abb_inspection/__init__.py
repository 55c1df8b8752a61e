"""ABB IRB 4600 object inspection with a gripper camera (dissertation §7.3).

Numbers: IRB 4600-60/2.05 lengths, joint limits and speed limits from ABB's product
specification (FACTS.md); link masses are our estimates (none are published). The
camera: 60 deg vertical field of view, 4:3, at the palm between the fingers, image axes
on X_b and Y_b (the frame (7.22) assumes); detector noise 0.005 (normalized).
"""

from .abb_inspection_v0 import ABBTrophyInspectionEnv, InspectionConfig, InspectionPlan
from .detection import ObjectSpec, project, segment
from .world_mujoco import OBJECTS, ABBConfig, ABBWorld

__all__ = ["OBJECTS", "ABBConfig", "ABBTrophyInspectionEnv", "ABBWorld", "InspectionConfig",
           "InspectionPlan", "ObjectSpec", "project", "segment"]
