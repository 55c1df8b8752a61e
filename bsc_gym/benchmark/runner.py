"""Fan runs out through joblib: loky processes locally, Dask or Ray on a cluster."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any

from joblib import Parallel, delayed, parallel_config

from .protocol import RunSpec, execute
from .store import ResultStore

BACKENDS = ("sequential", "loky", "dask", "ray")


def _run_and_store(spec: RunSpec, root: str) -> str:
    """Worker task: execute one run and store its rows (atomically)."""
    store = ResultStore(root)
    if spec.run_id not in store:
        store.write(spec.run_id, execute(spec))
    return spec.run_id


def pending(specs: Iterable[RunSpec], store: ResultStore) -> list[RunSpec]:
    """The specs not yet in the store, each once, in order."""
    done = store.done()
    out, seen = [], set()
    for spec in specs:
        if spec.run_id not in done and spec.run_id not in seen:
            out.append(spec)
            seen.add(spec.run_id)
    return out


def run_all(specs: Iterable[RunSpec], store: ResultStore, *, backend: str = "loky",
            n_jobs: int | None = None, address: str | None = None,
            progress: bool = True) -> int:
    """Execute the runs missing from ``store``; returns how many ran.

    Args:
        specs: the runs.
        store: where finished runs go (and which ones are skipped).
        backend: ``"sequential"``, ``"loky"`` (local processes), ``"dask"`` (a
            ``distributed`` scheduler at ``address``, or a local one) or ``"ray"`` (the
            cluster at ``address``, or a local ``ray.init``); the last two need the
            ``dist`` extra.
        n_jobs: parallel workers (default: 2, the cores here).
        address: scheduler / cluster address for dask or ray.
        progress: show a progress bar.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {list(BACKENDS)}, got {backend!r}")
    todo = pending(specs, store)
    if not todo:
        return 0
    root = str(store.root)
    bar = _progress(len(todo), progress)
    if backend == "sequential":
        for spec in todo:
            _run_and_store(spec, root)
            bar.update(1)
        bar.close()
        return len(todo)
    jobs = n_jobs if n_jobs is not None else 2
    streaming = backend != "ray"  # joblib's ray backend returns lists only
    with _backend(backend, address):
        results: Iterator[Any] | list[Any] = Parallel(
            n_jobs=jobs, return_as="generator_unordered" if streaming else "list")(
            delayed(_run_and_store)(spec, root) for spec in todo)
        for _ in results:
            bar.update(1)
    bar.close()
    return len(todo)


class _backend:
    """Context manager selecting joblib's backend (and connecting to a cluster)."""

    def __init__(self, name: str, address: str | None) -> None:
        self.name, self.address = name, address
        self._client: Any = None
        self._config: Any = None

    def __enter__(self) -> _backend:
        if self.name == "dask":
            try:
                from dask.distributed import Client
            except ImportError as exc:
                raise ImportError("backend 'dask' needs: pip install 'bsc_gym[dist]'") from exc
            self._client = Client(self.address) if self.address else Client(
                processes=True, n_workers=2, threads_per_worker=1, host="127.0.0.1",
                dashboard_address=None)
            self._config = parallel_config(backend="dask")
        elif self.name == "ray":
            try:
                import ray
                from ray.util.joblib import register_ray
            except ImportError as exc:
                raise ImportError("backend 'ray' needs: pip install 'bsc_gym[dist]'") from exc
            if not ray.is_initialized():
                if self.address:
                    ray.init(address=self.address)
                else:
                    # A local instance on loopback only. Ray replaces 127.0.0.1 by the
                    # machine's address unless told it runs without a cluster; the flag is
                    # module state of ray's (private) constants, read at init.
                    import ray._private.ray_constants as ray_constants

                    ray_constants.ENABLE_RAY_CLUSTER = False
                    ray.init(num_cpus=2, include_dashboard=False)
            register_ray()
            self._config = parallel_config(backend="ray")
        else:
            self._config = parallel_config(backend=self.name)
        self._config.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._config.__exit__(*exc)
        if self._client is not None:
            self._client.close()


def _progress(total: int, enabled: bool) -> Any:
    if enabled:
        from tqdm.auto import tqdm

        return tqdm(total=total, desc="runs", unit="run")

    class _Silent:
        def update(self, n: int) -> None:
            pass

        def close(self) -> None:
            pass

    return _Silent()
