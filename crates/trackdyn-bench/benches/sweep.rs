//! Sweep throughput (criterion): points per second of `trackdyn sweep`'s
//! engine (`analysis::sweep::sweep`) on the quarter car (16 runs of 5 s)
//! and the railcar of system B (4 runs of 1 s with its creep contacts and
//! drive), each on 1 and 2 threads. Points per second = points / time.
//!
//! `cargo bench -p trackdyn-bench --bench sweep`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use trackdyn::analysis::sweep::{design::Design, PointAnalysis, SweepOptions, SweepSpec};
use trackdyn::analysis::{Cancel, NoProgress};
use trackdyn::scenario::Loaded;

fn case(
    preset: &str,
    set: &[&str],
    param: &str,
) -> (Loaded, Vec<trackdyn::analysis::sweep::Point>) {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let base = Loaded::built_in(preset, &set).unwrap_or_else(|e| panic!("{preset}: {e}"));
    let spec =
        SweepSpec::parse(&[param.to_string()], &[], Design::Grid).unwrap_or_else(|e| panic!("{e}"));
    let points = spec.plan(&base).unwrap_or_else(|e| panic!("{e}"));
    (base, points)
}

fn throughput(c: &mut Criterion) {
    let opts = SweepOptions {
        analysis: PointAnalysis::Run,
        channels: Vec::new(),
        skip_s: 0.0,
        keep_series: false,
    };
    let cases = [
        (
            "quarter_car_16_points",
            case(
                "quarter-car",
                &[],
                "elements.suspension.damping_n_s_per_m=linspace(500, 3000, 16)",
            ),
        ),
        (
            "railcar_b_4_points",
            case(
                "railcar-b",
                &["simulation.t_end_s=1"],
                "motion.coefficients.1=linspace(20, 30, 4)",
            ),
        ),
    ];
    let mut group = c.benchmark_group("sweep");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (label, (base, points)) in &cases {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap_or_else(|e| panic!("{e}"));
            group.bench_function(format!("{label}/threads_{threads}"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        trackdyn::analysis::sweep::sweep(
                            base,
                            points,
                            &|_| true,
                            &opts,
                            &NoProgress,
                            Cancel::NEVER,
                            &|r| assert!(r.error.is_empty(), "{}", r.error),
                        )
                        .unwrap_or_else(|e| panic!("{e}"))
                    })
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // the plotters backend has no font on a bare machine and panics
    config = Criterion::default().without_plots();
    targets = throughput
}
criterion_main!(benches);
