//! The seed's analytic modal solution (`solver = "modal"`): its special
//! functions against independent evaluations, its mean response against the
//! `exact` (cubic input hold) and `dopri54` time marching of the same linear models, and
//! its transient variance against the pseudo-excitation method.
#![allow(clippy::needless_range_loop)] // orders and channels index several tables at once

mod common;
use common::*;
use num_complex::Complex;
use trackdyn::random::modal::{chirp_convolution, faddeeva, phi_functions, power_convolutions};

type C64 = Complex<f64>;

fn c(re: f64, im: f64) -> C64 {
    C64::new(re, im)
}

// ---------------------------------------------------------------- Faddeeva

/// Dawson's integral `D(x) = e^{−x²} ∫₀^x e^{t²} dt` by composite Simpson
/// with many panels (independent of the Faddeeva code).
fn dawson(x: f64) -> f64 {
    let n = 400_000;
    let h = x / n as f64;
    let f = |t: f64| (t * t - x * x).exp();
    let mut s = f(0.0) + f(x);
    for k in 1..n {
        s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    s * h / 3.0
}

/// `w(z) = Σ (iz)^n / Γ(n/2 + 1)` (Abramowitz & Stegun 7.1.8), for |z| ≲ 3.
fn w_taylor(z: C64) -> C64 {
    let mut sum = c(0.0, 0.0);
    let mut p = c(1.0, 0.0);
    for n in 0..200 {
        let g = libm::tgamma(n as f64 / 2.0 + 1.0);
        sum += p / g;
        p *= C64::i() * z;
    }
    sum
}

/// `w(z) = (i/π) ∫ e^{−t²}/(z − t) dt` for Im z > 0 by the trapezoidal rule
/// (spectrally accurate for an integrand analytic in a strip).
fn w_integral(z: C64) -> C64 {
    let h = 0.01;
    let mut s = c(0.0, 0.0);
    for k in -1200..=1200 {
        let t = k as f64 * h;
        s += (-t * t).exp() / (z - t);
    }
    C64::i() / std::f64::consts::PI * s * h
}

#[test]
fn faddeeva_matches_reference_values() {
    // w(iy) = e^{y²} erfc(y) (real), erfc from libm
    for y in [0.0f64, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0] {
        let want = (y * y).exp() * libm::erfc(y);
        let got = faddeeva(c(0.0, y));
        assert!(
            (got - want).norm() <= 2e-14 * want.abs(),
            "w({y}i) = {got} vs {want}"
        );
    }
    // the well-known w(i) = e·erfc(1) = 0.42758357615580700442 (A&S table 7.9)
    assert!((faddeeva(c(0.0, 1.0)).re - 0.427_583_576_155_807).abs() < 1e-14);
    // real axis: w(x) = e^{−x²} + (2i/√π) D(x)
    for x in [0.3f64, 1.0, 2.5, 6.0] {
        let want = c(
            (-x * x).exp(),
            2.0 / std::f64::consts::PI.sqrt() * dawson(x),
        );
        let got = faddeeva(c(x, 0.0));
        assert!(
            (got - want).norm() <= 1e-13 * want.norm(),
            "w({x}) = {got} vs {want}"
        );
    }
    // Dawson's D(1) = 0.5380795069127684 (A&S table 7.5)
    assert!(
        (faddeeva(c(1.0, 0.0)).im * std::f64::consts::PI.sqrt() / 2.0 - 0.538_079_506_912_768_4)
            .abs()
            < 1e-14
    );
    // the complex plane: Taylor series near the origin, the integral elsewhere
    for z in [c(0.5, 0.5), c(-1.2, 0.3), c(2.0, 1.0), c(0.1, 2.5)] {
        let want = w_taylor(z);
        let got = faddeeva(z);
        assert!(
            (got - want).norm() <= 1e-13 * want.norm(),
            "w({z}) = {got} vs series {want}"
        );
    }
    for z in [
        c(3.0, 0.5),
        c(-7.0, 1.0),
        c(15.0, 0.3),
        c(40.0, 40.0),
        c(0.0, 0.5),
    ] {
        let want = w_integral(z);
        let got = faddeeva(z);
        assert!(
            (got - want).norm() <= 1e-12 * want.norm(),
            "w({z}) = {got} vs integral {want}"
        );
    }
    // lower half plane by the reflection, checked against the series
    let z = c(0.7, -0.9);
    assert!((faddeeva(z) - w_taylor(z)).norm() <= 1e-13 * w_taylor(z).norm());
    assert!(faddeeva(c(f64::NAN, 0.0)).re.is_nan());
}

// ------------------------------------------------------------ φ functions

/// `φ_k(z) = 1/(k−1)! ∫₀¹ e^{(1−θ)z} θ^{k−1} dθ` by composite Simpson.
fn phi_quadrature(z: C64, k: usize) -> C64 {
    let n = 4000;
    let h = 1.0 / n as f64;
    let f = |th: f64| ((1.0 - th) * z).exp() * th.powi(k as i32 - 1);
    let mut s = f(0.0) + f(1.0);
    for j in 1..n {
        s += if j % 2 == 1 { 4.0 } else { 2.0 } * f(j as f64 * h);
    }
    let fact: f64 = (1..k).map(|j| j as f64).product();
    s * h / 3.0 / fact
}

/// `φ_k(z) = (e^z − Σ_{j<k} z^j/j!)/z^k`: exact algebra, accurate only for |z| ≫ k.
fn phi_direct(z: C64, k: usize) -> C64 {
    let mut s = z.exp();
    let mut t = c(1.0, 0.0);
    for j in 0..k {
        s -= t;
        t *= z / (j + 1) as f64;
    }
    s / z.powu(k as u32)
}

#[test]
fn phi_functions_match_direct_evaluation() {
    let mut out = vec![c(0.0, 0.0); 9];
    // small and moderate arguments: the quadrature of the integral form
    for z in [
        c(1e-9, 0.0),
        c(0.01, -0.02),
        c(-0.7, 0.4),
        c(3.0, 2.0),
        c(-6.0, 1.0),
        c(0.5, 9.0),
    ] {
        phi_functions(z, &mut out);
        for k in 1..9 {
            let want = phi_quadrature(z, k);
            assert!(
                (out[k] - want).norm() <= 1e-12 * want.norm(),
                "φ_{k}({z}) = {} vs quadrature {want}",
                out[k]
            );
        }
    }
    // large arguments: the direct closed form is accurate there
    for z in [c(-200.0, 30.0), c(0.0, 150.0), c(60.0, -5.0), c(-1e4, 1e3)] {
        phi_functions(z, &mut out);
        for k in 0..9 {
            let want = phi_direct(z, k);
            assert!(
                (out[k] - want).norm() <= 1e-13 * want.norm(),
                "φ_{k}({z}) = {} vs direct {want}",
                out[k]
            );
        }
    }
    // the cancellation the recurrence switch avoids: direct evaluation of
    // φ_4 at z = 1e-3 has lost everything, the computed value has not
    let z = c(1e-3, 0.0);
    phi_functions(z, &mut out);
    let exact = 1.0 / 24.0 + 1e-3 / 120.0 + 1e-6 / 720.0 + 1e-9 / 5040.0;
    assert!((out[4].re - exact).abs() < 1e-15 * exact);
    assert!((phi_direct(z, 4).re - exact).abs() > 1e-6 * exact);
    // the identity φ_k = 1/k! + z φ_{k+1} across the switch
    for z in [c(2.9, 0.1), c(-4.2, 3.0), c(7.5, 0.0)] {
        phi_functions(z, &mut out);
        let mut f = 1.0;
        for k in 0..8 {
            if k > 0 {
                f /= k as f64;
            }
            let lhs = out[k];
            let rhs = f + z * out[k + 1];
            assert!((lhs - rhs).norm() <= 1e-13 * lhs.norm(), "k {k} z {z}");
        }
    }
}

/// `∫₀^τ g(σ) dσ` of a complex function by composite Simpson.
fn simpson(g: impl Fn(f64) -> C64, tau: f64, n: usize) -> C64 {
    let h = tau / n as f64;
    let mut s = g(0.0) + g(tau);
    for j in 1..n {
        s += if j % 2 == 1 { 4.0 } else { 2.0 } * g(j as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn convolutions_match_quadrature() {
    // powers
    let mut phi = vec![c(0.0, 0.0); 6];
    let mut out = vec![c(0.0, 0.0); 5];
    for (lam, tau) in [
        (c(-3.0, 40.0), 0.7),
        (c(-0.01, 0.0), 2.0),
        (c(-300.0, 5.0), 0.3),
    ] {
        power_convolutions(lam, tau, &mut phi, &mut out);
        for k in 0..5 {
            let want = simpson(|s| (lam * (tau - s)).exp() * s.powi(k as i32), tau, 20_000);
            assert!(
                (out[k] - want).norm() <= 1e-10 * want.norm(),
                "k {k} λ {lam}: {} vs {want}",
                out[k]
            );
        }
    }
    // chirps: accelerating and braking, slow and fast, near and far from resonance
    for (lam, beta, gamma, tau) in [
        (c(-2.0, 12.0), 10.0, 1.5, 3.0),
        (c(-2.0, 12.0), 10.0, -1.5, 3.0),
        (c(-0.5, 30.0), 2.0, 4.0, 4.0),
        (c(-40.0, 70.0), 60.0, 0.2, 1.0),
        (c(-1.0, 5.0), 0.0, 1e-6, 2.0),
        (c(-1.0, 5.0), 3.0, 0.05, 1e-3),
        (c(-1.0, 5.0), 20.0, -3.0, 5.0),
        (c(-0.2, -8.0), 1.0, 2.0, 5.0),
    ] {
        let got = chirp_convolution(lam, beta, gamma, tau);
        let want = simpson(
            |s| (lam * (tau - s)).exp() * C64::from_polar(1.0, beta * s + gamma * s * s),
            tau,
            200_000,
        );
        assert!(
            (got - want).norm() <= 1e-10 * want.norm().max(1e-3 * tau),
            "λ {lam} β {beta} γ {gamma} τ {tau}: {got} vs {want}"
        );
    }
}

// ------------------------------------------------------------ mean response

/// Largest difference between two runs over all channels, relative to each
/// channel's excursion from its start value in `reference`.
fn worst_difference(
    m: &trackdyn::model::Model,
    a: &trackdyn::time_domain::RunResult,
    reference: &trackdyn::time_domain::RunResult,
) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for (ci, ch) in m.channels.iter().enumerate() {
        let r = &reference.values[ci];
        let range = r.iter().map(|v| (v - r[0]).abs()).fold(0.0, f64::max);
        if range == 0.0 {
            continue;
        }
        let d = a.values[ci]
            .iter()
            .zip(r)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / range;
        if d > worst.0 {
            worst = (d, ch.name.clone());
        }
    }
    worst
}

/// Run `text` with `overrides` by the modal, exact and dopri54 solvers;
/// returns the modal run's worst relative differences to the other two.
fn modal_vs_marching(text: &str, overrides: &[&str]) -> (f64, f64) {
    let with = |solver: &str, extra: &[&str]| {
        let mut o: Vec<&str> = overrides.to_vec();
        let s = format!("simulation.solver=\"{solver}\"");
        o.push(&s);
        o.extend_from_slice(extra);
        let o: Vec<String> = o.iter().map(|x| x.to_string()).collect();
        let o: Vec<&str> = o.iter().map(|x| x.as_str()).collect();
        run(text, &o)
    };
    let (m, modal) = with("modal", &[]);
    assert_eq!(modal.stats.method, "modal");
    let (_, exact) = with("exact", &[]);
    let (_, ode) = with(
        "dopri54",
        &["simulation.rtol=1e-11", "simulation.atol=1e-14"],
    );
    assert_eq!(modal.time, exact.time);
    let (e_exact, c_exact) = worst_difference(&m, &modal, &exact);
    let (e_ode, c_ode) = worst_difference(&m, &modal, &ode);
    println!("modal vs exact: {e_exact:.3e} ({c_exact}); vs dopri54: {e_ode:.3e} ({c_ode})");
    (e_exact, e_ode)
}

#[test]
fn quarter_car_on_a_polynomial_profile_under_constant_acceleration() {
    // 5 m/s accelerating at 2 m/s² over a cubic profile (a few cm over 50 m),
    // from t = 0 and from a later start (the motion re-expanded about it)
    for start in ["simulation.t_start_s=0.0", "simulation.t_start_s=1.5"] {
        let (e_exact, e_ode) = modal_vs_marching(
            &example("quarter_car_harmonic.toml"),
            &[
                "paths.road.profile=[{kind=\"polynomial\", coefficients=[0.01, 0.004, -2e-4, 3e-6]}]",
                "motion.coefficients=[0.0, 5.0, 1.0]",
                start,
                "simulation.t_end_s=5.0",
                "simulation.output_step_s=0.002",
            ],
        );
        // dopri54 at rtol 1e-11 solves the same (linear) model: agreement to
        // its tolerance; `exact`'s cubic hold of this smooth input (degree 6
        // in time) is fourth order: its error here is below 1e-9
        assert!(e_ode < 1e-8, "modal vs dopri54 {e_ode:e}");
        assert!(e_exact < 1e-9, "modal vs exact {e_exact:e}");
    }
}

const TWO_AXLE_PROFILE: &str = "paths.rail.profile=[\
{kind=\"harmonic\", amplitude_m=0.002, wavelength_m=7.0, phase_rad=0.3},\
{kind=\"fourier\", period_m=18.0, mean_m=0.001, cos_m=[0.0005, -0.0002], sin_m=[0.0003, 0.0001]},\
{kind=\"polynomial\", coefficients=[0.0, 2e-4]}]";

#[test]
fn two_axle_vehicle_on_a_harmonic_profile_at_constant_speed() {
    // rigid wheelsets on effective track masses: the profile acceleration
    // enters (B₂ ≠ 0), two wheels see the same path 10 m apart
    let (e_exact, e_ode) = modal_vs_marching(
        &example("two_axle_dipped_joints.toml"),
        &[
            TWO_AXLE_PROFILE,
            "motion.coefficients=[3.0, 20.0]",
            "simulation.t_end_s=2.0",
            "simulation.output_step_s=0.0005",
        ],
    );
    assert!(e_ode < 1e-8, "modal vs dopri54 {e_ode:e}");
    assert!(e_exact < 1e-4, "modal vs exact {e_exact:e}");
}

#[test]
fn two_axle_vehicle_on_a_harmonic_profile_under_constant_acceleration() {
    // 10 m/s accelerating at 3 m/s²: the harmonics' chirp convolutions
    // (Faddeeva) and the rates by parts
    let (e_exact, e_ode) = modal_vs_marching(
        &example("two_axle_dipped_joints.toml"),
        &[
            TWO_AXLE_PROFILE,
            "motion.coefficients=[-4.0, 10.0, 1.5]",
            "simulation.t_end_s=2.0",
            "simulation.output_step_s=0.0005",
        ],
    );
    assert!(e_ode < 1e-8, "modal vs dopri54 {e_ode:e}");
    assert!(e_exact < 1e-4, "modal vs exact {e_exact:e}");
}

#[test]
fn start_from_unloaded_springs() {
    // `start = "zero"`: linearised about a state that is not an equilibrium,
    // the unbalanced weight enters as the operating point's state rate
    let (e_exact, e_ode) = modal_vs_marching(
        &example("quarter_car_harmonic.toml"),
        &[
            "simulation.start=\"zero\"",
            "simulation.t_end_s=2.0",
            "simulation.output_step_s=0.001",
        ],
    );
    assert!(e_ode < 1e-8, "modal vs dopri54 {e_ode:e}");
    assert!(e_exact < 1e-4, "modal vs exact {e_exact:e}");
}

#[test]
fn sink_rate_at_touch_down() {
    // a quarter car meeting the road with both masses sinking at 0.5 m/s,
    // braking at 1.5 m/s² over a harmonic road
    for motion in [
        "motion.coefficients=[0.0, 20.0]",
        "motion.coefficients=[0.0, 20.0, -0.75]",
    ] {
        let (e_exact, e_ode) = modal_vs_marching(
            &example("quarter_car_harmonic.toml"),
            &[
                motion,
                "simulation.initial_velocities={\"body.z\"=-0.5, \"wheel.z\"=-0.5}",
                "simulation.t_end_s=3.0",
                "simulation.output_step_s=0.001",
            ],
        );
        assert!(e_ode < 1e-8, "modal vs dopri54 {e_ode:e}");
        assert!(e_exact < 1e-4, "modal vs exact {e_exact:e}");
    }
}

// ---------------------------------------------------------------- variance

#[test]
fn modal_variance_matches_the_pseudo_excitation_method() {
    // a quarter car at 20 m/s starting at rest in equilibrium on an ISO
    // class-B road; PEM integrates the same model by FOH on the output grid
    // with a trapezoidal frequency sum
    let l = load_with(
        &example("quarter_car_harmonic.toml"),
        &[
            "paths.road.profile=[]",
            "paths.road.roughness={model=\"iso8608_class\", class=\"B\"}",
            "simulation.t_end_s=2.0",
            "simulation.output_step_s=0.001",
        ],
    );
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 20.0, 0.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
    let modal =
        trackdyn::random::modal::modal_variance(&m, &lin, &time, &Default::default()).unwrap();
    let pem = trackdyn::random::pem::pem_variance(&m, &lin, &time, 3000).unwrap();
    let names: Vec<String> = m.channels.iter().map(|c| c.name.clone()).collect();
    println!(
        "quarter car ({} panels, estimated errors {:?}): modal vs pem",
        modal.panels, modal.error_estimate
    );
    let d = variance_difference(&names, &modal.variance, &pem);
    assert!(d < 0.01, "modal vs pem {d:e}");
    // the static start on the random profile: the body rides the profile
    // rigidly at t = 0, so its variance is the roughness variance in the band
    let body = names.iter().position(|n| n == "body.z").unwrap();
    let road = names.iter().position(|n| n == "tyre.profile").unwrap();
    assert!(
        (modal.variance[body][0] - modal.variance[road][0]).abs() < 1e-6 * modal.variance[road][0]
    );
    // and the variance grows from there to the stationary one
    let st = trackdyn::random::spectral::stationary_response(&m, &lin, 20.0).unwrap();
    let acc = names.iter().position(|n| n == "body.acceleration").unwrap();
    let late = modal.variance[acc][time.len() - 1];
    println!(
        "body acceleration: late {late:.5e}, stationary {:.5e}",
        st.variance[acc]
    );
    assert!((late - st.variance[acc]).abs() < 0.02 * st.variance[acc]);
}

/// Relative worst difference of two `[channel][time]` variance tables,
/// against each channel's largest value in `b`.
fn variance_difference(names: &[String], a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let mut worst = 0.0f64;
    for (c, name) in names.iter().enumerate() {
        let vmax = b[c].iter().copied().fold(0.0, f64::max);
        if vmax == 0.0 {
            continue;
        }
        let d = a[c]
            .iter()
            .zip(&b[c])
            .map(|(x, y)| (x - y).abs() / vmax)
            .fold(0.0, f64::max);
        println!("  {name}: {d:.2e}");
        worst = worst.max(d);
    }
    worst
}

#[test]
fn modal_variance_of_a_two_axle_vehicle_on_two_rough_rails() {
    // the rear wheelset on its own rail; both rails rough (ISO class A);
    // the front wheelset's lag of 10 m matters when the rails are identical
    let text = example("two_axle_dipped_joints.toml")
        .replace("name = \"w2\"\npath = \"rail\"", "name = \"w2\"\npath = \"rail2\"")
        + "\n[[paths]]\nname = \"rail2\"\n\
           track = { kind = \"discrete_masses\", mass_kg = 400.0, stiffness_n_per_m = 1.0e8, damping_n_s_per_m = 1.0e5 }\n\
           roughness = { model = \"iso8608_class\", class = \"A\" }\n";
    let mut results = vec![];
    for coherence in ["independent", "identical"] {
        let co = format!("random.coherence={{kind=\"{coherence}\"}}");
        let l = load_with(
            &text,
            &[
                "paths.rail.profile=[]",
                "paths.rail.roughness={model=\"iso8608_class\", class=\"A\"}",
                &co,
                "simulation.t_end_s=0.5",
                "simulation.output_step_s=0.0005",
            ],
        );
        let m = l.build().unwrap();
        let eq = trackdyn::statics::steady_state(&m, &[0.0, 0.0], 20.0, 0.0).unwrap();
        let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
        let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
        let modal =
            trackdyn::random::modal::modal_variance(&m, &lin, &time, &Default::default()).unwrap();
        let pem = trackdyn::random::pem::pem_variance(&m, &lin, &time, 1500).unwrap();
        let names: Vec<String> = m.channels.iter().map(|c| c.name.clone()).collect();
        println!("{coherence} rails ({} panels): modal vs pem", modal.panels);
        let d = variance_difference(&names, &modal.variance, &pem);
        assert!(d < 0.01, "{coherence}: modal vs pem {d:e}");
        results.push((names, modal.variance));
    }
    // identical rails: the front contact force variance differs from the
    // independent case only through the correlation with the rear input
    let (names, ind) = &results[0];
    let (_, idn) = &results[1];
    let c = names.iter().position(|n| n == "body.pitch").unwrap();
    let last = ind[c].len() - 1;
    assert!(
        (ind[c][last] - idn[c][last]).abs() > 0.05 * ind[c][last],
        "pitch variance should depend on the coherence: {} vs {}",
        ind[c][last],
        idn[c][last]
    );
}

/// Worst difference of two variance tables, each value against
/// `rel · |b| + abs · (the channel's largest |b|)`, as a ratio (≤ 1 passes).
fn pointwise_ratio(a: &[Vec<f64>], b: &[Vec<f64>], rel: f64, abs: f64) -> f64 {
    let mut worst = 0.0f64;
    for (ac, bc) in a.iter().zip(b) {
        let vmax = bc.iter().copied().fold(0.0, f64::max);
        for (x, y) in ac.iter().zip(bc) {
            let tol = rel * y.abs() + abs * vmax;
            if tol > 0.0 {
                worst = worst.max((x - y).abs() / tol);
            } else {
                assert_eq!(x, y);
            }
        }
    }
    worst
}

#[test]
fn the_fourier_final_pass_equals_the_node_by_node_pass() {
    use trackdyn::random::modal::{modal_variance, ModalVarianceOptions};
    let node_by_node = ModalVarianceOptions {
        fourier: false,
        ..Default::default()
    };
    // (a) two path groups (independent rough rails, wheel lags), from rest
    // in equilibrium; (b) a body mode with damping ratio 1e-3, whose
    // resonant frequency nodes the decomposition integrates directly
    let rails = example("two_axle_dipped_joints.toml")
        .replace("name = \"w2\"\npath = \"rail\"", "name = \"w2\"\npath = \"rail2\"")
        + "\n[[paths]]\nname = \"rail2\"\n\
           track = { kind = \"discrete_masses\", mass_kg = 400.0, stiffness_n_per_m = 1.0e8, damping_n_s_per_m = 1.0e5 }\n\
           roughness = { model = \"iso8608_class\", class = \"A\" }\n";
    // each case with its tolerance: relative to the value, and to the
    // channel's largest (the lightly damped mode's stationary variance far
    // exceeds what it reaches in 3 s, and the decomposition's terms are of
    // that size)
    // (label, scenario, overrides, equilibrium positions, absolute tolerance)
    type Case<'a> = (&'a str, String, Vec<&'a str>, Vec<f64>, f64);
    let cases: [Case; 2] = [
        (
            "two rails",
            rails,
            vec![
                "paths.rail.profile=[]",
                "paths.rail.roughness={model=\"iso8608_class\", class=\"A\"}",
                "random.coherence={kind=\"independent\"}",
                "simulation.t_end_s=0.5",
                "simulation.output_step_s=0.0005",
            ],
            vec![0.0, 0.0],
            1e-14,
        ),
        (
            "lightly damped quarter car",
            example("quarter_car_harmonic.toml"),
            vec![
                "paths.road.profile=[]",
                "paths.road.roughness={model=\"iso8608_class\", class=\"B\"}",
                "elements.suspension.damping_n_s_per_m=5.0",
                "simulation.t_end_s=3.0",
                "simulation.output_step_s=0.002",
            ],
            vec![0.0],
            1e-10,
        ),
    ];
    let mut built: Vec<(
        String,
        trackdyn::model::Model,
        trackdyn::linear::LinearModel,
        Vec<f64>,
        f64,
    )> = Vec::new();
    for (label, text, overrides, x0, abs) in cases {
        let l = load_with(&text, &overrides);
        let m = l.build().unwrap();
        let eq = trackdyn::statics::steady_state(&m, &x0, 20.0, 0.0).unwrap();
        let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
        let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
        built.push((label.to_string(), m, lin, time, abs));
    }
    // (c) the aircraft (Model 1) from zero random state, as its presets
    // start: no variance at t = 0, where the decomposition's terms cancel
    // exactly and the leading times are summed node by node
    {
        let o: Vec<String> = ["simulation.t_end_s=4.0", "simulation.output_step_s=0.01"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let l = trackdyn::scenario::Loaded::built_in("aircraft-model1", &o).unwrap();
        let m = l.build().unwrap();
        let mean = trackdyn::time_domain::run(&m, &l.scenario.simulation, &mut |_| {}).unwrap();
        let lin = trackdyn::linear::linearise(&m, &mean.start).unwrap();
        built.push(("aircraft from zero state".into(), m, lin, mean.time, 1e-15));
    }
    for (label, m, lin, time, abs) in built {
        let fast = modal_variance(&m, &lin, &time, &Default::default()).unwrap();
        let slow = modal_variance(&m, &lin, &time, &node_by_node).unwrap();
        assert_eq!(fast.panels, slow.panels);
        // every value, the first small ones from the start at rest included
        let r = pointwise_ratio(&fast.variance, &slow.variance, 1e-8, abs);
        println!(
            "{label}: {} panels, worst {r:.3} of the tolerance",
            fast.panels
        );
        assert!(
            r <= 1.0,
            "{label}: fourier vs node by node, {r} of the tolerance"
        );
        // unequally spaced times take the node-by-node pass
        let mut uneven = time[..time.len() / 4].to_vec();
        uneven[1] *= 0.5;
        let a = modal_variance(&m, &lin, &uneven, &Default::default()).unwrap();
        let b = modal_variance(&m, &lin, &uneven, &node_by_node).unwrap();
        assert_eq!(a.variance, b.variance, "{label}: unequal times");
    }
}

// ------------------------------------------------------ diagonalisation, refusals

#[test]
fn diagonalisation_handles_repeated_roots_and_refuses_jordan_blocks() {
    use nalgebra::DMatrix;
    use trackdyn::random::modal::{diagonalise, MAX_EIGENVECTOR_CONDITION};
    // two identical uncoupled damped oscillators: a semisimple double pair
    let o = [[0.0, 1.0], [-400.0, -4.0]];
    let a = DMatrix::from_fn(
        4,
        4,
        |i, j| if i / 2 == j / 2 { o[i % 2][j % 2] } else { 0.0 },
    );
    let b = diagonalise(&a, MAX_EIGENVECTOR_CONDITION).unwrap();
    assert!(b.residual < 1e-12, "residual {}", b.residual);
    let want = c(-2.0, 396f64.sqrt());
    // unit eigenvectors [1, λ]/√(1+|λ|²) and their conjugates: the Gram
    // matrix [[1, g], [ḡ, 1]] gives cond V = √((1+|g|)/(1−|g|))
    let g = (1.0 + want.conj() * want.conj()).norm() / (1.0 + want.norm_sqr());
    let cond = ((1.0 + g) / (1.0 - g)).sqrt();
    assert!(
        (b.condition - cond).abs() < 1e-8 * cond,
        "condition {} vs {cond}",
        b.condition
    );
    assert_eq!(
        b.eigenvalues
            .iter()
            .filter(|l| (**l - want).norm() < 1e-9)
            .count(),
        2
    );
    // a free mass (double zero root, one eigenvector) cannot be diagonalised
    let jordan = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    match diagonalise(&jordan, MAX_EIGENVECTOR_CONDITION) {
        Err(trackdyn::ModelError::IllConditionedModes { condition, limit }) => {
            assert!(condition > limit, "{condition} vs {limit}")
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

fn modal_error(text: &str, overrides: &[&str]) -> String {
    let mut o = overrides.to_vec();
    o.push("simulation.solver=\"modal\"");
    let l = load_with(text, &o);
    let m = l.build().unwrap_or_else(|e| panic!("{e}"));
    match trackdyn::time_domain::run(&m, &l.scenario.simulation, &mut |_| {}) {
        Ok(_) => panic!("modal accepted {overrides:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn modal_refuses_what_has_no_closed_form() {
    let q = example("quarter_car_harmonic.toml");
    let e = modal_error(
        &q,
        &["motion={kind=\"tabulated_speed\", times_s=[0.0, 5.0], speeds_m_per_s=[10.0, 20.0]}"],
    );
    assert!(e.contains("polynomial motion"), "{e}");
    let e = modal_error(&q, &["motion.coefficients=[0.0, 10.0, 0.0, 0.1]"]);
    assert!(e.contains("degree 3"), "{e}");
    let e = modal_error(
        &q,
        &["paths.road.profile=[{kind=\"points\", x_m=[0.0, 500.0], z_m=[0.0, 0.01]}]"],
    );
    assert!(e.contains("analytic form"), "{e}");
    let e = modal_error(
        &q,
        &["paths.road.track={kind=\"modal_beam\", length_m=200.0, mass_per_length_kg_per_m=3000.0, bending_stiffness_n_m2=1e7, modes=10}"],
    );
    assert!(e.contains("time-varying"), "{e}");
    let e = modal_error(
        &q,
        &[
            "paths.road.roughness={model=\"iso8608_class\", class=\"B\"}",
            "random.realise=true",
            "random.seed=1",
        ],
    );
    assert!(e.contains("random realisation"), "{e}");
    // the variance needs a constant speed
    let l = load_with(
        &q,
        &[
            "paths.road.profile=[]",
            "paths.road.roughness={model=\"iso8608_class\", class=\"B\"}",
            "motion.coefficients=[0.0, 10.0, 1.0]",
        ],
    );
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 10.0, 2.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let e = trackdyn::random::modal::modal_variance(&m, &lin, &[0.0, 1.0], &Default::default())
        .unwrap_err();
    assert!(e.to_string().contains("constant speed"), "{e}");
}

#[test]
fn pem_converges_to_the_modal_variance_as_its_step_squared() {
    // what is left between the modal form and PEM's dense reference
    // propagation is its FOH discretisation: halving its step divides the
    // difference by four. PEM's modal propagation is exact at constant speed
    // for any step: it agrees with the modal form to the quadrature's
    // round-off at both steps.
    use trackdyn::random::pem::{pem_moments_with, PemOptions, PemPropagation};
    let text = example("two_axle_dipped_joints.toml");
    let diff = |dt: &str, propagation: PemPropagation| {
        let st = format!("simulation.output_step_s={dt}");
        let l = load_with(
            &text,
            &[
                "paths.rail.profile=[]",
                "paths.rail.roughness={model=\"iso8608_class\", class=\"A\"}",
                "simulation.t_end_s=0.2",
                &st,
            ],
        );
        let m = l.build().unwrap();
        let eq = trackdyn::statics::steady_state(&m, &[0.0, 0.0], 20.0, 0.0).unwrap();
        let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
        let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
        let modal =
            trackdyn::random::modal::modal_variance(&m, &lin, &time, &Default::default()).unwrap();
        let pem =
            pem_moments_with(&m, &lin, &time, 1500, false, &PemOptions { propagation }).unwrap();
        assert_eq!(pem.propagation, propagation);
        let c = m
            .channels
            .iter()
            .position(|c| c.name == "w1.contact_force")
            .unwrap();
        println!("dt {dt}, {propagation:?}:");
        variance_difference(
            &[m.channels[c].name.clone()],
            &modal.variance[c..=c],
            &pem.variance[c..=c],
        )
    };
    let ratio = diff("0.0005", PemPropagation::Dense) / diff("0.00025", PemPropagation::Dense);
    assert!((3.5..4.5).contains(&ratio), "ratio {ratio}");
    for dt in ["0.0005", "0.00025"] {
        let d = diff(dt, PemPropagation::Modal);
        assert!(d < 1e-6, "modal PEM at {dt} s: {d:e}");
    }
}

#[test]
fn the_seeds_aircraft_runs_by_the_seeds_method() {
    // System A's taxi and landing runs (Model 4: 42 states, three paths with
    // slope + sinusoid mean profiles; the landing with a 1.2 m/s sink rate
    // and 1.5 m/s² braking) solved as the seed does, against FOH marching
    for (name, tol) in [
        ("aircraft-taxi-60", 1e-4),
        ("aircraft-landing-model4", 1e-4),
    ] {
        let mut runs = vec![];
        for solver in ["modal", "exact"] {
            let o = vec![format!("simulation.solver=\"{solver}\"")];
            let l =
                trackdyn::scenario::Loaded::built_in(name, &o).unwrap_or_else(|e| panic!("{e}"));
            let m = l.build().unwrap_or_else(|e| panic!("{e}"));
            let clock = std::time::Instant::now();
            let r = trackdyn::time_domain::run(&m, &l.scenario.simulation, &mut |_| {})
                .unwrap_or_else(|e| panic!("{name} {solver}: {e}"));
            println!(
                "{name} {solver}: {} times in {:?}",
                r.time.len(),
                clock.elapsed()
            );
            runs.push((m, r));
        }
        let (d, c) = worst_difference(&runs[0].0, &runs[0].1, &runs[1].1);
        println!(
            "{name}: modal vs exact {d:.3e} ({c}), {} states",
            runs[0].0.state_len()
        );
        assert!(d < tol, "{name}: {d:e} in {c}");
    }
}
