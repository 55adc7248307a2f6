"""Aircraft take-off: the variance by the pseudo-excitation method against
a Monte Carlo ensemble on a Dask cluster.

The first seconds of the take-off at 1.8 m/s² (preset
``aircraft-takeoff-1.8``, Model 4, from the zero random state): PEM gives
the exact variance histories of the linear model; the ensemble runs
realisations of the rough runway as Dask tasks on a LocalCluster (pass your
own ``distributed.Client`` to scale out) and merges them in seed order, so
it equals ``trackdyn.stats(method="montecarlo")`` bit for bit. Each
channel's final PEM variance should lie in the ensemble's 99 % χ² interval
in about 99 % of cases.

    python examples/python/takeoff_pem_vs_montecarlo.py [REALISATIONS] [WORKERS]
"""

import sys
import time

import numpy as np

import trackdyn
import trackdyn.dask


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    workers = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    sc = trackdyn.preset("aircraft-takeoff-1.8", ["simulation.t_end_s=3", "simulation.output_step_s=0.05"])

    t0 = time.perf_counter()
    pem = trackdyn.stats(sc, method="pem")
    t_pem = time.perf_counter() - t0

    client = trackdyn.dask.local_client(workers)
    t0 = time.perf_counter()
    mc = trackdyn.dask.montecarlo(sc, n, client=client)
    t_mc = time.perf_counter() - t0
    client.close()
    client.cluster.close()

    print(f"PEM {t_pem:.1f} s; Monte Carlo {n} realisations on {workers} Dask workers {t_mc:.1f} s")
    print(f"{'channel':<22} {'unit':<7} {'PEM std':>11} {'MC std':>11} {'MC 99 % interval':>25}  in")
    inside = 0
    for c, name in enumerate(mc.channels):
        lo, hi = mc.summary["channels"][name]["final_std_ci99"]
        p = float(np.sqrt(pem.variance[-1, c]))
        m = float(mc.std[-1, c])
        ok = lo <= p <= hi
        inside += ok
        print(f"{name:<22} {mc.units[c]:<7} {p:11.4e} {m:11.4e}   [{lo:10.4e}, {hi:10.4e}]  {'yes' if ok else 'no'}")
    print(f"{inside} of {len(mc.channels)} channels' PEM std inside the ensemble's 99 % interval at t = {mc.time[-1]:.2f} s")


# Dask starts its worker processes by spawning: the script runs under this guard.
if __name__ == "__main__":
    main()
