"""What keeps the excavator's cold start free of numba (issue #18, aim 4), checked exactly.

The CPU figure itself is measured by ``benchmarks/cold_start.py`` (a ratio to Hopper-v5
in one run), not here. These tests check what it rests on: a fresh process that makes
the env and moves the bucket in the air imports no numba, and every shortcut that
skips a kernel returns what the kernel would, bit for bit.
"""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from bsc_gym.envs.excavator import soil as soil_module
from bsc_gym.envs.excavator.hydraulics import DEFAULT_AXES, Hydraulics, valve
from bsc_gym.envs.excavator.soil import TILE, GridSpec, SoilConfig, SoilGrid

#: A fresh process: make the env ``{env_id}``, reset it, 30 seeded random steps (the
#: bucket starts in the air); the checks of each test follow.
_IN_THE_AIR = """
import sys, warnings
warnings.simplefilter("ignore")
import gymnasium as gym
import numpy as np
import bsc_gym
env = gym.make("{env_id}")
env.reset(seed=0)
rng = np.random.default_rng(0)
for _ in range(30):
    env.step(rng.uniform(-1, 1, env.action_space.shape))
"""

AIR_STEPS = _IN_THE_AIR + """
soil = env.unwrapped.world.soil
assert soil.version == 0, soil.version  # the bucket stayed above the soil
print(sorted(m for m in ("numba", "scipy", "bsc_gym.envs.excavator.soil_kernels",
                         "bsc_gym.envs.excavator.soil_kernels_v1") if m in sys.modules))
"""


