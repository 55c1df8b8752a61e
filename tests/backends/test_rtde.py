"""The UR5 over RTDE + Net F/T against ``bsc-gym emulate rtde``: protocol, checkers, the
ISNA force loop, the speed limit, and every fault ending with a stop at the robot."""

from __future__ import annotations

import math
import os
import pathlib
import socket
import struct
import subprocess
import sys
import threading
import time
import warnings

import gymnasium as gym
import numpy as np
import pytest

import bsc_gym  # noqa: F401  (registers the ids)
from bsc_gym.backends import rtde
from bsc_gym.backends.guard import GuardConfig, limit_speeds
from bsc_gym.errors import BackendError, ConfigError, EnvStateError

from .conftest import READY_TIMEOUT_S, Emulator

SURFACE, HANDLING = "bsc/UR5SurfaceTracking-RTDE-v0", "bsc/UR5MaterialHandling-RTDE-v0"
TASK = {SURFACE: "surface", HANDLING: "handling"}
UR5_LIMIT = math.pi


class HwEmulator(Emulator):
    """A running ``bsc-gym emulate rtde|egm`` (its ready line names one port)."""

    def __init__(self, proc, port, log):
        super().__init__(proc, f"127.0.0.1:{port}", log)


def start_hw(tmp_path: pathlib.Path, protocol: str, task: str, *flags: str) -> HwEmulator:
    """Start ``bsc-gym emulate PROTOCOL`` on a free port; return once it is ready."""
    log = tmp_path / f"emulator-{protocol}-{time.monotonic_ns()}.jsonl"
    cmd = [sys.executable, "-m", "bsc_gym.cli", "emulate", protocol, "--task", task,
           "--port", "0", "--log", str(log), *flags]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    first: list[str] = []
    reader = threading.Thread(target=lambda: first.append(proc.stdout.readline()), daemon=True)
    reader.start()
    reader.join(READY_TIMEOUT_S)
    if not first or not first[0].startswith("listening on 127.0.0.1:"):
        proc.kill()
        raise AssertionError(f"emulator not ready within {READY_TIMEOUT_S} s: {first!r}")
    return HwEmulator(proc, int(first[0].strip().rsplit(":", 1)[1]), log)


@pytest.fixture
def rig(tmp_path):
    """``rig(env_id, *flags)`` starts an RTDE emulator; all are stopped after the test."""
    started: list[HwEmulator] = []

    def start(env_id: str, *flags: str, scale: float = 1.0) -> HwEmulator:
        emu = start_hw(tmp_path, "rtde", TASK[env_id], "--time-scale", str(scale), *flags)
        started.append(emu)
        return emu

    yield start
    for emu in started:
        emu.stop()


def make(emu, env_id, scale=1.0, **config):
    return gym.make(env_id, host="127.0.0.1", rtde_port=emu.port, netft_port=emu.port,
                    rig_port=emu.port + 1, config={"time_scale": scale, **config})


def is_stop(cmd):
    return cmd["finite"] and cmd["mode"] == 0 and all(v == 0 for v in cmd["qd"])


def assert_safe(emu):
    """Every command the robot received was finite and within the UR5's speed limit."""
    cmds = emu.commands()
    assert cmds, "the robot received no command"
    assert all(c["finite"] and c["within_limits"] for c in cmds), [
        c for c in cmds if not (c["finite"] and c["within_limits"])][:3]
    assert max(max(abs(v) for v in c["qd"]) for c in cmds) <= UR5_LIMIT + 1e-9
    return cmds


# ------------------------------------------------------------------ protocol


def test_recipes_and_packages_round_trip():
    recipe = rtde.Recipe(3, ("timestamp", "actual_q", "runtime_state"),
                         ("DOUBLE", "VECTOR6D", "UINT32"))
    package = recipe.encode([1.5, [0.1 * i for i in range(6)], 2])
    reader = rtde.PackageReader()
    assert reader.feed(package[:5]) == []  # a split package waits for the rest
    (kind, payload), = reader.feed(package[5:])
    assert kind == rtde.DATA_PACKAGE and payload[0] == 3
    out = recipe.decode(payload)
    assert out["timestamp"] == 1.5 and out["runtime_state"] == 2
    assert np.allclose(out["actual_q"], [0.1 * i for i in range(6)])
    assert struct.unpack(">HB", package[:3]) == (len(package), ord("U"))
    assert "speedj(qd, read_input_float_register(6), dt)" in rtde.control_script()
    assert "watchdog_s = 0.3" in rtde.control_script(watchdog_s=0.3)


