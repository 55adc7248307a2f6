//! Fatigue of scenarios (`analysis::fatigue`): one run, an ensemble of
//! roughness realisations, and a sweep of fatigue points.
//!
//! A quarter car (the `quarter_car_harmonic.toml` example) at 20 m/s over an
//! exponential road (σ = 5 mm, L = 8 m), 4 s, exact discretisation. Checked:
//! - realisation k of the ensemble counts exactly what a lone run of stream
//!   k counts (an independent path: scenario override, `analysis::run`,
//!   rainflow of its history);
//! - the ensemble is the same on 1 and 2 threads;
//! - the expected collective's range is `((1/N) Σ S_eq,k^m)^(1/m)` and its
//!   interval the Student-t one, against closed forms;
//! - a sweep's fatigue columns equal the lone run's numbers;
//! - bad options and a scenario without roughness are clear errors.

mod common;
use common::*;
use trackdyn::analysis::fatigue::{self, FatigueOptions};
use trackdyn::analysis::{run, Cancel, NoProgress};
use trackdyn::design::fatigue::sn::{BelowKnee, SnCurve};
use trackdyn::scenario::Loaded;

fn scenario(extra: &[&str]) -> Loaded {
    let mut o = vec![
        "paths.road.profile=[]",
        "paths.road.roughness={model=\"exponential\", sigma_m=0.005, corr_length_m=8.0}",
        "simulation.t_end_s=4.0",
        "simulation.output_step_s=0.005",
        "simulation.solver=\"exact\"",
        "random.seed=5",
        "random.realisation_dx_m=0.01",
    ];
    o.extend_from_slice(extra);
    load_with(&example("quarter_car_harmonic.toml"), &o)
}

fn options() -> FatigueOptions {
    FatigueOptions {
        m: 4.0,
        n_ref: 1.0e6,
        gate: 0.0,
        curve: Some(SnCurve::new(4.0, 200.0, 2.0e6, BelowKnee::Haibach).unwrap()),
    }
}

const CHANNELS: [&str; 2] = ["tyre.contact_force", "suspension.travel"];

fn wanted() -> Vec<String> {
    CHANNELS.iter().map(|s| s.to_string()).collect()
}

#[test]
fn each_realisation_counts_what_a_lone_run_of_its_stream_counts() {
    let l = scenario(&[]);
    let o = options();
    let skip = 0.5;
    let e = fatigue::ensemble(&l, 3, &wanted(), skip, &o, &NoProgress, Cancel::NEVER).unwrap();
    assert_eq!(e.realisations(), 3);
    assert_eq!(e.names, wanted());
    assert!((e.distance_m.unwrap() - 20.0 * 3.5).abs() < 1e-9);
    for k in 0..3 {
        let s = format!("random.stream={k}");
        let lone = scenario(&["random.realise=true", s.as_str()]);
        let r = run::run(
            &lone,
            &run::RunOptions { skip_s: skip },
            &NoProgress,
            Cancel::NEVER,
        )
        .unwrap();
        for (c, name) in CHANNELS.iter().enumerate() {
            let i = r
                .model
                .channels
                .iter()
                .position(|ch| ch.name == *name)
                .unwrap();
            let f = fatigue::channel_fatigue(&r.result.values[i][r.first..], None, &o).unwrap();
            let got = e.per_realisation[c][k];
            assert_eq!(got.del, f.del, "{name} realisation {k}");
            assert_eq!(got.count, f.count);
            assert_eq!(got.max_range, f.max_range);
            assert_eq!(got.damage, f.damage);
            assert!(f.count > 10.0, "{name}: a random history has many cycles");
        }
    }
    // different streams are different roughness
    assert_ne!(e.per_realisation[0][0].del, e.per_realisation[0][1].del);
}

#[test]
fn the_ensemble_does_not_depend_on_the_thread_count() {
    let l = scenario(&[]);
    let o = options();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                fatigue::ensemble(&l, 5, &wanted(), 0.0, &o, &NoProgress, Cancel::NEVER).unwrap()
            })
    };
    let (a, b) = (on(1), on(2));
    assert_eq!(a.per_realisation, b.per_realisation);
}

