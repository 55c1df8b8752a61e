"""HardwareWorld's rules over a fake transport: stops, timeouts, no reconnect, hooks."""

import os
import pathlib
import pickle
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from bsc_gym.backends import base
from bsc_gym.backends.base import HardwareTaskEnv, LinkConfig
from bsc_gym.envs.quadrotor.task import DiamondTask
from bsc_gym.errors import BackendError, ConfigError, EnvStateError, SafetyStop

from .fake_world import DT, FakeLinkWorld

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def world():
    w = FakeLinkWorld()
    yield w
    w.close()


def is_stop(c):
    return np.array_equal(c, np.zeros(3))


def test_steps_hold_the_period_and_return_fresh_states(world):
    s0 = world.reset(seed=0)
    assert s0.t == 0.0
    t0 = time.monotonic()
    ts = [world.apply(np.array([0.2, 0.0, 0.0])).t for _ in range(20)]
    elapsed = time.monotonic() - t0
    assert all(b > a for a, b in zip(ts, ts[1:], strict=False))  # every state is newer
    assert elapsed >= 19 * DT * 0.9  # paced: not faster than the period
    info = world.step_info()
    assert set(info) == {"overrun_s", "overruns", "guarded"}


def test_close_sends_the_stop_and_is_final(world):
    world.reset()
    world.apply(np.array([0.5, 0.5, 0.0]))
    world.close()
    assert is_stop(world.wire[-1])
    n = len(world.wire)
    world.close()  # idempotent, nothing more on the wire
    assert len(world.wire) == n
    with pytest.raises(EnvStateError, match="close"):
        world.apply(np.zeros(3))
    with pytest.raises(EnvStateError, match="close"):
        world.reset()


def test_non_finite_command_stops_then_raises_and_needs_a_reset(world):
    world.reset()
    world.apply(np.array([0.5, 0.0, 0.0]))
    with pytest.raises(SafetyStop, match="non-finite"):
        world.apply(np.array([np.nan, 0.0, 0.0]))
    assert is_stop(world.wire[-1])
    assert not any(np.isnan(c).any() for c in world.wire)
    with pytest.raises(EnvStateError, match="reset"):
        world.apply(np.zeros(3))
    world.reset()
    world.apply(np.zeros(3))


def test_an_exception_inside_apply_sends_the_stop(world, monkeypatch):
    world.reset()
    world.apply(np.array([0.5, 0.0, 0.0]))

    def broken(*a, **k):
        raise RuntimeError("parser bug")

    monkeypatch.setattr(world, "_make_state", broken)
    with pytest.raises(RuntimeError, match="parser bug"):
        world.apply(np.array([0.5, 0.0, 0.0]))
    assert is_stop(world.wire[-1])


def test_a_lost_link_raises_within_a_second_and_never_reconnects(world):
    world.reset()
    world.apply(np.zeros(3))
    threading.Timer(0.05, world.kill).start()
    t0 = time.monotonic()
    with pytest.raises(BackendError, match="lost the connection"):
        for _ in range(1000):
            world.apply(np.array([0.1, 0.0, 0.0]))
    assert time.monotonic() - t0 < 0.05 + 1.0
    with pytest.raises(BackendError, match="no silent reconnect"):
        world.reset()
    with pytest.raises(BackendError, match="no silent reconnect"):
        world.apply(np.zeros(3))


def test_a_silent_robot_raises_after_the_read_timeout(world):
    world.reset()
    world.mode = "silent"
    t0 = time.monotonic()
    with pytest.raises(BackendError, match="no state from the robot"):
        world.apply(np.array([0.3, 0.0, 0.0]))
    assert time.monotonic() - t0 < world.link.read_timeout_s + 0.5
    assert is_stop(world.wire[-1])


def test_a_frozen_stream_is_detected_and_stopped(world):
    world.reset()
    world.apply(np.zeros(3))
    world.mode = "frozen"
    with pytest.raises(BackendError, match="frozen"):
        for _ in range(5):
            world.apply(np.array([0.3, 0.0, 0.0]))
    assert is_stop(world.wire[-1])


def test_watchdog_and_timeouts_are_validated():
    with pytest.raises(ConfigError, match="two control periods"):
        FakeLinkWorld(watchdog_s=DT)
    with pytest.raises(ValueError, match="read_timeout_s"):
        LinkConfig(read_timeout_s=2.0)
    with pytest.raises(ValueError, match="time_scale"):
        LinkConfig(time_scale=0.0)