@pytest.mark.parametrize("env_id", ["bsc/ExcavatorTrenchLoad-v0", "bsc/ExcavatorTrenchLoad-v1"])
def test_make_and_steps_in_the_air_import_neither_numba_nor_scipy(env_id):
    """v1 too (issue #32): its circuit runs its kernels' plain source, its soil kernels'
    module is imported when the soil is first touched."""
    out = subprocess.run([sys.executable, "-c", AIR_STEPS.format(env_id=env_id)],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    assert out.strip() == "[]", out


def _vectorised_actuate(u, rate, h):
    """The numpy description of :meth:`Hydraulics.actuate` (valve, spool lag, servo)."""
    u = np.minimum(np.maximum(u, -1.0), 1.0)
    rate = rate + h.alpha * (h.max_rate * valve(u, h.deadband) - rate)
    f = h.kv * rate
    return rate, f, np.stack([-h.torque - f, h.torque - f], axis=1)


def test_hydraulics_match_the_vectorised_form_bit_for_bit():
    h = Hydraulics(DEFAULT_AXES, 0.05)
    rng = np.random.default_rng(1)
    special = np.array([0.0, 1.0, -1.0, 0.08, -0.08, 1.5, -3.0, 0.0800000001])
    ctrl = np.zeros(12)
    forcerange = np.zeros((12, 2))
    for k in range(2000):
        u = rng.uniform(-1.3, 1.3, 4)
        if k % 3 == 0:
            u[rng.integers(0, 4)] = rng.choice(special)
        rate0 = h.rate
        assert h.actuate(u, ctrl, 2, 7, forcerange)
        rate, f, limits = _vectorised_actuate(u, rate0, h)
        assert h.rate.tobytes() == rate.tobytes(), k
        assert ctrl[2:6].tobytes() == rate.tobytes()
        assert ctrl[7:11].tobytes() == f.tobytes()
        assert forcerange[2:6].tobytes() == limits.tobytes()

        act = rng.normal(0.0, 0.1, 4)
        q, qd = rng.normal(0.0, 0.1, 4), rng.normal(0.0, 0.5, 4)
        force = rng.uniform(-25.0, 25.0, 12)
        want_act = np.minimum(np.maximum(act, q - h.windup), q + h.windup)
        tau = force[2:6] + force[7:11]
        r = np.abs(h.rate)
        want_stall = (r > 0.1 * h.max_rate) & (np.abs(qd) < 0.2 * r) & (
            np.abs(tau) >= 0.95 * h.torque)
        stalled = np.zeros(4, dtype=bool)
        h.after_step(act, q, qd, force, 2, 7, stalled)
        assert act.tobytes() == want_act.tobytes(), k
        np.testing.assert_array_equal(stalled, want_stall)

    before = ctrl.copy()
    assert not h.actuate(np.array([0.1, np.nan, 0.0, 0.0]), ctrl, 2, 7, forcerange)
    np.testing.assert_array_equal(ctrl, before)
    h.reset()
    assert h.command(np.array([1.0, -1.0, 0.5, 0.0])).tobytes() == _vectorised_actuate(
        np.array([1.0, -1.0, 0.5, 0.0]), np.zeros(4), h)[0].tobytes()


def _wavy_grid(seed: int) -> SoilGrid:
    """Soil in waves gentler than the repose slope (it settles after each disturbance)."""
    rng = np.random.default_rng(seed)
    spec = GridSpec(x0_m=0.3, y0_m=-0.15, dx_m=0.01, dy_m=0.01, nx=41, ny=31,
                    floor_z_m=-0.15, top_z_m=0.05)
    x, y = np.meshgrid(np.arange(41), np.arange(31))
    phase = rng.uniform(0, 2 * np.pi, 2)
    heights = -0.03 + 0.01 * np.sin(x / 7 + phase[0]) * np.cos(y / 6 + phase[1])
    return SoilGrid(spec, SoilConfig(), heights)


@pytest.mark.parametrize("seed", [0, 1])
def test_shortcuts_return_what_the_kernels_return(seed):
    """depth_at, cut and step skip their kernels only where the kernels change nothing."""
    kernels = soil_module.compiled()
    rng = np.random.default_rng(seed)
    g = _wavy_grid(seed)
    top = g.top_m()
    assert top == g.h.max()
    truck = np.array([0.0, 0.1, 0.5, 0.6])
    skipped = 0
    for k in range(400):
        # at, just above, within the margin above, and well above the highest soil;
        # every 40th step buried (a cut), so the soil changes and settles again
        dz = -0.005 if k % 40 == 0 else rng.choice([0.0, 1e-12, 5e-10, 2e-9, 0.01])
        p0 = np.array([rng.uniform(0.3, 0.7), rng.uniform(-0.15, 0.15), top + dz])
        p1 = p0 + np.append(rng.normal(0.0, 0.004, 2), rng.choice([-1e-9, 0.0, 3e-9]))
        lat = np.array([0.0, 1.0])
        cell = 0.01
        pad = 0.5 * g.config.bucket_width_m + 3 * cell
        want = float(kernels.edge_depth(g.h, g.x, g.y, g.params, p0, lat, pad, 2.5 * cell))
        assert g.depth_at(p0, lat) == want, k

        twin = SoilGrid(g.spec, g.config, g.h.copy())
        twin.tiles[:] = g.tiles
        bucket = float(rng.choice([0.0, 1e-7]))  # pours of ~1 mm
        retained = 0.0 if k % 40 == 20 else 6e-4
        args = (p0, p1, lat, bool(k % 5), 3e-4, bucket, retained, 2e-8, truck)
        skipped += (not args[3] or g._above_soil(p0[2], p1[2])) and bucket <= retained \
            and not g.tiles.any()
        got = g.step(*args)
        want_step = kernels.soil_step(twin.h, twin.x, twin.y, twin.tiles, TILE,
                                      twin.config.relax_passes, twin.params, *args[:3],
                                      *args[3:], twin._scratch, twin._moved)
        assert got == tuple(want_step[:5]), k
        assert g.h.tobytes() == twin.h.tobytes(), k
        np.testing.assert_array_equal(g.tiles, twin.tiles)
        assert g.top_m() == g.h.max(), k  # the cache follows every change
        top = g.top_m()
    assert 20 < skipped < 380  # both the shortcut and the kernel were exercised


def test_profile_is_the_same_before_and_after_the_kernels_compile(monkeypatch):
    g = _wavy_grid(3)
    monkeypatch.setattr(soil_module.KERNELS, "_compiled", None)
    before = g.profile(8, 0.05).copy()
    soil_module.compiled()
    g.version += 1  # recompute, now with the compiled bins
    after = g.profile(8, 0.05)
    assert soil_module.KERNELS.built
    assert before.tobytes() == after.tobytes()


V1_AIR_STEPS = _IN_THE_AIR.format(env_id="bsc/ExcavatorTrenchLoad-v1") + """
from bsc_gym.envs.excavator import circuit, soil_v1
world = env.unwrapped.world
assert not world.soil.kernels_used and not world.circuit.compiled
print(sorted(name for name, built in (("circuit", circuit._COMPILED is not None),
                                      ("soil_v1", soil_v1.KERNELS_V1.built)) if built)
      + sorted(m for m in ("numba",) if m in sys.modules))
"""


def test_v1_steps_in_the_air_compile_no_kernel():
    """v1's circuit runs interpreted and the soil kernels are skipped until soil is touched."""
    out = subprocess.run([sys.executable, "-c", V1_AIR_STEPS], capture_output=True,
                         text=True, timeout=120, check=True).stdout
    assert out.strip() == "[]", out


#: A fresh process: one scripted dig-and-dump cycle of ``{env_id}``; the soil kernels ran
#: (interpreted), numba was never imported.
FIRST_DIG = """
import sys, warnings
warnings.simplefilter("ignore")
import gymnasium as gym
import bsc_gym
from bsc_gym.envs.excavator.scripted import follow_plan
env = gym.make("{env_id}")
env.reset(seed=0)
follow_plan(env, 1)
soil = env.unwrapped.world.soil
print(soil.kernels.calls > 50, soil.kernels.compiled, "numba" in sys.modules)
"""


@pytest.mark.parametrize("env_id", ["bsc/ExcavatorTrenchLoad-v0", "bsc/ExcavatorTrenchLoad-v1"])
def test_a_first_dig_runs_the_soil_kernels_interpreted(env_id):
    """What the first dig's cold start rests on (issue #32): no numba in a first cycle."""
    out = subprocess.run([sys.executable, "-c", FIRST_DIG.format(env_id=env_id)],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    assert out.split() == ["True", "False", "False"], out


@pytest.mark.parametrize("version", [0, 1])
def test_soil_kernels_interpreted_are_compiled_bit_for_bit(version):
    """Two scripted cycles with the soil kernels interpreted throughout, then compiled
    from the first call: the same observations, rewards and soil, step by step."""
    from bsc_gym.envs.excavator.excavator_v0 import make_trench_load_env
    from bsc_gym.envs.excavator.excavator_v1 import make_trench_load_env_v1
    from bsc_gym.envs.excavator.scripted import follow_plan
    from bsc_gym.envs.lazy import InterpretedFirst

    class Recorder(gym.Wrapper):
        """Each step's observation, reward, physics state and soil, as bytes."""

        def __init__(self, env):
            super().__init__(env)
            self.trace: list[bytes] = []

        def step(self, action):
            out = self.env.step(action)
            world = self.env.unwrapped.world
            self.trace.append(b"".join(np.asarray(a).tobytes() for a in (
                out[0], out[1], world.data.qpos, world.data.qvel, world.soil.h,
                getattr(world.soil, "f", 0.0), world.bucket_m3, world.truck_m3)))
            return out

    make = make_trench_load_env_v1 if version else make_trench_load_env
    runs = []
    for interpreted in (True, False):
        env = Recorder(make())
        env.reset(seed=0)
        soil = env.unwrapped.world.soil
        soil.kernels = InterpretedFirst(soil._KERNELS, 10**9 if interpreted else 0)
        soil.kernels.compiled = not interpreted
        follow_plan(env, 2)
        assert soil.kernels.compiled is not interpreted
        assert soil.kernels.calls > (200 if interpreted else -1)
        runs.append(env.trace)
    # one specialisation per compiled kernel (the explicit signatures of the helpers
    # called with literal ints; an inlined helper compiles none of its own)
    compiled = soil._KERNELS.compiled()
    assert all(len(getattr(compiled, name).signatures) <= 1
               for name in soil._KERNELS.plain().KERNELS)
    assert len(runs[0]) == len(runs[1]) > 400
    for k, (a, b) in enumerate(zip(*runs, strict=True)):
        assert a == b, k


def test_v1_circuit_interpreted_is_compiled_bit_for_bit():
    """The kernels the v1 circuit runs before and after compile() give the same floats."""
    from bsc_gym.envs.excavator import circuit as cm
    from bsc_gym.envs.excavator.excavator_v1 import make_trench_load_env_v1

    c = make_trench_load_env_v1().world.circuit
    rng = np.random.default_rng(2)
    lo, hi = c.th0, c.th0 + (cm.ARM_TABLE_POINTS - 1) / c.inv_step
    saturated = 0
    for k in range(300):
        u = rng.uniform(-1.2, 1.2, 4)
        if k % 4 == 0:
            u[:] = rng.choice([-1.0, 1.0], 4)  # every function at full stroke: flow shared
        if k % 7 == 0:
            u[rng.integers(0, 4)] = 0.0
        q = rng.uniform(lo - 0.05, hi + 0.05)
        torque = rng.normal(0.0, 2.0, 4) * np.abs(c.relief) * c.cap_area
        state = {"spool": rng.uniform(-1, 1, 4), "torque": torque}
        kv, offset = rng.uniform(0.0, 50.0, 4), rng.normal(0.0, 0.3, 4)  # windup both ways
        moved = rng.choice([0.0, 1e-4, 0.01], 4)
        outs = []
        for kernels in (cm.INTERPRETED, cm.COMPILED):
            spool, tq = state["spool"].copy(), state["torque"].copy()
            arrays = [np.zeros(4) for _ in range(6)] + [np.zeros(2), np.zeros(4), np.zeros(4)]
            rate, tau_lo, tau_hi, pressure, flow, _, pump, p_load, g = arrays
            kernels.step(u, q, spool, c.alpha, c.deadband, tq, c.arms, c.th0, c.inv_step,
                         c.cap_area, c.rod_area, c.g_ext, c.g_ret, c.relief, c.q_max,
                         c.p_max_w, c.relief[1], c.margin, c.leak, rate, tau_lo, tau_hi,
                         pressure, flow, pump, p_load, g)
            ctrl, forcerange = np.zeros(12), np.zeros((12, 2))
            kernels.servo_inputs(rate, kv, tau_lo, tau_hi, ctrl, 1, 6, forcerange)
            act, stalled = q + offset, np.zeros(4, dtype=bool)
            kernels.after_step(act, q, q - moved, 0.05, tau_lo * 0.5, tau_hi * 0.1, tau_lo,
                               tau_hi, np.full(4, 200.0), tq, 0.3, spool, c.max_rate,
                               p_load, c.relief, stalled)
            arms = [kernels.arm(c.arms[i], c.th0[i], c.inv_step[i], float(q[i]))
                    for i in range(4)]
            outs.append(b"".join(np.asarray(a).tobytes() for a in
                                 (spool, tq, *arrays, ctrl, forcerange, act, stalled, arms)))
        assert outs[0] == outs[1], k
        # the pump at its flow or power limit: the bisection that shares the flow ran
        saturated += bool(pump[1] > 0 and np.isclose(pump[1], min(c.q_max, c.p_max_w / pump[0]),
                                                     rtol=1e-6))
    assert saturated > 20, saturated


def test_v1_circuit_compiles_with_the_soil_kernels_or_after_its_interpreted_steps(
        monkeypatch):
    from bsc_gym.envs.excavator import circuit as cm
    from bsc_gym.envs.excavator import soil_v1
    from bsc_gym.envs.excavator.excavator_v1 import make_trench_load_env_v1

    # as in a fresh process (a grid made once the process has them starts compiled)
    monkeypatch.setattr(soil_v1.KERNELS_V1, "_compiled", None)
    env = make_trench_load_env_v1()
    env.reset(seed=0)
    c, soil = env.world.circuit, env.world.soil
    for _ in range(cm.INTERPRETED_STEPS - 1):
        env.step(np.zeros(4, dtype=np.float32))  # at rest in the air
    assert not c.compiled and not soil.kernels_used and c.kernels is cm.INTERPRETED
    env.step(np.zeros(4, dtype=np.float32))
    assert c.compiled and c.kernels is cm.COMPILED
    env = make_trench_load_env_v1()
    env.reset(seed=0)
    env.world.soil.kernels.compiled = True  # as after its interpreted calls
    env.step(np.zeros(4, dtype=np.float32))
    assert env.world.circuit.compiled


def test_lazy_kernels_leave_the_source_plain_and_bind_the_compiled_helpers():
    """``jit_functions`` compiles each function's own code, its helpers bound to their
    dispatchers; the module keeps its plain functions (what the interpreter runs)."""
    import types

    from numba.core.registry import CPUDispatcher

    from bsc_gym.envs.excavator import circuit_kernels as ck
    from bsc_gym.envs.lazy import jit_functions, on_first_use

    jit = jit_functions(ck, ck.KERNELS, cache=True)
    for name in ck.KERNELS:
        assert isinstance(getattr(ck, name), types.FunctionType)
        assert isinstance(jit[name], CPUDispatcher)
        assert jit[name].py_func.__code__ is getattr(ck, name).__code__
        assert jit[name].py_func.__globals__["_arm"] is jit["_arm"]
    table = np.linspace(0.0, 1.0, 11)
    for q in (-1.0, 0.0, 0.33, 0.5, 2.0):
        assert jit["_arm"](table, 0.0, 10.0, q) == ck._arm(table, 0.0, 10.0, q)
    get = on_first_use(".soil_kernels_v1", "bsc_gym.envs.excavator")
    assert get() is get() and get().__name__ == "bsc_gym.envs.excavator.soil_kernels_v1"


def test_compile_kernels_makes_new_grids_start_compiled(monkeypatch):
    from bsc_gym.envs.excavator import compile_kernels, soil_v1
    from bsc_gym.envs.excavator.excavator_v0 import make_trench_load_env
    from bsc_gym.envs.excavator.excavator_v1 import make_trench_load_env_v1

    monkeypatch.setattr(soil_module.KERNELS, "_compiled", None)  # as in a fresh process
    monkeypatch.setattr(soil_v1.KERNELS_V1, "_compiled", None)
    envs = [make_trench_load_env(), make_trench_load_env_v1()]
    for env in envs:
        env.reset(seed=0)
        assert not env.world.soil.kernels.compiled
    compile_kernels()
    for env in envs:
        env.reset(seed=0)  # a new grid
        assert env.world.soil.kernels.compiled
    env.step(np.zeros(4, dtype=np.float32))
    assert env.world.circuit.compiled  # v1: with its soil's kernels


def test_a_grid_pickles_with_a_reference_to_its_kernels():
    """Envs pickle mid-episode (test_all_ids); a grid's kernels go as a reference to the
    module's one :class:`~bsc_gym.envs.lazy.Kernels`, its count of interpreted calls as is."""
    import pickle

    g = _wavy_grid(4)
    p0, p1, lat = np.array([0.5, 0.0, -0.04]), np.array([0.51, 0.0, -0.045]), np.array([0., 1.])
    truck = np.array([0.0, 0.1, 0.5, 0.6])
    g.step(p0, p1, lat, True, 3e-4, 0.0, 6e-4, 2e-8, truck)
    clone = pickle.loads(pickle.dumps(g))
    assert clone.kernels.kernels is soil_module.KERNELS
    assert (clone.kernels.calls, clone.kernels.compiled) == (g.kernels.calls, g.kernels.compiled)
    assert g.kernels.calls == 1 or g.kernels.compiled
    out = [grid.step(p1, p1 + np.array([0.01, 0.0, -0.002]), lat, True, 3e-4, 0.0, 6e-4, 2e-8,
                     truck) for grid in (g, clone)]
    assert out[0] == out[1] and out[0][0] > 0.0
    assert g.h.tobytes() == clone.h.tobytes()
