"""The experiment pool: same stored runs on every backend, side tasks overlap the runs."""

import os
import pathlib
import time

import pandas as pd
import pytest

from bsc_gym.benchmark.pool import Pool
from bsc_gym.benchmark.protocol import OperatorSpec, RunSpec
from bsc_gym.benchmark.runner import run_all
from bsc_gym.benchmark.store import ResultStore


def _specs(n: int = 2) -> list[RunSpec]:
    return [RunSpec(env_id="bsc/QuadrotorAcrobatics-v0", experiment="pool", condition="manual",
                    operator=OperatorSpec(population_seed=10_000, index=i, task="quadrotor"),
                    seed=10_100 + i, cycles=1, max_episode_steps=200) for i in range(n)]


def _wait_for_file(path: str, timeout_s: float) -> float:
    """Side task: block until ``path`` exists (or time out); when it saw it."""
    end = time.monotonic() + timeout_s
    while not os.path.exists(path):
        if time.monotonic() > end:
            raise TimeoutError(path)
        time.sleep(0.02)
    return time.time()


def _fail(message: str) -> None:
    raise RuntimeError(message)


def test_sequential_and_loky_pools_store_the_same_runs(tmp_path):
    specs = _specs()
    stored = {}
    for backend in ("sequential", "loky"):
        store = ResultStore(tmp_path / backend)
        with Pool(backend=backend, n_jobs=2, progress=False) as pool:
            pool.wait(specs + specs[:1], store)  # a duplicate spec runs once
        stored[backend] = store.load([s.run_id for s in specs])
        assert len(list((tmp_path / backend / "runs").glob("*.parquet"))) == len(specs)
    pd.testing.assert_frame_equal(stored["sequential"], stored["loky"])


def test_side_task_runs_on_a_worker_while_the_runs_proceed(tmp_path):
    with Pool(backend="loky", n_jobs=2, progress=False) as pool:
        assert pool.overlaps
        flag = str(tmp_path / "go")
        blocker = pool.call(_wait_for_file, flag, 60.0)  # holds one worker until told
        store = ResultStore(tmp_path / "store")
        pool.wait(_specs(), store)  # done on the other worker meanwhile
        assert not blocker.done()
        pathlib.Path(flag).touch()
        assert blocker.result(timeout=60) <= time.time()
        assert pool.call(os.getpid).result(timeout=60) != os.getpid()
    assert not pool.overlaps  # closed: its workers are gone


def test_joblib_parallel_still_works_next_to_a_pool(tmp_path):
    """The pool's executor is its own: joblib's loky backend in the same process is intact."""
    with Pool(backend="loky", n_jobs=2, progress=False) as pool:
        pool.wait(_specs(1), ResultStore(tmp_path / "a"))
        assert run_all(_specs(2), ResultStore(tmp_path / "b"), backend="loky", n_jobs=2,
                       progress=False) == 2


def test_sequential_pool_runs_at_submission_and_reports_failures(tmp_path):
    pool = Pool(backend="sequential", progress=False)
    assert not pool.overlaps
    assert pool.call(os.getpid).result() == os.getpid()
    failed = pool.call(_fail, "demonstration broke")
    with pytest.raises(RuntimeError, match="demonstration broke"):
        failed.result()
    with pytest.raises(ValueError, match="backend: expected one of"):
        Pool(backend="threads")
