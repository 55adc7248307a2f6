"""Peer: the stationary covariance of an augmented linear model (vehicle and
shaping filters), A P + P A^T + Q = 0, by scipy.linalg.solve_continuous_lyapunov
(Bartels-Stewart) -- what trackdyn's random::lyapunov::solve_lyapunov computes.
Arguments: --dir (a directory with A_aug.npy and Q_aug.npy, written by the
statistics bench)."""

import os

import numpy as np
import scipy.linalg

from _peer import run


def add_arguments(p):
    p.add_argument("--dir", required=True)


def setup(args):
    a = np.load(os.path.join(args.dir, "A_aug.npy"))
    q = np.load(os.path.join(args.dir, "Q_aug.npy"))
    return a, q


def compute(ctx):
    a, q = ctx
    return scipy.linalg.solve_continuous_lyapunov(a, -q)


run(setup, compute, add_arguments, summarise=lambda p: {"trace": float(np.trace(p))})
