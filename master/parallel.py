"""Many independent runs (a sweep, a Hopf diagram, a coupling study) on Dask workers.

pythonfmu runs the models inside the host's Python interpreter, so two runs in one process
would share one interpreter and its modules: every run goes to a worker process with one
thread.  Without a scheduler address a local cluster of ``workers`` processes is started
(default: one per core) and closed afterwards; with ``scheduler = "tcp://host:8786"`` the
runs go to that existing Dask cluster (its workers need railcosim installed and should run
``--nthreads 1``).

Results come back keyed by job, so they do not depend on the number of workers or on the
order in which the runs finish; a progress bar counts finished runs.
"""

from __future__ import annotations

import logging
import os
from typing import Any, Callable, Hashable, Mapping

from .errors import ScenarioError


#: how long to try to reach a scheduler given by address before the run stops with a clear
#: error (a Dask duration)
CONNECT_TIMEOUT = "10s"


def _client(scheduler: str | None, workers: int | None):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - dask is a dependency
        raise ScenarioError(f"parallel runs need dask[distributed] ({exc})") from None
    for name in ("distributed", "distributed.nanny", "distributed.scheduler"):
        logging.getLogger(name).setLevel(logging.ERROR)   # no worker start/stop chatter
    if scheduler:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT), None
        except (OSError, TimeoutError) as exc:
            raise ScenarioError(f"scheduler '{scheduler}': cannot connect ({exc})") from None
    if workers is not None and workers < 1:
        raise ScenarioError(f"workers = {workers}: at least 1 worker process is needed")
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def call(function: Callable[..., Any], **kwargs) -> Any:
    """``function(**kwargs)``: for jobs that name their own function, ``run_parallel(call,
    {key: {"function": f, ...}})``."""
    return function(**kwargs)


def run_parallel(function: Callable[..., Any], jobs: Mapping[Hashable, Mapping[str, Any]],
                 scheduler: str | None = None, workers: int | None = None,
                 description: str = "runs", progress: bool = True) -> dict:
    """``{key: function(**jobs[key])}`` computed on Dask worker processes.

    ``function`` must be importable by the workers (a module-level function) and its
    arguments and result picklable.  A run that raises is returned as its exception (the
    other runs go on), so a sweep keeps every result it produced.
    """
    if not jobs:
        return {}
    from dask.distributed import as_completed
    from tqdm import tqdm

    client, cluster = _client(scheduler, workers)
    try:
        futures = {client.submit(function, **kwargs, key=f"railcosim-{i}-{os.getpid()}",
                                 pure=False): key
                   for i, (key, kwargs) in enumerate(jobs.items())}
        results = {}
        with tqdm(total=len(futures), desc=description, unit="run",
                  disable=not progress) as bar:
            for future in as_completed(futures):
                key = futures[future]
                try:
                    results[key] = future.result()
                except Exception as exc:  # noqa: BLE001 - keep the other runs' results
                    results[key] = exc
                bar.update(1)
        return {key: results[key] for key in jobs}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
