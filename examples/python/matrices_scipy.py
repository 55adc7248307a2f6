"""The linearised model continued in scipy.

``trackdyn.matrices`` gives the matrices of ``trackdyn matrices`` as numpy
arrays with their index. Here scipy recomputes two results the engine
gives, from the matrices alone: the undamped natural frequencies (the
generalised eigenproblem ``K φ = ω² M φ``) and the frequency response of
a channel to the profile under the first wheel, ``H(iω) = Cy (iω − A)⁻¹
B u(ω) + Dy u(ω)`` with ``u = [1, iω, (iω)²]`` for that wheel's height, rate
and acceleration inputs. Both agree with ``trackdyn.modes`` and
``trackdyn.frf`` to round-off.

    python examples/python/matrices_scipy.py
"""

import numpy as np
import scipy.linalg

import trackdyn

sc = trackdyn.preset("bogie-coach")
m = trackdyn.matrices(sc)
M, K, A, B, Cy, Dy = (m[k] for k in ("M", "K", "A", "B", "Cy", "Dy"))
print(f"{len(m.coordinates)} coordinates, {len(m.inputs)} wheel inputs, {len(m.channels)} channels")

w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
f_scipy = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
f_engine = np.sort(trackdyn.modes(sc).frequency_hz)
print("undamped natural frequencies [Hz], scipy vs trackdyn:")
for a, b in zip(f_scipy, f_engine):
    print(f"  {a:10.5f}  {b:10.5f}")
print(f"largest relative difference {np.max(np.abs(f_scipy - f_engine) / f_engine):.2e}")

wheel = m.inputs[0]["wheel"]
nw = len(m.inputs)
f = np.geomspace(0.5, 20.0, 6)
h_engine = trackdyn.frf(sc, wheel=wheel, f_min_hz=0.5, f_max_hz=20.0, points=6)
c = h_engine.index(h_engine.channels[0])
ns = A.shape[0]
print(f"response of {h_engine.channels[c]} [{h_engine.units[c]}/m] to the profile under wheel {wheel}:")
for fk, he in zip(f, h_engine.response[:, c]):
    s = 2j * np.pi * fk
    u = np.zeros(3 * nw, dtype=complex)
    u[[0, nw, 2 * nw]] = [1.0, s, s * s]  # this wheel's height, rate, acceleration
    x = scipy.linalg.solve(s * np.eye(ns) - A, B @ u)
    h = Cy[c] @ x + Dy[c] @ u
    print(f"  {fk:7.3f} Hz  |H| scipy {abs(h):.6e}  trackdyn {abs(he):.6e}  ratio {abs(h / he):.12f}")
