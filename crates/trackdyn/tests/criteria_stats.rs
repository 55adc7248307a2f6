//! A symmetric limit against a channel's statistics over a run
//! (`analysis::criteria`): Rice's non-stationary crossing rate with
//! Poisson exceedances, from PEM and Monte Carlo moments.
//!
//! - constant moments give the stationary closed form
//!   (`design::criteria::gaussian_exceedance_probability`);
//! - a quarter car at constant speed, PEM from zero state: after the
//!   transient the rate of exceedances of the body's position is the
//!   stationary spectral response's (σ and ν₀ of `analysis::spectral`), so
//!   the expected count over the last 1.5 s matches its closed form within
//!   2 %;
//! - the narrow-band fatigue along that run has the stationary closed
//!   form `ν₀ T (2√2 σ)^m Γ(1 + m/2)` within 2 %;
//! - Monte Carlo moments (200 realisations) give the PEM count within 10 %;
//! - methods without rate moments and bad limits are clear errors.

mod common;
use common::*;
use trackdyn::analysis::criteria::{channel_moments, limit_exceedance, ChannelMoments};
use trackdyn::analysis::stats::{stats, LinearMethod, Method, StatsOptions};
use trackdyn::analysis::{Cancel, NoProgress};
use trackdyn::design::criteria::gaussian_exceedance_probability;
use trackdyn::scenario::Loaded;

fn scenario() -> Loaded {
    load_with(
        &example("quarter_car_harmonic.toml"),
        &[
            "paths.road.profile=[]",
            "paths.road.roughness={model=\"exponential\", sigma_m=0.005, corr_length_m=8.0}",
            "wheels.tyre.damping_n_s_per_m=0.0",
            "simulation.t_end_s=4.0",
            "simulation.output_step_s=0.01",
            "simulation.solver=\"exact\"",
            "random.seed=3",
            "random.realisation_dx_m=0.01",
            "random.start=\"zero_state\"",
        ],
    )
}

fn opts(method: Method) -> StatsOptions {
    StatsOptions {
        method,
        between: None,
        skip_s: 0.0,
    }
}

#[test]
fn constant_moments_give_the_stationary_closed_form() {
    let n = 401;
    let time: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
    let (mu, sigma, nu0) = (0.3, 1.2, 2.5);
    let rate_std = std::f64::consts::TAU * nu0 * sigma;
    let m = ChannelMoments {
        time,
        mean: vec![mu; n],
        var: vec![sigma * sigma; n],
        rate_var: vec![rate_std * rate_std; n],
        cov: vec![0.0; n],
    };
    for limit in [1.0, 2.5, 4.0] {
        let e = limit_exceedance(&m, limit).unwrap();
        let p = gaussian_exceedance_probability(mu, sigma, nu0, 4.0, limit).unwrap();
        assert!(
            (e.probability - p).abs() < 1e-12,
            "{limit}: {} {p}",
            e.probability
        );
        assert!((e.std_over_limit - sigma / limit).abs() < 1e-15);
        assert!((e.mean_over_limit - mu / limit).abs() < 1e-15);
    }
    assert!(limit_exceedance(&m, 0.0)
        .unwrap_err()
        .to_string()
        .contains("limit"));
    assert!(limit_exceedance(&m, f64::NAN).is_err());
}

#[test]
fn pem_crosses_at_the_stationary_rate_and_monte_carlo_agrees() {
    let l = scenario();
    let pem = stats(
        &l,
        &opts(Method::Linear(LinearMethod::Pem)),
        &NoProgress,
        Cancel::NEVER,
    )
    .unwrap();
    let sp = trackdyn::analysis::spectral::spectral(&l).unwrap();
    let c = sp
        .model
        .channels
        .iter()
        .position(|c| c.name == "body.z")
        .unwrap();
    let (sigma, nu0) = (
        sp.channels[c].std,
        sp.channels[c].zero_upcrossing_rate_hz.unwrap(),
    );
    // the last 1.5 s: the start's memory (e^{-2ζωt}, ζω ≈ 1.9 s⁻¹) is gone
    let first = 250;
    // about the static position (the limit is about zero; the body's
    // position has its static sag as its mean)
    let about_static = |mut m: ChannelMoments| {
        m.mean
            .iter_mut()
            .for_each(|v| *v -= sp.channels[c].stationary);
        m
    };
    let m = about_static(channel_moments(&pem, c, first).unwrap());
    assert!((m.time[0] - 2.5).abs() < 1e-9, "{}", m.time[0]);
    for k in [1.0, 2.0] {
        let e = limit_exceedance(&m, k * sigma).unwrap();
        let expected = 2.0 * nu0 * 1.5 * (-(k * k) / 2.0).exp();
        assert!(
            (e.expected_exceedances / expected - 1.0).abs() < 0.02,
            "{k}σ: {} against {expected}",
            e.expected_exceedances
        );
    }
    // Narrow-band fatigue along the run: after the transient its damage
    // rate is the stationary response's, ν₀ E[S^m] with Rayleigh ranges of
    // scale 2σ: E[S^m] = (2√2 σ)^m Γ(1 + m/2)
    let fo = trackdyn::analysis::fatigue::FatigueOptions {
        m: 4.0,
        n_ref: 1.0,
        gate: 0.0,
        curve: None,
    };
    let nb = trackdyn::analysis::fatigue::narrow_band_along(&m, &fo).unwrap();
    let closed = 1.5 * nu0 * (2.0 * 2f64.sqrt() * sigma).powi(4) * 2.0; // Γ(3) = 2
    assert!(
        (nb.sum_n_s_m / closed - 1.0).abs() < 0.02,
        "narrow-band {} against {closed}",
        nb.sum_n_s_m
    );
    // Monte Carlo moments of 200 realisations, from 0.5 s (both from zero
    // state): the count at 1.5σ within 10 %
    let mc = stats(
        &l,
        &opts(Method::MonteCarlo { realisations: 200 }),
        &NoProgress,
        Cancel::NEVER,
    )
    .unwrap();
    let from = 50;
    let limit = 1.5 * sigma;
    let ep = limit_exceedance(
        &about_static(channel_moments(&pem, c, from).unwrap()),
        limit,
    )
    .unwrap();
    let em =
        limit_exceedance(&about_static(channel_moments(&mc, c, from).unwrap()), limit).unwrap();
    assert!(
        (em.expected_exceedances / ep.expected_exceedances - 1.0).abs() < 0.10,
        "Monte Carlo {} against PEM {}",
        em.expected_exceedances,
        ep.expected_exceedances
    );
    assert!(ep.expected_exceedances > 1.0, "{}", ep.expected_exceedances);
}

#[test]
fn methods_without_rate_moments_are_refused_by_name() {
    let l = scenario();
    let s = stats(
        &l,
        &opts(Method::Linear(LinearMethod::Lyapunov)),
        &NoProgress,
        Cancel::NEVER,
    )
    .unwrap();
    let e = channel_moments(&s, 1, 0).unwrap_err().to_string();
    assert!(e.contains("rate moments") && e.contains("pem"), "{e}");
}
