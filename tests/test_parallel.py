"""railcosim.master.parallel: results keyed by job, independent of the number of workers."""

from railcosim.master import parallel
from railcosim.master.errors import ScenarioError
from railcosim.master.parallel import run_parallel

import pytest


def _square_and_fail(x):
    if x == 3:
        raise ValueError("three")
    return x * x


def test_results_do_not_depend_on_the_number_of_workers():
    jobs = {f"job{i}": {"x": i} for i in (5, 1, 4, 2, 0)}
    one = run_parallel(_square_and_fail, jobs, workers=1, progress=False)
    two = run_parallel(_square_and_fail, jobs, workers=2, progress=False)
    assert one == two == {f"job{i}": i * i for i in (5, 1, 4, 2, 0)}
    assert list(one) == list(jobs)                    # the jobs' order, not finishing order


def test_a_failing_job_keeps_the_others():
    out = run_parallel(_square_and_fail, {"a": {"x": 2}, "b": {"x": 3}}, workers=1,
                       progress=False)
    assert out["a"] == 4
    assert isinstance(out["b"], ValueError)


def test_bad_worker_count_is_refused():
    with pytest.raises(ScenarioError, match="workers = 0"):
        run_parallel(_square_and_fail, {"a": {"x": 1}}, workers=0, progress=False)


def test_an_existing_cluster_by_address():
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        out = run_parallel(_square_and_fail, {"a": {"x": 4}}, scheduler=cluster.scheduler_address,
                           progress=False)
    assert out == {"a": 16}


def test_unreachable_scheduler_is_a_clear_error(monkeypatch):
    # the same error path as the 10 s default, waited for 1 s
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(ScenarioError, match="scheduler 'tcp://127.0.0.1:9': cannot connect"):
        run_parallel(_square_and_fail, {"a": {"x": 1}}, scheduler="tcp://127.0.0.1:9",
                     progress=False)