#[test]
fn the_expected_collective_and_its_interval_follow_their_closed_forms() {
    let l = scenario(&[]);
    let o = options();
    let e = fatigue::ensemble(&l, 4, &wanted(), 0.0, &o, &NoProgress, Cancel::NEVER).unwrap();
    for c in 0..2 {
        let p: Vec<f64> = e.per_realisation[c].iter().map(|r| r.del.powi(4)).collect();
        let mean = p.iter().sum::<f64>() / 4.0;
        let f = e.fleet_del(c, 0.95);
        assert!((f.mean - mean.powf(0.25)).abs() <= 1e-12 * f.mean);
        // Student t, 3 degrees of freedom, 97.5 %: 3.182446305284263
        let sd = (p.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
        let h = 3.182446305284263 * sd / 2.0;
        assert!((f.high - (mean + h).powf(0.25)).abs() <= 1e-9 * f.high);
        assert!((f.low - (mean - h).max(0.0).powf(0.25)).abs() <= 1e-9 * f.high);
        // the mean damage is the mean of the realisations' damages, and a
        // single-slope curve's damage is S_eq^m N_ref / (N_k S_k^m) above the knee
        let d = e.mean_damage(c, 0.95).unwrap();
        let dm: f64 = e.per_realisation[c]
            .iter()
            .map(|r| r.damage.unwrap())
            .sum::<f64>()
            / 4.0;
        assert!((d.mean - dm).abs() <= 1e-12 * dm.max(1e-300));
        let per = e.fleet_del_per_1000_km(c, 0.95).unwrap();
        let factor = (1.0e6 / e.distance_m.unwrap()).powf(0.25);
        assert!((per.mean - f.mean * factor).abs() <= 1e-12 * per.mean);
    }
    // two values: t(0.975, 1) = 12.706204736174698
    let i = fatigue::mean_interval(&[1.0, 3.0], 0.95);
    assert_eq!(i.mean, 2.0);
    assert!((i.high - (2.0 + 12.706204736174698 * 2f64.sqrt() / 2f64.sqrt())).abs() < 1e-9);
    assert!(fatigue::mean_interval(&[1.0], 0.95).low.is_nan());
}

#[test]
fn a_fatigue_sweep_gives_the_lone_runs_numbers() {
    use trackdyn::analysis::sweep::{design::Design, PointAnalysis, SweepOptions, SweepSpec};
    let base = scenario(&["random.realise=true"]);
    let o = FatigueOptions {
        curve: None,
        ..options()
    };
    let spec = SweepSpec::parse(
        &["elements.suspension.damping_n_s_per_m=[800.0, 2400.0]".to_string()],
        &[],
        Design::Grid,
    )
    .unwrap();
    let points = spec.plan(&base).unwrap();
    let opts = SweepOptions {
        analysis: PointAnalysis::Fatigue(o),
        channels: vec!["tyre.contact_force".into()],
        skip_s: 0.25,
        keep_series: false,
    };
    let mut dels = Vec::new();
    for p in &points {
        let r = trackdyn::analysis::sweep::run_point(&base, p, &opts);
        assert!(r.error.is_empty(), "{}", r.error);
        let get = |n: &str| {
            r.metrics
                .iter()
                .find(|m| m.name == n)
                .and_then(|m| match m.value {
                    trackdyn::analysis::sweep::Cell::Float(x) => Some(x),
                    _ => None,
                })
                .unwrap_or_else(|| panic!("no {n}"))
        };
        let c = format!("elements.suspension.damping_n_s_per_m={}", p.parameters[0]);
        let lone = scenario(&["random.realise=true", c.as_str()]);
        let run = run::run(
            &lone,
            &run::RunOptions { skip_s: 0.25 },
            &NoProgress,
            Cancel::NEVER,
        )
        .unwrap();
        let i = run
            .model
            .channels
            .iter()
            .position(|ch| ch.name == "tyre.contact_force")
            .unwrap();
        let d = 20.0 * 3.75;
        let f = fatigue::channel_fatigue(&run.result.values[i][run.first..], Some(d), &o).unwrap();
        assert_eq!(get("tyre.contact_force.del"), f.del);
        assert_eq!(get("tyre.contact_force.cycles"), f.count);
        assert_eq!(get("tyre.contact_force.max_range"), f.max_range);
        let per = get("tyre.contact_force.del_per_1000_km");
        assert!((per - f.del_per_1000_km.unwrap()).abs() <= 1e-9 * per);
        assert!(r
            .metrics
            .iter()
            .all(|m| m.name != "tyre.contact_force.damage"));
        dels.push(f.del);
    }
    // the damping changes the tyre force's collective
    assert!((dels[0] - dels[1]).abs() > 1e-3 * dels[0]);
}

#[test]
fn bad_options_and_a_smooth_track_are_clear_errors() {
    let l = scenario(&[]);
    let bad = FatigueOptions {
        m: 0.0,
        ..options()
    };
    let e = fatigue::ensemble(&l, 3, &[], 0.0, &bad, &NoProgress, Cancel::NEVER).unwrap_err();
    assert!(e.to_string().contains("--m"), "{e}");
    let gate = FatigueOptions {
        gate: -1.0,
        ..options()
    };
    let e = fatigue::ensemble(&l, 3, &[], 0.0, &gate, &NoProgress, Cancel::NEVER).unwrap_err();
    assert!(e.to_string().contains("--gate"), "{e}");
    let e = fatigue::ensemble(
        &l,
        3,
        &["nope".into()],
        0.0,
        &options(),
        &NoProgress,
        Cancel::NEVER,
    )
    .unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
    let smooth = load_with(&example("quarter_car_harmonic.toml"), &[]);
    let e = fatigue::ensemble(&smooth, 3, &[], 0.0, &options(), &NoProgress, Cancel::NEVER)
        .unwrap_err();
    assert!(e.to_string().contains("no random roughness"), "{e}");
}
