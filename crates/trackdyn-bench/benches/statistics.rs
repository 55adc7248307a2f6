//! Linear statistics of the system-A aircraft (Model 4 presets) at the
//! targets of issue 13, each as the `trackdyn stats` / `compare --stats`
//! analysis computes it (mean run, linearisation, variance histories, band
//! report; no file output): PEM over the first 6 s of the 2 m/s² take-off,
//! covariance (Lyapunov) propagation over the whole take-off on a 20 ms grid,
//! the modal closed form over the 20 s taxi at 40 km/h, and the three taxi
//! runs of `compare --stats modal`; and, side by side in the same
//! invocation, the stationary covariance of the taxi's augmented model
//! (vehicle and shaping filters) by trackdyn's `solve_lyapunov` and by
//! `scipy.linalg.solve_continuous_lyapunov` (`peers/statistics_lyapunov.py`)
//! on the same matrices.
//!
//! Run on one thread: `RAYON_NUM_THREADS=1 cargo bench -p trackdyn-bench
//! --bench statistics`; the figures are in docs/benchmarks.md ("Linear
//! statistics").

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use trackdyn::analysis::stats::{linear, LinearMethod};
use trackdyn::scenario::Loaded;
use trackdyn_bench::peers::{scratch_dir, Peer};

fn preset(name: &str, set: &[&str]) -> Loaded {
    let o: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Loaded::built_in(name, &o).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn targets(c: &mut Criterion) {
    let mut g = c.benchmark_group("linear_statistics_aircraft");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(30))
        .warm_up_time(Duration::from_secs(1));
    let pem = preset("aircraft-takeoff-2.0", &["simulation.t_end_s=6.0"]);
    g.bench_function("pem_takeoff_6s", |b| {
        b.iter(|| black_box(linear::compute(&pem, LinearMethod::Pem).expect("pem")))
    });
    let lya = preset("aircraft-takeoff-2.0", &["simulation.output_step_s=0.02"]);
    g.bench_function("lyapunov_takeoff_30s_20ms", |b| {
        b.iter(|| black_box(linear::compute(&lya, LinearMethod::Lyapunov).expect("lyapunov")))
    });
    let taxi = preset("aircraft-taxi-40", &[]);
    g.bench_function("modal_taxi_40_20s", |b| {
        b.iter(|| black_box(linear::compute(&taxi, LinearMethod::Modal).expect("modal")))
    });
    let runs: Vec<(String, Loaded)> = ["aircraft-taxi-40", "aircraft-taxi-60", "aircraft-taxi-80"]
        .iter()
        .map(|n| (n.to_string(), preset(n, &[])))
        .collect();
    let opts = trackdyn::analysis::compare::CompareOptions::default();
    g.bench_function("compare_stats_modal_three_taxi", |b| {
        b.iter(|| {
            black_box(
                trackdyn::analysis::compare::compare_stats(
                    runs.clone(),
                    LinearMethod::Modal,
                    &opts,
                    &trackdyn::analysis::NoProgress,
                    trackdyn::analysis::Cancel::NEVER,
                )
                .expect("compare"),
            )
        })
    });
    g.finish();
}

/// The taxi's augmented state matrix and noise intensity `(A, Q = G Gᵀ)`.
fn augmented_taxi() -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    use trackdyn::random::lyapunov;
    let loaded = preset("aircraft-taxi-40", &[]);
    let mut l = loaded.clone();
    l.scenario.random.realise = false;
    let model = l.build().expect("build");
    let v = model.motion.sample(0.0).v;
    let eq = trackdyn::statics::steady_state(&model, &vec![0.0; model.paths.len()], v, 0.0)
        .expect("equilibrium");
    let lin = trackdyn::linear::linearise(&model, &eq).expect("linearise");
    let filters = lyapunov::filters_from_scenario(&model, &l.scenario).expect("filters");
    let cm = lyapunov::CovarianceModel::new(&model, &lin, &filters).expect("augment");
    let n = cm.n_states();
    let mut a = nalgebra::DMatrix::zeros(n, n);
    let mut g = nalgebra::DMatrix::zeros(n, cm.n_noises());
    cm.fill_state_matrix(v, 0.0, &mut a);
    cm.fill_noise_matrix(v, &mut g);
    let q = &g * g.transpose();
    (a, q)
}

fn lyapunov_peer(c: &mut Criterion) {
    let (a, q) = augmented_taxi();
    let mut g = c.benchmark_group("stationary_lyapunov_aircraft_taxi_40");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("trackdyn_solve_lyapunov_1_thread", |b| {
        b.iter(|| black_box(trackdyn::random::lyapunov::solve_lyapunov(&a, &q).expect("solve")))
    });
    match Peer::find(1) {
        Ok(peer) => {
            let dir = scratch_dir("statistics_lyapunov").expect("scratch");
            let row_major = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> {
                (0..m.nrows())
                    .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
                    .collect()
            };
            let n = a.nrows();
            trackdyn_io::npy::write_matrix(&dir.join("A_aug.npy"), n, n, &row_major(&a))
                .expect("A_aug.npy");
            trackdyn_io::npy::write_matrix(&dir.join("Q_aug.npy"), n, n, &row_major(&q))
                .expect("Q_aug.npy");
            let args = vec!["--dir".to_string(), dir.display().to_string()];
            let id = format!(
                "scipy_{}_solve_continuous_lyapunov_1_thread",
                peer.scipy_version
            );
            g.bench_function(id, |b| {
                b.iter_custom(|n| peer.time("statistics_lyapunov.py", &args, n))
            });
        }
        Err(why) => eprintln!("scipy peer skipped: {why}"),
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // the plotters backend has no font on a bare machine and panics
    config = Criterion::default().without_plots();
    targets = lyapunov_peer, targets
}
criterion_main!(benches);
