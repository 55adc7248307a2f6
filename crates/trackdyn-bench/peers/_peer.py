"""The timing protocol every peer script follows (see src/peers.rs).

A peer module defines ``setup(args) -> context`` (untimed: parse inputs,
load the .npy arrays) and ``compute(context) -> result`` (timed), and calls
``run(setup, compute, add_arguments)``. The last line printed is one JSON
object: ``seconds`` (total of the timed iterations), ``iterations``, and
``result`` (``summarise(result)`` if given: a few numbers the bench may check
against trackdyn's own answer).
"""

import argparse
import json
import time


def run(setup, compute, add_arguments=None, summarise=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--iterations", type=int, default=1)
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args()
    context = setup(args)
    result = None
    start = time.perf_counter()
    for _ in range(max(args.iterations, 1)):
        result = compute(context)
    seconds = time.perf_counter() - start
    line = {"seconds": seconds, "iterations": max(args.iterations, 1)}
    if summarise is not None:
        line["result"] = summarise(result)
    print(json.dumps(line))