def test_the_emulator_speaks_rtde_to_a_plain_client(rig):
    emu = rig(SURFACE)
    client = rtde.RtdeClient("127.0.0.1", emu.port, 5.0)
    assert client.controller_version[:2] == (3, 15)
    with pytest.raises(BackendError, match="NOT_FOUND"):
        client.setup_outputs(["timestamp", "no_such_field"], 125.0)
    client.setup_inputs(list(rtde.INPUTS))
    other = rtde.RtdeClient("127.0.0.1", emu.port, 5.0)
    with pytest.raises(BackendError, match="IN_USE"):
        other.setup_inputs([rtde.COUNTER_REGISTER])
    out = client.setup_outputs(list(rtde.OUTPUTS), 125.0)
    client.start()
    client.sock.settimeout(2.0)
    reader = rtde.PackageReader()
    got = client.take_pending()
    while not any(k == rtde.DATA_PACKAGE for k, _ in got):
        got += reader.feed(client.sock.recv(4096))
    state = out.decode(next(p for k, p in got if k == rtde.DATA_PACKAGE))
    assert state["runtime_state"] == rtde.RUNTIME_PLAYING and len(state["actual_q"]) == 6
    for c in (client, other):
        c.sock.close()


def test_the_emulator_listens_on_loopback_only(rig):
    emu = rig(SURFACE)
    ip = socket.gethostbyname(socket.gethostname())
    if ip.startswith("127."):
        pytest.skip("no non-loopback address to try")
    for port in (emu.port, emu.port + 1):
        with socket.socket() as s, pytest.raises(OSError):
            s.settimeout(1.0)
            s.connect((ip, port))


# ------------------------------------------------------------------ the ids