def test_cannot_be_pickled(world):
    with pytest.raises(TypeError, match="cannot be pickled"):
        pickle.dumps(world)


def test_signal_handlers_installed_while_open_and_restored():
    before = {s: signal.getsignal(s) for s in base.SIGNALS}
    w1, w2 = FakeLinkWorld(), FakeLinkWorld()
    assert all(signal.getsignal(s) is base._on_signal for s in base.SIGNALS)
    w1.close()
    assert all(signal.getsignal(s) is base._on_signal for s in base.SIGNALS)  # w2 still open
    w2.close()
    assert {s: signal.getsignal(s) for s in base.SIGNALS} == before


@pytest.fixture
def sigint_default():
    """SIGINT as Python sets it up by default (raise KeyboardInterrupt), whatever this
    process inherited: a shell runs background jobs with SIGINT ignored, and Python then
    keeps it ignored."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_sigint_stops_the_robot_then_raises_keyboard_interrupt(sigint_default):
    world = FakeLinkWorld()  # hooks SIGINT over the default handler
    try:
        world.reset()
        world.apply(np.array([0.5, 0.0, 0.0]))
        threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
        with pytest.raises(KeyboardInterrupt):
            for _ in range(1000):
                world.apply(np.array([0.5, 0.0, 0.0]))
        assert is_stop(world.wire[-1])
    finally:
        world.close()


def test_an_ignored_sigint_stops_the_robot_and_stays_ignored():
    """Passed on to the previous handler: one that ignores SIGINT still ignores it."""
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    world = FakeLinkWorld()
    try:
        world.reset()
        world.apply(np.array([0.5, 0.0, 0.0]))
        os.kill(os.getpid(), signal.SIGINT)  # handled before the next bytecode runs on
        with pytest.raises(EnvStateError, match="stopped \\(signal SIGINT\\)"):
            world.apply(np.array([0.5, 0.0, 0.0]))
        assert is_stop(world.wire[-1])
    finally:
        world.close()
        signal.signal(signal.SIGINT, before)


def test_task_env_stops_on_any_exception_in_step_and_reports_timing():
    env = HardwareTaskEnv(FakeLinkWorld(), DiamondTask())
    try:
        obs, info = env.reset(seed=1)
        assert info["overruns"] == 0
        obs, r, term, trunc, info = env.step(np.array([0.2, 0.0, 0.0], dtype=np.float32))
        assert {"overrun_s", "overruns", "guarded"} <= set(info)
        with pytest.raises(ConfigError, match="finite"):  # refused before the world
            env.step(np.array([np.nan, 0.0, 0.0], dtype=np.float32))
        wire = env.unwrapped.world.wire
        assert is_stop(wire[-1]) and not any(np.isnan(c).any() for c in wire)
    finally:
        env.close()


SCRIPT = textwrap.dedent("""
    import os, signal, sys, time
    import numpy as np
    sys.path.insert(0, {root!r})
    from tests.backends.fake_world import FakeLinkWorld
    w = FakeLinkWorld()
    w.reset()
    for _ in range(5):
        w.apply(np.array([0.7, 0.0, 0.0]))
    print("stepping", flush=True)
    if {mode!r} == "exit":
        sys.exit(0)  # no close(): atexit must stop the robot
    while True:
        w.apply(np.array([0.7, 0.0, 0.0]))
""")


@pytest.mark.parametrize("mode", ["exit", "sigterm"])
def test_interpreter_exit_and_sigterm_stop_the_robot(mode, tmp_path):
    wire = tmp_path / "wire.jsonl"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT.format(root=str(ROOT), mode=mode)],
                            stdout=subprocess.PIPE, text=True,
                            env={**os.environ, "BSC_FAKE_WIRE": str(wire)})
    assert proc.stdout.readline().strip() == "stepping"
    if mode == "sigterm":
        time.sleep(0.1)
        proc.send_signal(signal.SIGTERM)
    code = proc.wait(10)
    assert code == (0 if mode == "exit" else -signal.SIGTERM)  # SIGTERM still terminates
    lines = wire.read_text().splitlines()
    assert lines[-1] == "[0.0, 0.0, 0.0]" and "[0.7, 0.0, 0.0]" in lines
