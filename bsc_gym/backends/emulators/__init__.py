"""Emulators of the robot side of each backend's protocol, backed by the MuJoCo worlds.

They bind 127.0.0.1 only, run the world in (scaled) real time, implement the robot-side
watchdog, log every command they receive and inject faults on request. Start one with
``bsc-gym emulate <protocol> --task <task>``: :mod:`.rosbridge` (``emulate ros``),
:mod:`.rtde` (``emulate rtde``: a UR controller and an ATI Net F/T), :mod:`.egm`
(``emulate egm``: an ABB controller and the gripper camera); :mod:`.common` is the
real-time skeleton they share.
"""