@pytest.mark.parametrize("env_id", [SURFACE, HANDLING])
def test_gymnasium_and_sb3_checkers_pass(rig, env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    # lock-step: the emulator's clock moves only with the commands, so the same seed and
    # action give the same next state (as in the simulation) however loaded the machine
    emu = rig(env_id, "--lock-step")
    env = make(emu, env_id)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            # the close check makes a second env from the spec while this one is open:
            # the controller refuses a second client on the input registers (below)
            check_env(env.unwrapped, skip_render_check=True, skip_close_check=True)
            sb3_check_env(env, warn=True)
        with pytest.raises(BackendError, match="IN_USE"):
            env.spec.make()
    finally:
        env.close()
        env.close()  # a second close is allowed
    cmds = assert_safe(emu)
    emu.wait_for(lambda ev: is_stop([e for e in ev if e["event"] == "command"][-1]),
                 what="a stop after close")
    assert is_stop(cmds[-1]) or is_stop(emu.commands()[-1])


@pytest.mark.slow
def test_a_skilled_isna_run_holds_10_n_against_the_emulator(rig):
    """docs/hardware.md's figure: within 10 +- 1 N 91.5 % of the time after the first touch
    (sim id, same operator and seed: 91.4 %)."""
    from bsc_gym.human_models.recording import run_operator
    from bsc_gym.human_models.surface_operator import make_surface_operator
    from bsc_gym.wrappers import HybridForceMotion

    def skilled_run(env):
        try:
            op = make_surface_operator("skilled", interface="isna", dt=env.unwrapped.dt)
            run_operator(env, op, cycles=1, seed=10_700)
            return env.unwrapped.task.metrics()
        finally:
            env.close()

    sim = skilled_run(HybridForceMotion(gym.make("bsc/UR5SurfaceTracking-v0")))
    emu = rig(SURFACE)
    m = skilled_run(HybridForceMotion(make(emu, SURFACE)))
    print(f"within 10 +- 1 N: RTDE id {100 * m['within_band_fraction']:.1f} %, sim id "
          f"{100 * sim['within_band_fraction']:.1f} %; force RMS error {m['force_rms_error_n']:.3f}"
          f" N vs {sim['force_rms_error_n']:.3f} N")  # pytest -s shows the docs' figure
    assert m["completion_time_s"] is not None, m
    assert m["within_band_fraction"] >= 0.8, m
    assert abs(m["within_band_fraction"] - sim["within_band_fraction"]) <= 0.05, (m, sim)
    assert m["force_rms_error_n"] <= 1.2, m
    assert m["lost_contacts"] == 0, m
    assert_safe(emu)


def test_the_speed_limit_holds_whatever_the_scale(rig):
    # a config asking for 360 deg/s at full command: the guard keeps 180 deg/s
    g = limit_speeds(GuardConfig(low=(-1.0,) * 6, high=(1.0,) * 6), [2 * math.pi] * 6,
                     [UR5_LIMIT] * 6)
    assert g.high == (0.5,) * 6 and g.low == (-0.5,) * 6
    emu = rig(SURFACE)
    env = make(emu, SURFACE, speed_scale_rad_s=2 * math.pi)
    try:
        env.reset(seed=1)
        world = env.unwrapped.world
        assert world.guard.high.max() == pytest.approx(0.5)
        for _ in range(15):
            env.step(np.array([0, 0, 0, 0, 0, 1.0], np.float32))
    finally:
        env.close()
    cmds = assert_safe(emu)
    assert max(abs(c["qd"][5]) for c in cmds) == pytest.approx(UR5_LIMIT)
    with pytest.raises(ConfigError, match="survey"):
        gym.make(SURFACE, host="127.0.0.1", rtde_port=emu.port, netft_port=emu.port)


def test_the_gripper_closes_on_the_digital_output(rig):
    emu = rig(HANDLING)
    env = make(emu, HANDLING)
    try:
        env.reset(seed=0)
        a = np.zeros(7, np.float32)
        a[6] = 1.0
        env.step(a)
        world = env.unwrapped.world
        assert world._dout == 1
        a[6] = -1.0
        env.step(a)
        assert world._dout == 0
    finally:
        env.close()


# ------------------------------------------------------------------ faults


def drive(env, seconds, action=None):
    """Step with a small motion until ``seconds`` of robot time or an error."""
    a = np.zeros(env.action_space.shape, np.float32) if action is None else action
    env.reset(seed=2)
    t0 = time.monotonic()
    info = {"t": 0.0}
    while info["t"] < seconds:
        _, _, _, _, info = env.step(a)
        assert time.monotonic() - t0 < 10 * seconds + 5
    return info


MOVE = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.1], np.float32)


@pytest.mark.parametrize("flag, match", [
    ("--nan-after-s", "not finite"),
    ("--freeze-after-s", "frozen"),
])
def test_a_bad_state_stream_raises_and_the_robot_gets_a_stop(rig, flag, match):
    emu = rig(SURFACE, flag, "0.3")
    env = make(emu, SURFACE)
    t0 = None
    try:
        with pytest.raises(BackendError, match=match):
            t0 = time.monotonic()
            drive(env, 5.0, MOVE)
        assert time.monotonic() - t0 < 0.3 + 2.0
        with pytest.raises(EnvStateError):
            env.step(MOVE)
    finally:
        env.close()
    emu.wait_for(lambda ev: any(e["event"] == "command" and is_stop(e) and e["t"] >= 0.3
                                for e in ev), what="a stop after the fault")
    assert is_stop(assert_safe(emu)[-1])


def test_a_disconnect_raises_within_a_second_and_the_watchdog_stops_the_arm(rig):
    emu = rig(SURFACE, "--disconnect-after-s", "0.3")
    env = make(emu, SURFACE)
    try:
        t0 = time.monotonic()
        with pytest.raises(BackendError):
            drive(env, 5.0, MOVE)
        assert time.monotonic() - t0 < 0.3 + 1.5
    finally:
        env.close()
    emu.wait_for(lambda ev: any(e["event"] == "watchdog" for e in ev), timeout_s=5.0,
                 what="the watchdog")
    assert_safe(emu)


