"""Sweeps and Monte Carlo ensembles on a Dask cluster.

Points of a sweep and batches of realisations of an ensemble become Dask
tasks; scenarios travel as their resolved TOML text (a pickled
:class:`~trackdyn.Scenario`), results come back as arrays, and the client
merges them in point and realisation order. The ensemble is merged by the
engine's sequential updates in realisation order, so an ensemble over any
number of workers is bit for bit the one ``trackdyn.stats(method=
"montecarlo")`` computes on one machine, and the result is the same
:class:`~trackdyn.Statistics` (or :class:`~trackdyn.SweepResult`).

Without ``client`` a ``distributed.LocalCluster`` (one thread per worker
process) is started for the call and closed after it; the same script
runs on a multi-machine cluster by passing that cluster's ``Client``.
Tasks lost with a worker are recomputed by Dask, an exception is retried
``retries`` times, and a sweep point that still fails is a ``failed`` row
with its error, not an exception.

    from distributed import Client
    import trackdyn, trackdyn.dask
    sc = trackdyn.preset("aircraft-model2")
    s = trackdyn.dask.montecarlo(sc, 200)                 # LocalCluster
    s = trackdyn.dask.montecarlo(sc, 200, client=Client("tcp://head:8786"))
"""

from __future__ import annotations

import contextlib
import math
import os
from typing import Any, Callable, Iterator, Sequence

from . import _core, _plan_options, _progress, load
from .results import Statistics, SweepResult

__all__ = ["montecarlo", "sweep", "local_client"]


def _distributed():
    try:
        import distributed
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError('trackdyn.dask needs Dask: pip install "dask[distributed]"') from e
    return distributed


def local_client(n_workers: int | None = None, **cluster_args):
    """A ``distributed.Client`` on a new ``LocalCluster`` of ``n_workers``
    processes (default: the machine's cores) with one thread each (the
    engine's work is one realisation or point per task)."""
    d = _distributed()
    n = n_workers or os.cpu_count() or 1
    args = {"n_workers": n, "threads_per_worker": 1, "processes": True, "dashboard_address": ":0"}
    args.update(cluster_args)
    cluster = d.LocalCluster(**args)
    return d.Client(cluster)


@contextlib.contextmanager
def _client(client) -> Iterator[Any]:
    if client is not None:
        yield client
        return
    c = local_client()
    try:
        yield c
    finally:
        cluster = c.cluster
        c.close()
        if cluster is not None:
            cluster.close()


def _threads(client) -> int:
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # pragma: no cover - a client without workers yet
        return 1


def _realise(scenario, start: int, stop: int):
    """A task: realisations ``start..stop`` (time, histories)."""
    return _core.realisations(scenario, start, stop)


def _report(progress, phase: str, done: int, total: int) -> None:
    if progress is not None:
        progress(phase, done, total)


def montecarlo(
    scenario,
    realisations: int = 100,
    *,
    client=None,
    batch: int | None = None,
    skip_s: float = 0.0,
    retries: int = 2,
    progress=None,
) -> Statistics:
    """The Monte Carlo ensemble of ``realisations`` realisations of
    ``scenario`` on ``client`` (a LocalCluster when None), in tasks of
    ``batch`` realisations (default: about four tasks per worker thread),
    merged in realisation order: the :class:`~trackdyn.Statistics` of
    ``trackdyn.stats(scenario, method="montecarlo", realisations=...)``, bit
    for bit."""
    distributed = _distributed()
    sc = load(scenario)
    builder = _core.EnsembleBuilder(sc, realisations, skip_s)  # checks before any task
    progress = _progress(progress)
    with _client(client) as c:
        if batch is None:
            batch = max(1, math.ceil(realisations / (4 * _threads(c))))
        if batch < 1:
            raise ValueError(f"batch must be >= 1, got {batch}")
        starts = list(range(0, realisations, batch))
        futures = {}
        for s in starts:
            stop = min(s + batch, realisations)
            f = c.submit(_realise, sc, s, stop, retries=retries, pure=False,
                         key=f"trackdyn-realisations-{sc.sha256[:16]}-{s}-{stop}-{id(builder)}")
            futures[f.key] = (s, f)
        waiting: dict[int, Any] = {}
        order = iter(starts)
        nxt = next(order, None)
        done = 0
        _report(progress, "realisations", 0, realisations)
        for f in distributed.as_completed([f for _, f in futures.values()]):
            s, _ = futures[f.key]
            waiting[s] = f.result()  # an engine error is raised here, after its retries
            f.release()
            while nxt is not None and nxt in waiting:
                time, values = waiting.pop(nxt)
                builder.push(nxt, time, values)
                done += values.shape[0]
                _report(progress, "realisations", done, realisations)
                nxt = next(order, None)
    return Statistics(builder.finish())


def _point(plan_args: tuple, index: int):
    """A task: one sweep point's result tuple (plans cached per worker)."""
    plan = _plans.get(plan_args[-1])
    if plan is None:
        scenario, params, derive, design, seed, analysis, options, _ = plan_args
        plan = _core.SweepPlan(scenario, params, derive, design, seed, analysis, **options)
        _plans.clear()
        _plans[plan_args[-1]] = plan
    return plan.run_point(index)


_plans: dict[str, Any] = {}


def sweep(
    scenario,
    params: Sequence[str],
    *,
    derive: Sequence[str] = (),
    design: str = "grid",
    seed: int | None = None,
    analysis: str = "run",
    client=None,
    retries: int = 2,
    progress=None,
    **options: Any,
) -> SweepResult:
    """A parameter study with one task per point on ``client`` (a
    LocalCluster when None): the arguments of :func:`trackdyn.sweep`, and
    the same :class:`~trackdyn.SweepResult`. A point whose task fails
    after ``retries`` (or whose worker keeps dying) is a ``failed`` row
    naming the failure."""
    distributed = _distributed()
    sc = load(scenario)
    opts = _plan_options(options)
    plan = _core.SweepPlan(sc, list(params), list(derive), design, seed, analysis, **opts)  # checks first
    import hashlib
    import json

    ident = hashlib.sha256(json.dumps([sc.sha256, list(params), list(derive), design, seed, analysis,
                                       sorted(opts.items())], default=str).encode()).hexdigest()[:16]
    plan_args = (sc, list(params), list(derive), design, seed, analysis, opts, ident)
    progress = _progress(progress)
    n = len(plan)
    results = []
    with _client(client) as c:
        futures = {}
        for i in range(n):
            f = c.submit(_point, plan_args, i, retries=retries, pure=False, key=f"trackdyn-point-{ident}-{i}")
            futures[f.key] = (i, f)
        _report(progress, "points", 0, n)
        for k, f in enumerate(distributed.as_completed([f for _, f in futures.values()]), start=1):
            i, _ = futures[f.key]
            if f.status == "error":
                e = f.exception()
                results.append((i, "failed", f"task failed on the cluster: {type(e).__name__}: {e}", [], []))
            else:
                results.append(f.result())
            f.release()
            _report(progress, "points", k, n)
    return SweepResult(plan.table(results))
