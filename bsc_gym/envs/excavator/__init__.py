"""Excavator trench-and-load task (dissertation ch. 6): world, soil, task, env.

Where the model's numbers come from. The dissertation's rig is a 1/12-scale hydraulic
excavator; we scale a 20-22 t machine of the Cat 320 class (docs/method.md §7) by lambda = 1/12:
lengths x lambda, masses and forces x lambda³, torques x lambda⁴, rates x lambda^-1/2.

| item | full size | model | where |
|---|---|---|---|
| boom / stick / bucket tip radius | 5.70 / 2.90 / 1.47 m | 0.475 / 0.242 / 0.122 m | MJCF |
| boom foot above ground, ahead of the swing axis | ~2.0 m, ~0.3 m | 0.170 m, 0.025 m | MJCF |
| bucket width, heaped capacity | 1.14 m, 1.0 m³ | 0.095 m, 0.6 L | SoilConfig |
| boom / stick / bucket mass (estimates) | ~1.7 / 0.86 / 0.78 t | 1.0 / 0.5 / 0.45 kg | MJCF |
| upper structure incl. counterweight (estimate) | ~10 t | 5.8 kg | MJCF |
| rates swing/boom/stick/bucket | Froude: 4.1/1.4/2.1/2.9 rad/s | 1.0/0.5/0.7/1.0 | hydraulics |
| torque limits (lambda⁴ estimates) | - | 3.6 / 22 / 20 / 10 N m | hydraulics |

The model's rates are the Froude-scaled ones slowed 2.5-4x, as a hobby-scale hydraulic
rig is (docs/method.md §7).
| trench container (x, y, depth) | 4.8 x 3.6 x 1.8 m | 0.40 x 0.30 x 0.15 m | MJCF |
| truck container interior, wall height | 3.4 x 3.4 m, 1.4 m | 0.28 x 0.28 m, 0.12 m | MJCF |

Joint ranges [rad]: swing -0.8..2.4 (the truck sits at +pi/2), boom -0.6..1.2 from the
horizontal, stick -2.6..-0.6 relative to the boom, bucket -2.6..1.3 relative to the
stick: enough to dig the container to its floor and to dump over the truck. Masses and
inertias of the links follow from their geoms (boxes and capsules of the given mass).
No public 1/12 model publishes its masses: they are estimates, chosen so that the
boom's gravity torque (about 9 N m empty, 15 N m with a full bucket, docs/method.md §7) sits
well inside its 22 N m limit while a full, deep cut in cohesive soil does not.
"""

from ..lazy import lazy_attributes

_LAZY = {"make_trench_load_env": ".excavator_v0", "AxisConfig": ".hydraulics",
         "compile_kernels": ".kernels",
         "SoilConfig": ".soil", "SUBGOALS": ".task", "Plan": ".task", "TaskConfig": ".task",
         "TrenchLoadTask": ".task", "ExcavatorConfig": ".world_mujoco",
         "ExcavatorWorld": ".world_mujoco"}


__getattr__ = lazy_attributes(__name__, _LAZY)
__all__ = sorted(_LAZY)