def test_a_killed_controller_raises_within_a_second(rig):
    emu = rig(SURFACE)
    env = make(emu, SURFACE)
    try:
        env.reset(seed=0)
        env.step(MOVE)
        emu.kill()
        t0 = time.monotonic()
        with pytest.raises(BackendError):
            for _ in range(200):
                env.step(MOVE)
        assert time.monotonic() - t0 < 1.5
    finally:
        env.close()


def test_drops_and_latency_are_survived_and_reported(rig):
    emu = rig(SURFACE, "--drop-rate", "0.2", "--latency-s", "0.004")
    env = make(emu, SURFACE)
    try:
        info = drive(env, 0.5, MOVE)
        assert info["overruns"] >= 1
    finally:
        env.close()
    emu.wait_for(lambda ev: is_stop([e for e in ev if e["event"] == "command"][-1]),
                 what="the stop of close()")
    assert_safe(emu)


def test_a_nan_action_never_reaches_the_robot_a_stop_does(rig):
    emu = rig(SURFACE)
    env = make(emu, SURFACE)
    try:
        env.reset(seed=0)
        env.step(MOVE)
        with pytest.raises(ValueError):
            env.step(np.full(6, np.nan, np.float32))
        emu.wait_for(lambda ev: is_stop([e for e in ev if e["event"] == "command"][-1]),
                     what="a stop after the refused action")
    finally:
        env.close()
    assert_safe(emu)


def test_no_command_for_watchdog_s_and_the_script_stops_the_arm(rig):
    emu = rig(SURFACE)
    env = make(emu, SURFACE)
    try:
        env.reset(seed=0)
        for _ in range(10):
            env.step(MOVE)
        time.sleep(0.8)  # the program pauses: no heartbeat
        emu.wait_for(lambda ev: any(e["event"] == "watchdog" for e in ev), timeout_s=3.0,
                     what="the watchdog")
        # the stopped arm's state reaches the client with the robot side's next packets
        # (later on a loaded machine): the arm must be seen at rest within 2 s
        deadline = time.monotonic() + 2.0
        qd = env.unwrapped.world.peek()[2]
        while not np.allclose(qd, 0.0, atol=1e-3) and time.monotonic() < deadline:
            time.sleep(0.02)
            qd = env.unwrapped.world.peek()[2]
        assert np.allclose(qd, 0.0, atol=1e-3), qd
    finally:
        env.close()
    assert_safe(emu)


# ------------------------------------------------------------------ command line, extras


@pytest.mark.parametrize("protocol", ["rtde", "egm"])
def test_emulate_help_bad_values_and_a_busy_port(protocol, capsys):
    from bsc_gym.cli import main

    def status(argv):
        try:
            return main(argv)
        except SystemExit as exc:  # argparse's usage errors
            return exc.code

    assert status(["emulate", protocol, "--help"]) == 0
    out = capsys.readouterr().out
    for flag in ("--task", "--time-scale", "--watchdog-s", "--drop-rate", "--latency-s",
                 "--nan-after-s", "--disconnect-after-s", "--freeze-after-s", "--log"):
        assert flag in out
    assert status(["emulate", protocol, "--drop-rate", "1.5"]) == 2
    assert "drop_rate" in capsys.readouterr().err
    assert status(["emulate", protocol, "--task", "crane"]) == 2
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        proc = subprocess.run([sys.executable, "-m", "bsc_gym.cli", "emulate", protocol,
                               "--port", str(busy.getsockname()[1])], capture_output=True,
                              text=True, timeout=60)
    assert proc.returncode == 1 and "cannot listen" in proc.stderr
    assert proc.stdout == ""  # never claims to be listening


def test_without_protobuf_the_egm_id_names_its_extra():
    code = ("import sys; sys.modules['google.protobuf'] = None\n"
            "import gymnasium as gym, bsc_gym\n"
            "from bsc_gym.errors import MissingExtraError\n"
            "try:\n"
            "    gym.make('bsc/ABBTrophyInspection-EGM-v0', rig_port=1)\n"
            "except MissingExtraError as exc:\n"
            "    print(exc)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60).stdout
    assert 'pip install "bsc_gym[abb]"' in out and "google.protobuf" in out
