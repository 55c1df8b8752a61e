"""Task environments (DESIGN.md: World/Task split).

Each task registers its ids in :mod:`bsc_gym.registration`. Importing this package picks
MuJoCo's EGL backend on a machine without a display (unless ``MUJOCO_GL`` is set):
MuJoCo reads the variable once, when it first loads its GL layer.
"""

import os

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") and os.name == "posix":
    os.environ["MUJOCO_GL"] = "egl"
