"""trackdyn.dask on a 2-worker LocalCluster: the Monte Carlo ensemble and the
sweep equal the local ones bit for bit, a killed worker's task is recomputed
with the result unchanged, a failing point is a row, not an exception."""

import os
import signal
import threading
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

import trackdyn
import trackdyn.dask

AIR = trackdyn.preset("aircraft-model2", ["simulation.t_end_s=0.3"])


@pytest.fixture(scope="module")
def client():
    c = trackdyn.dask.local_client(2)
    yield c
    cluster = c.cluster
    c.close()
    cluster.close()


def same_stats(a, b):
    for name in ("time", "mean", "variance", "mean_ci99"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.summary == b.summary
    assert a.channels == b.channels and a.units == b.units


def test_ensemble_equals_local(client):
    local = trackdyn.stats(AIR, method="montecarlo", realisations=12)
    for batch in (1, 5):
        d = trackdyn.dask.montecarlo(AIR, 12, client=client, batch=batch)
        assert type(d) is type(local)
        same_stats(d, local)


def test_sweep_equals_local(client):
    params = ["motion.coefficients.1=10:30:10", "bodies.body.mass_kg=[300, -1]"]
    sc = trackdyn.preset("quarter-car", ["simulation.t_end_s=0.3"])
    local = trackdyn.sweep(sc, params)
    d = trackdyn.dask.sweep(sc, params, client=client)
    assert d.columns == local.columns and d.units == local.units
    assert d.rows == local.rows
    assert d.summary == local.summary
    assert len(d.failed) == 3 and all("mass_kg" in e for _, e in d.failed)


def test_killed_worker_task_is_recomputed(client):
    local = trackdyn.stats(AIR, method="montecarlo", realisations=16)
    killed = []

    def kill_one_busy_worker():
        # once tasks are running, kill a worker that is processing one
        deadline = time.time() + 60
        while time.time() < deadline and not killed:
            busy = {w: ts for w, ts in client.processing().items() if ts}
            if busy:
                addr = next(iter(busy))
                pid = client.run(os.getpid, workers=[addr])[addr]
                os.kill(pid, signal.SIGKILL)
                killed.append((addr, busy[addr]))
                return
            time.sleep(0.02)

    t = threading.Thread(target=kill_one_busy_worker)
    t.start()
    d = trackdyn.dask.montecarlo(AIR, 16, client=client, batch=1)
    t.join()
    assert killed, "no worker was busy to be killed"
    same_stats(d, local)
    client.wait_for_workers(2, timeout=60)


def test_default_cluster_is_local():
    d = trackdyn.dask.montecarlo(AIR.with_overrides(["simulation.t_end_s=0.1"]), 3)
    local = trackdyn.stats(AIR.with_overrides(["simulation.t_end_s=0.1"]), method="montecarlo", realisations=3)
    same_stats(d, local)


def test_checks_before_any_task(client):
    with pytest.raises(trackdyn.OptionError, match="--realisations"):
        trackdyn.dask.montecarlo(AIR, 1, client=client)
    with pytest.raises(trackdyn.ScenarioError) as e:
        trackdyn.dask.sweep("quarter-car", ["nosuch.key=1:2:1"], client=client)
    assert e.value.key_path == "nosuch.key"


def test_failed_task_is_a_failed_row_and_retries_recover(client, monkeypatch, tmp_path):
    # a task function that fails: always for point 1, once for point 2 (a
    # flag file says it failed before); cloudpickle sends it by value
    real = trackdyn.dask._point
    flag = str(tmp_path / "failed-once")

    def flaky(plan_args, index):
        if index == 1:
            raise RuntimeError("boom")
        if index == 2 and not os.path.exists(flag):
            open(flag, "w").close()
            raise RuntimeError("transient")
        return real(plan_args, index)

    monkeypatch.setattr(trackdyn.dask, "_point", flaky)
    sc = trackdyn.preset("quarter-car", ["simulation.t_end_s=0.2"])
    params = ["motion.coefficients.1=10:40:10"]
    local = trackdyn.sweep(sc, params)
    d = trackdyn.dask.sweep(sc, params, client=client, retries=1)
    assert d.failed == [(1, "task failed on the cluster: RuntimeError: boom")]
    assert os.path.exists(flag)  # point 2 failed once and was retried
    for k in (0, 2, 3):
        assert d.rows[k] == local.rows[k]
    assert d.summary["points"]["failed"] == 1
