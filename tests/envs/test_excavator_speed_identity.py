"""Speed work on the excavator leaves its trajectories bit-identical (issue #18).

How the golden file was made: the digests of ``benchmarks/rollout_fingerprint.py``
(seeded random actions, operator-driven and scripted rollouts; every output hashed),
regenerated once for version 0.2.0 under the numerics policy (docs/numerics.md: fixed
kernels in the per-step code, the pinned numerics stack of pyproject.toml), and equal
under every CPU class of ``benchmarks/cpu_classes.py`` (``tests/test_numerics.py``
checks that in CI). A digest that stops matching means a behaviour change: find it, do
not regenerate the file. The file may be updated only together with a version bump
(``bsc_gym.__version__``) that announces changed trajectories; the test checks the
version it was made for.
"""

import importlib.util
import json
import pathlib
import warnings

import pytest

import bsc_gym

ROOT = pathlib.Path(__file__).resolve().parents[2]
GOLDEN = json.loads((pathlib.Path(__file__).parent / "data" /
                     "excavator_golden_digests.json").read_text())
IDS = ("bsc/ExcavatorTrenchLoad-v0", "bsc/ExcavatorTrenchLoad-v1")


def _fingerprints():
    spec = importlib.util.spec_from_file_location(
        "rollout_fingerprint", ROOT / "benchmarks" / "rollout_fingerprint.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


FP = _fingerprints()


def test_golden_is_for_this_version():
    assert GOLDEN["version"] == bsc_gym.__version__, (
        "the golden digests were made for another version: regenerate them only with a "
        "version bump that announces changed trajectories")


@pytest.mark.parametrize("env_id", IDS)
def test_random_rollout_matches_golden(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        first = FP.fingerprint(env_id, 300)
        second = FP.fingerprint(env_id, 300)
    assert first == second, "two seeded rollouts disagree"
    assert first == GOLDEN["random_300"][env_id]


@pytest.mark.parametrize("env_id", IDS)
def test_scripted_cycle_matches_golden(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        first = FP.scripted_fingerprint(env_id, 1)
        second = FP.scripted_fingerprint(env_id, 1)
    assert first == second, "two seeded scripted cycles disagree"
    assert first == GOLDEN["scripted_1"][env_id]


@pytest.mark.parametrize("env_id", IDS)
def test_pushing_to_a_stall_matches_golden(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        assert FP.pushing_fingerprint(env_id) == GOLDEN["pushing_400"][env_id]


def test_scripted_cycle_exercises_the_soil():
    """The scripted digest covers cutting, pouring into the truck and relaxation."""
    import gymnasium as gym

    from bsc_gym.envs.excavator.scripted import follow_plan

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make("bsc/ExcavatorTrenchLoad-v0")
    env.reset(seed=7)
    events: set[str] = set()
    relaxed = []
    info, _ = follow_plan(env, 1, on_step=lambda i: (events.update(i["events"]),
                                                      relaxed.append(
                                                          env.unwrapped.world.soil.cells_relaxed)))
    env.close()
    assert {"dig", "dump", "cycle_complete"} <= events
    assert info["metrics"]["truck_load_kg"] > 0.1
    assert max(relaxed) > 0


def test_earthmoving_factors_match_numpy_interp():
    """The float interpolation of the FEE factors is np.interp's arithmetic, bit for bit."""
    import numpy as np

    from bsc_gym.envs.excavator.soil import EarthmovingEquation, SoilConfig

    for cfg in (SoilConfig(), SoilConfig(cohesion_pa=2000.0, adhesion_pa=500.0,
                                         surcharge_pa=100.0, friction_angle_deg=40.0)):
        fee = EarthmovingEquation(cfg)
        rng = np.random.default_rng(0)
        rakes = np.concatenate([rng.uniform(0.0, 2.0, 5000), fee.rakes,
                                np.nextafter(fee.rakes, 0.0), np.nextafter(fee.rakes, 9.0)])
        for rake in rakes:
            r = min(max(float(rake), fee.RAKE_MIN), fee.RAKE_MAX)
            expected = [float(np.interp(r, fee.rakes, fee.table[:, k])) for k in range(4)]
            assert list(fee.factors(float(rake))) == expected, rake


def test_soil_version_bumps_only_on_change():
    """Settled soil keeps its version (the profile and volume caches hold); a cut bumps it."""
    import gymnasium as gym
    import numpy as np

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make("bsc/ExcavatorTrenchLoad-v0")
    env.reset(seed=0)
    soil = env.unwrapped.world.soil
    for _ in range(5):  # bucket above the soil, nothing moves
        env.step(np.zeros(4))
    version, heights = soil.version, soil.h.copy()
    for _ in range(5):
        env.step(np.zeros(4))
    assert soil.version == version and np.array_equal(soil.h, heights)
    center = env.unwrapped.world._edge[0]
    before = soil.volume_m3()
    cut = soil.cut(center + [0, 0, -0.3], center + [-0.05, 0, -0.3], np.array([0.0, 1.0]),
                   1.0)
    assert cut > 0 and soil.version > version
    assert soil.volume_m3() == float((soil.h - soil.spec.floor_z_m).sum()
                                     * soil.spec.cell_area_m2) < before
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_spilling_matches_golden(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        assert FP.spilling_fingerprint(env_id) == GOLDEN["spilling"][env_id]


def test_pushing_rollout_stalls():
    """The pushing digest covers stalls (relief limits and the stall test), not just motion."""
    import gymnasium as gym
    import numpy as np

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make("bsc/ExcavatorTrenchLoad-v0")
    env.reset(seed=3)
    stalls = 0
    for k in range(400):
        *_, info = env.step(np.array([0.3 * np.sin(k / 20), -1.0, -1.0 if k < 200 else 1.0,
                                      0.5 * np.cos(k / 15)]))
        stalls += info["events"].count("stall")
    env.close()
    assert stalls >= 5 and info["metrics"]["stall_time_s"] > 5.0


def test_compiled_sums_match_numpy():
    """The soil's compiled profile sums equal numpy's bit for bit.

    Random grids of the default and the fine resolution (and odd sizes), signed zeros
    and rounded (tie-prone) heights included.
    """
    import numpy as np

    from bsc_gym.envs.excavator import soil
    from bsc_gym.envs.excavator.soil_params import PAIRWISE_BLOCK

    rng = np.random.default_rng(0)
    for trial in range(300):
        ny, nx = [(48, 64), (192, 256), (20, 30), (7, 9), (10, 1000), (6, 1030)][trial % 6]
        h = rng.normal(0.0, 0.05, (ny, nx))
        if trial % 3 == 0:
            h[rng.random((ny, nx)) < 0.7] = -0.0
        if trial % 4 == 0:
            h = np.round(h, 3)
        bins = [8, 5, 3][trial % 3]
        r0 = int(rng.integers(0, ny - 5))
        r1 = r0 + int(rng.integers(1, 5))
        edges = np.linspace(0, nx, bins + 1).astype(np.int64)
        starts, widths = np.ascontiguousarray(edges[:-1]), np.diff(edges).astype(float)
        if widths.max() > PAIRWISE_BLOCK + 1:
            continue  # SoilGrid.profile leaves these to numpy
        expected = np.add.reduceat(h[r0:r1].mean(axis=0), starts) / widths
        for k in (soil.compiled(), soil.KERNELS.plain()) if trial % 10 == 0 else (
                soil.compiled(),):  # (the plain source too, now and then: it is slow)
            out = np.empty(bins)
            k.profile_bins(h, r0, r1, starts, widths, np.empty(nx), out)
            assert out.tobytes() == expected.tobytes(), trial
