//! Monte Carlo over seeded road realisations: the ensemble variance of a
//! quarter car at constant speed equals the stationary spectral variance
//! within the ensemble's 99 % band once the start transient has died out,
//! and the ensemble is identical on 1 and 2 threads.

mod common;
use common::*;

fn scenario() -> trackdyn::scenario::Loaded {
    load_with(
        &example("quarter_car_harmonic.toml"),
        &[
            "paths.road.profile=[]",
            "paths.road.roughness={model=\"iso8608_class\", class=\"B\"}",
            "simulation.t_end_s=3.0",
            "simulation.output_step_s=0.002",
            "simulation.solver=\"exact\"",
            "random.seed=3",
        ],
    )
}

#[test]
fn ensemble_variance_matches_the_spectral_variance() {
    let l = scenario();
    let e = trackdyn::random::montecarlo::run(&l, 400, &mut |_, _| {}).unwrap();
    assert_eq!(e.count, 400);
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 20.0, 0.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let st = trackdyn::random::spectral::stationary_response(&m, &lin, 20.0).unwrap();
    let last = e.time.len() - 1;
    for c in [
        "body.acceleration",
        "tyre.contact_force",
        "suspension.travel",
    ] {
        let i = m.channels.iter().position(|x| x.name == c).unwrap();
        let (lo, hi) = e.variance_interval(i, last, 2.576);
        let s = st.variance[i];
        assert!(
            lo <= s && s <= hi,
            "{c}: spectral {s:e} outside the 99 % band [{lo:e}, {hi:e}]"
        );
        // the mean of a zero-mean roughness response stays in its band too
        let half = e.mean_half_width(i, last, 2.576);
        assert!(
            (e.mean[i][last] - lin.y0[i]).abs() <= half,
            "{c}: mean off by more than {half:e}"
        );
    }
}

#[test]
fn ensemble_does_not_depend_on_the_thread_count() {
    let l = scenario();
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| trackdyn::random::montecarlo::run(&l, 9, &mut |_, _| {}).unwrap())
    };
    let a = run_on(1);
    let b = run_on(2);
    assert_eq!(a.mean, b.mean);
    assert_eq!(a.m2, b.m2);
}

#[test]
fn pem_variance_agrees_with_monte_carlo_while_accelerating_from_rest() {
    // A quarter car accelerating from rest at 2 m/s² over an ISO class-B
    // road: the pseudo-excitation variances lie inside the Monte Carlo 99 %
    // bands (Bonferroni over the 10 times compared: z = 3.29), and at
    // constant speed PEM tends to the stationary spectral variance.
    let text = example("quarter_car_harmonic.toml");
    let o = [
        "paths.road.profile=[]",
        "paths.road.roughness={model=\"iso8608_class\", class=\"B\"}",
        "motion.coefficients=[0.0, 0.0, 1.0]",
        "simulation.t_end_s=5.0",
        "simulation.output_step_s=0.005",
        "simulation.solver=\"exact\"",
        "random.seed=21",
    ];
    let l = load_with(&text, &o);
    let e = trackdyn::random::montecarlo::run(&l, 400, &mut |_, _| {}).unwrap();
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 0.0, 2.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let pem = trackdyn::random::pem::pem_variance(&m, &lin, &e.time, 600).unwrap();
    let z = 3.29;
    for c in [
        "body.acceleration",
        "suspension.travel",
        "tyre.contact_force",
    ] {
        let i = m.channels.iter().position(|x| x.name == c).unwrap();
        for k in (1..=10).map(|j| j * (e.time.len() - 1) / 10) {
            let (lo, hi) = e.variance_interval(i, k, z);
            assert!(
                lo <= pem[i][k] && pem[i][k] <= hi,
                "{c} at t = {}: PEM {:e} outside MC [{lo:e}, {hi:e}]",
                e.time[k],
                pem[i][k]
            );
        }
    }
    // constant speed: PEM's late variance equals the stationary one
    let o2 = [
        o[0],
        o[1],
        "simulation.t_end_s=6.0",
        "simulation.output_step_s=0.002",
        o[5],
    ];
    let l2 = load_with(&text, &o2);
    let m2 = l2.build().unwrap();
    let eq2 = trackdyn::statics::steady_state(&m2, &[0.0], 20.0, 0.0).unwrap();
    let lin2 = trackdyn::linear::linearise(&m2, &eq2).unwrap();
    let time = trackdyn::time_domain::output_grid(&l2.scenario.simulation);
    let pem2 = trackdyn::random::pem::pem_variance(&m2, &lin2, &time, 2000).unwrap();
    let st = trackdyn::random::spectral::stationary_response(&m2, &lin2, 20.0).unwrap();
    let i = m2
        .channels
        .iter()
        .position(|x| x.name == "body.acceleration")
        .unwrap();
    let late = pem2[i][time.len() - 1];
    assert!(
        (late - st.variance[i]).abs() < 0.02 * st.variance[i],
        "PEM {late:e} vs stationary {:e}",
        st.variance[i]
    );
}

