"""The GIL is released while the engine computes.

1. Two threads are inside an analysis at the same time: with the GIL held
   the second thread could not enter its call before the first returned,
   so the two calls' intervals could not overlap; released, they overlap
   almost wholly however loaded the machine is.
2. Two threads finish two analyses faster than one thread does them in
   series, beside a reference known to run in parallel (hashlib's SHA-256
   of a large buffer, which releases the GIL) measured in the same moments:
   where the reference gains, the analyses must gain too; a machine with no
   core to spare (the reference gains nothing) says so, and only the
   overlap is asserted.
"""

import hashlib
import threading
import time

import pytest

import trackdyn

SC = trackdyn.preset(
    "quarter-car",
    ["simulation.t_end_s=60", "simulation.rtol=1e-10", "simulation.atol=1e-13", "simulation.output_step_s=0.01"],
)
BUF = bytes(64 << 20)


def analysis():
    trackdyn.run(SC)


def reference():
    hashlib.sha256(BUF).digest()


def two_threads(work):
    """Wall time of `work` on two threads at once, and each call's interval."""
    out = {}
    barrier = threading.Barrier(2)

    def one(k):
        barrier.wait()
        t0 = time.perf_counter()
        work()
        out[k] = (t0, time.perf_counter())

    ts = [threading.Thread(target=one, args=(k,)) for k in range(2)]
    w0 = time.perf_counter()
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return time.perf_counter() - w0, out[0], out[1]


def speedup(work):
    t0 = time.perf_counter()
    work()
    work()
    series = time.perf_counter() - t0
    wall, a, b = two_threads(work)
    return series / wall, a, b


def test_two_analyses_overlap():
    analysis()  # warm
    for _ in range(3):
        _, (a0, a1), (b0, b1) = two_threads(analysis)
        overlap = min(a1, b1) - max(a0, b0)
        # a held GIL serialises the calls: no overlap at all
        assert overlap > 0.5 * min(a1 - a0, b1 - b0), ((a0, a1), (b0, b1))


def test_two_threads_faster_than_series_where_the_machine_allows():
    # With the GIL held two analyses on two threads take as long as in
    # series (gain <= 1); released they gain wherever a core is free. The
    # load of a shared machine changes from moment to moment, so the
    # analysis needs to gain once in five tries, and fails only where the
    # reference gained in at least two of them.
    analysis()  # warm
    gains = []
    for _ in range(5):
        ref, _, _ = speedup(reference)
        got, _, _ = speedup(analysis)
        gains.append((round(ref, 2), round(got, 2)))
        if got >= 1.15:
            return
    if sum(r >= 1.3 for r, _ in gains) < 2:
        pytest.skip(f"no core to spare: (reference, analysis) gains {gains}")
    raise AssertionError(f"two threads were not faster than in series where the reference was: {gains}")
