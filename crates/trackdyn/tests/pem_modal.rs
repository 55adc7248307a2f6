//! The pseudo-excitation method's modal propagation (each frequency line a
//! diagonal complex recurrence with the harmonic input integrated exactly
//! over a step) against the dense reference propagation (the real state by
//! the first-order-hold exact discretisation with substeps, real and
//! imaginary parts as two runs), and the covariance propagation's
//! stationary/transient split against the algebraic stationary solution.
//!
//! The reference carries the first-order hold's amplitude error, at most
//! `(ωh)²/8` ≈ 0.5 % for its 0.2 rad substeps; the modal path none at
//! constant speed. Both sum the same adaptive quadrature (1 % of each
//! channel's largest variance), so they must agree to 1 % of that scale.

mod common;
use common::*;
use trackdyn::random::lyapunov::{self, CovarianceOptions};
use trackdyn::random::pem::{pem_moments_with, PemOptions, PemPropagation};

fn quarter_car(extra: &[&str]) -> trackdyn::scenario::Loaded {
    let mut o = vec![
        "paths.road.profile=[]",
        "paths.road.roughness={model=\"exponential\", sigma_m=0.005, corr_length_m=8.0}",
        "wheels.tyre.damping_n_s_per_m=0.0",
        "simulation.t_end_s=1.5",
        "simulation.output_step_s=0.01",
        "simulation.solver=\"exact\"",
    ];
    o.extend_from_slice(extra);
    load_with(&example("quarter_car_harmonic.toml"), &o)
}

/// Largest difference of two `[channel][time]` histories relative to each
/// channel's largest value.
fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs() / scale.max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn compare(l: &trackdyn::scenario::Loaded, v0: f64, acc: f64) -> (f64, f64, usize) {
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], v0, acc).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
    let run =
        |p| pem_moments_with(&m, &lin, &time, 300, true, &PemOptions { propagation: p }).unwrap();
    let fast = run(PemPropagation::Modal);
    let slow = run(PemPropagation::Dense);
    assert_eq!(fast.propagation, PemPropagation::Modal);
    assert_eq!(slow.propagation, PemPropagation::Dense);
    // the quarter car's eigenvalues are all non-zero and distinct
    assert!(fast
        .variance
        .iter()
        .flatten()
        .all(|v| v.is_finite() && *v >= 0.0));
    (
        worst(&fast.variance, &slow.variance),
        worst(&fast.rate_variance, &slow.rate_variance),
        fast.substeps,
    )
}

#[test]
fn modal_lines_equal_the_dense_reference_at_constant_speed() {
    let (var, rate, sub) = compare(
        &quarter_car(&["motion.coefficients=[0.0, 20.0]"]),
        20.0,
        0.0,
    );
    eprintln!("constant speed: variance {var:.3e}, rate variance {rate:.3e}");
    assert_eq!(sub, 1, "constant speed needs no substeps");
    assert!(var < 0.01, "variances differ by {var:e} of their scale");
    assert!(
        rate < 0.01,
        "rate variances differ by {rate:e} of their scale"
    );
}

#[test]
fn modal_lines_equal_the_dense_reference_while_accelerating_from_rest() {
    let (var, rate, sub) = compare(
        &quarter_car(&["motion.coefficients=[0.0, 0.0, 1.0]"]),
        0.0,
        2.0,
    );
    eprintln!("accelerating: variance {var:.3e}, rate variance {rate:.3e}, {sub} substeps");
    assert!(var < 0.01, "variances differ by {var:e} of their scale");
    assert!(
        rate < 0.01,
        "rate variances differ by {rate:e} of their scale"
    );
}

#[test]
fn lyapunov_at_constant_speed_settles_on_the_stationary_solution() {
    // the split P = P∞ + D_k: long after the start the variance is P∞'s,
    // which must be the algebraic solution of A P + P Aᵀ + Q = 0
    let l = quarter_car(&[
        "motion.coefficients=[0.0, 20.0]",
        "simulation.t_end_s=40.0",
        "simulation.output_step_s=0.02",
    ]);
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 20.0, 0.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
    let filters = lyapunov::filters_from_scenario(&m, &l.scenario).unwrap();
    let var = lyapunov::lyapunov_variance(&m, &lin, &filters, &time, &CovarianceOptions::default())
        .unwrap();
    let st = lyapunov::stationary_covariance(&m, &lin, &filters, 20.0).unwrap();
    for (c, v) in var.iter().enumerate() {
        let want = st.variance[c];
        if !want.is_finite() || want == 0.0 {
            continue;
        }
        let got = *v.last().unwrap();
        let rel = (got - want).abs() / want;
        assert!(
            rel < 1e-8,
            "{}: {got:e} at the end vs stationary {want:e}",
            m.channels[c].name
        );
    }
}
