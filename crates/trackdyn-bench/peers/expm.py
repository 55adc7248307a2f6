"""Peer: first-order-hold exact discretisation of an exported model,
x' = A x + B u over a step h, by scipy.linalg.expm of Van Loan's augmented
matrix [[A h, B h, 0], [0, 0, I], [0, 0, 0]] -- what trackdyn_linear's
discretise_foh computes. Arguments: --dir (an export_matrices directory),
--step-s (h)."""

import os

import numpy as np
import scipy.linalg

from _peer import run


def add_arguments(p):
    p.add_argument("--dir", required=True)
    p.add_argument("--step-s", type=float, required=True)


def setup(args):
    a = np.load(os.path.join(args.dir, "A.npy"))
    b = np.load(os.path.join(args.dir, "B.npy"))
    return a, b, args.step_s


def compute(ctx):
    a, b, h = ctx
    n, m = b.shape
    aug = np.zeros((n + 2 * m, n + 2 * m))
    aug[:n, :n] = a * h
    aug[:n, n : n + m] = b * h
    aug[n : n + m, n + m :] = np.eye(m)
    e = scipy.linalg.expm(aug)
    return e[:n, :n], e[:n, n : n + m] - e[:n, n + m :], e[:n, n + m :]


run(
    setup,
    compute,
    add_arguments,
    summarise=lambda r: {"phi_trace": float(np.trace(r[0])), "gamma1_sum": float(r[2].sum())},
)
