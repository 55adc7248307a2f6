"""Arrays have the documented dtypes, shapes and units; the results are
physics, checked against closed forms where one exists."""

import math

import numpy as np
import pytest

import trackdyn

QC = trackdyn.preset("quarter-car", ["simulation.t_end_s=0.5"])
AIR = trackdyn.preset("aircraft-model2", ["simulation.t_end_s=0.2"])


def test_run_arrays():
    r = trackdyn.run(QC)
    assert r.time.dtype == np.float64 and r.values.dtype == np.float64
    assert r.values.shape == (len(r.time), len(r.channels)) == (501, len(r.units))
    assert r.time[0] == 0.0 and r.time[-1] == pytest.approx(0.5)
    assert r.unit("body.z") == "m"
    np.testing.assert_array_equal(r["body.z"], r.values[:, r.index("body.z")])
    with pytest.raises(KeyError, match="body.z"):
        r["nothing"]


def test_static_sag_is_the_weight_over_the_stiffnesses():
    # closed form: at rest on a flat road the body sits m_b g / k_s + (m_b + m_w) g / k_t
    # below its unloaded position, and the tyre carries the whole weight
    flat = trackdyn.preset("quarter-car", ["paths.road.profile.0.amplitude_m=0"])
    c = trackdyn.check(flat)
    g = 9.80665
    assert c["total_contact_n"] == pytest.approx((400 + 40) * g, rel=1e-9)
    r = trackdyn.run(flat.with_overrides(["simulation.t_end_s=0.01"]))
    sag = -(400 * g / 2.0e4 + 440 * g / 2.0e5)
    assert r["body.z"][0] == pytest.approx(sag, rel=1e-6)


def test_modes_of_the_two_mass_oscillator():
    m = trackdyn.modes(QC)
    assert m.shapes.shape == (2, 2) and m.frequency_hz.shape == (2,)
    assert m.eigenvalues.dtype == np.complex128
    # eigenvalues of K v = w^2 M v for M = diag(400, 40), K = [[ks, -ks], [-ks, ks + kt]]
    ks, kt = 2.0e4, 2.0e5
    M = np.diag([400.0, 40.0])
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    np.testing.assert_allclose(np.sort(m.omega_rad_s) ** 2, w2, rtol=1e-9)


def test_matrices_with_their_index():
    m = trackdyn.matrices(QC)
    n = len(m.coordinates)
    assert m["M"].shape == (n, n) and m["M"].dtype == np.float64
    assert m["B0"].shape == (n, len(m.inputs))
    assert m["Cy"].shape[0] == len(m.channels)
    np.testing.assert_allclose(np.diag(m["M"]), [400.0, 40.0])
    assert "stiffness" in m.meaning["K"]


def test_frf_arrays_and_static_gain():
    h = trackdyn.frf(QC, f_min_hz=1e-3, f_max_hz=30.0, points=64)
    assert h.response.dtype == np.complex128
    assert h.response.shape == (64, len(h.channels))
    assert h.frequencies_hz[0] == pytest.approx(1e-3) and h.frequencies_hz[-1] == pytest.approx(30.0)
    # a slow profile is followed one to one
    assert abs(h["body.z"][0]) == pytest.approx(1.0, rel=1e-4)


def test_spectral_arrays():
    s = trackdyn.spectral("railcar-b")
    nc = len(s.channels)
    assert s.psd.shape == (len(s.omega_rad_s), nc)
    assert s.covariance.shape == (nc, nc)
    np.testing.assert_allclose(s.std, [s.summary["channels"][c]["std"] for c in s.channels], rtol=1e-12)


def test_stats_arrays():
    s = trackdyn.stats(AIR, method="lyapunov")
    assert s.mean.shape == s.variance.shape == (len(s.time), len(s.channels))
    assert s.mean_ci99 is None
    mc = trackdyn.stats(AIR, method="montecarlo", realisations=3)
    assert mc.realisations == 3 and mc.mean_ci99.shape == mc.mean.shape
    # the half-width is z sqrt(var / N)
    np.testing.assert_allclose(mc.mean_ci99, 2.576 * np.sqrt(mc.variance / 3), rtol=1e-12)


def test_between_needs_lyapunov():
    with pytest.raises(trackdyn.OptionError, match="--between"):
        trackdyn.stats(AIR, method="pem", between=(0.1, 0.2))
    s = trackdyn.stats(AIR, method="lyapunov", between=(0.1, 0.2))
    nc = len(s.channels)
    assert np.array(s.between["matrix"]).shape == (nc, nc)


def test_loads_arrays():
    l = trackdyn.loads(QC, bins=30)
    assert l.nonlinear.values.shape == l.linearised.values.shape
    d = l.distributions[l.channels[0]]
    assert d["level"].shape == (30,) and d["density"].dtype == np.float64


def test_equivalent_of_a_linear_element_is_itself():
    e = trackdyn.equivalent(QC, "suspension", 0.01, 2.0)
    assert e["stiffness"] == pytest.approx(2.0e4, rel=1e-9)
    assert e["damping"] == pytest.approx(1.5e3, rel=1e-9)
    # energy per cycle of a viscous damper: pi c omega a^2
    assert e["energy_per_cycle_j"] == pytest.approx(math.pi * 1.5e3 * 2 * math.pi * 2.0 * 1e-4, rel=1e-6)
    assert e["units"] == {"stiffness": "N/m", "damping": "N s/m"}


def test_sweep_table():
    t = trackdyn.sweep(QC, ["motion.coefficients.1=10:30:10"], channels=["body.z"])
    assert t.columns[:4] == ["point", "status", "error", "warnings"]
    np.testing.assert_array_equal(t.column("motion.coefficients.1"), [10.0, 20.0, 30.0])
    assert t.summary["points"]["total"] == 3 and not t.failed


def test_progress_reaches_the_total():
    seen = []
    trackdyn.run(QC, progress=lambda phase, done, total: seen.append((phase, done, total)))
    assert seen[0] == ("simulating", 0, 1000)
    assert seen[-1] == ("simulating", 1000, 1000)
    assert all(0 <= d <= t for _, d, t in seen)


def test_pandas_and_xarray_optional():
    pd = pytest.importorskip("pandas")
    r = trackdyn.run(QC)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.attrs["units"]["body.z"] == "m"
    np.testing.assert_array_equal(df["body.z"].to_numpy(), r["body.z"])
    t = trackdyn.sweep(QC, ["motion.coefficients.1=10:20:10"])
    assert len(t.to_pandas()) == 2