/// The reference realisation: the scenario rebuilt with `random.stream = k`
/// and run, as the ensemble computed it before models were re-realised in
/// place.
fn rebuilt_realisation(l: &trackdyn::scenario::Loaded, k: u64) -> trackdyn::time_domain::RunResult {
    let mut sc = l.scenario.clone();
    sc.random.realise = true;
    sc.random.stream = k;
    let model = trackdyn::scenario::build::build(&sc, &l.base_dir).unwrap();
    trackdyn::time_domain::run(&model, &sc.simulation, &mut |_| {}).unwrap()
}

/// The ensemble of `n` rebuilt realisations pushed in order.
fn rebuilt_ensemble(
    l: &trackdyn::scenario::Loaded,
    n: u64,
) -> trackdyn::random::montecarlo::Ensemble {
    let mut e: Option<trackdyn::random::montecarlo::Ensemble> = None;
    for k in 0..n {
        let r = rebuilt_realisation(l, k);
        let e = e.get_or_insert_with(|| {
            trackdyn::random::montecarlo::Ensemble::new(r.time.clone(), r.values.len()).unwrap()
        });
        e.push(&r.values).unwrap();
    }
    e.unwrap()
}

fn assert_same_ensemble(
    a: &trackdyn::random::montecarlo::Ensemble,
    b: &trackdyn::random::montecarlo::Ensemble,
) {
    assert_eq!(a.count, b.count);
    let bits =
        |x: &Vec<Vec<f64>>| -> Vec<u64> { x.iter().flatten().map(|v| v.to_bits()).collect() };
    for (name, x, y) in [
        ("mean", &a.mean, &b.mean),
        ("m2", &a.m2, &b.m2),
        ("rate_mean", &a.rate_mean, &b.rate_mean),
        ("rate_m2", &a.rate_m2, &b.rate_m2),
        ("cross_m2", &a.cross_m2, &b.cross_m2),
    ] {
        assert!(bits(x) == bits(y), "{name} differs");
    }
}

#[test]
fn models_re_realised_in_place_give_the_rebuilt_ensemble_bit_for_bit() {
    // the quarter car on a rough road (static start on each realisation)
    // and the aircraft take-off (flexible wings: beam modes, zero-state
    // start on the mean runway), realisations served in a different order
    // than built, on 1 and 2 threads
    let aircraft = trackdyn::scenario::Loaded::built_in(
        "aircraft-takeoff-2.0",
        &[
            "simulation.t_end_s=0.6".into(),
            "simulation.output_step_s=0.01".into(),
        ],
    )
    .unwrap();
    for l in [scenario(), aircraft] {
        let reference = rebuilt_ensemble(&l, 5);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let e =
                pool.install(|| trackdyn::random::montecarlo::run(&l, 5, &mut |_, _| {}).unwrap());
            assert_same_ensemble(&e, &reference);
        }
        // one model serving realisations out of order
        let realiser = trackdyn::random::montecarlo::Realiser::new(&l);
        for k in [3u64, 0, 4, 1] {
            let r = realiser.realisation(k).unwrap();
            let want = rebuilt_realisation(&l, k);
            assert_eq!(r.time, want.time);
            for (x, y) in r.values.iter().zip(&want.values) {
                assert!(
                    x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{}: realisation {k} differs from the rebuilt one",
                    l.file
                );
            }
        }
    }
}

#[test]
fn a_batch_merges_as_its_realisations_pushed_one_by_one() {
    let l = scenario();
    let runs: Vec<_> = (0..4).map(|k| rebuilt_realisation(&l, k)).collect();
    let mut one =
        trackdyn::random::montecarlo::Ensemble::new(runs[0].time.clone(), runs[0].values.len())
            .unwrap();
    for r in &runs {
        one.push(&r.values).unwrap();
    }
    let mut batch =
        trackdyn::random::montecarlo::Ensemble::new(runs[0].time.clone(), runs[0].values.len())
            .unwrap();
    let v: Vec<&[Vec<f64>]> = runs.iter().map(|r| r.values.as_slice()).collect();
    batch.push_batch(&v[..1]).unwrap();
    batch.push_batch(&v[1..]).unwrap();
    assert_same_ensemble(&one, &batch);
    // a realisation of the wrong shape is refused, naming its number
    let short = vec![vec![0.0; 3]; runs[0].values.len()];
    let err = batch.push(&short).unwrap_err().to_string();
    assert!(
        err.contains("realisation 5") && err.contains("output times"),
        "{err}"
    );
}
