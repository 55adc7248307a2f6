//! trackdyn beside its scipy peer on one kernel, as the pattern for the
//! side-by-side benchmarks (`trackdyn_bench::peers`): first-order-hold
//! exact discretisation of the aircraft Model 4 (taxi at 40 m/s) over a
//! 1 ms step — `trackdyn_linear::discretise_foh` against
//! `scipy.linalg.expm` of the same augmented matrix (`peers/expm.py`), both
//! on one thread. Without numpy and scipy the peer is skipped with a note.
//!
//! `cargo bench -p trackdyn-bench --bench peers`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use trackdyn::scenario::Loaded;
use trackdyn_bench::peers::{export_matrices, scratch_dir, Peer};

fn foh(c: &mut Criterion) {
    let loaded = Loaded::built_in("aircraft-taxi-40", &[]).expect("aircraft-taxi-40");
    let m = trackdyn::analysis::matrices::matrices(&loaded).expect("matrices");
    let (a, b) = (&m.linear.a, &m.linear.b);
    let h = 1e-3;
    let mut g = c.benchmark_group("foh_discretisation_aircraft_taxi_40");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("trackdyn_1_thread", |bench| {
        bench.iter(|| trackdyn_linear::discretisation::discretise_foh(a, b, h).expect("foh"))
    });
    match Peer::find(1) {
        Ok(peer) => {
            let dir = scratch_dir("foh").expect("scratch");
            export_matrices(&loaded, &dir).expect("export");
            let args = vec![
                "--dir".to_string(),
                dir.display().to_string(),
                "--step-s".to_string(),
                h.to_string(),
            ];
            let id = format!("scipy_{}_expm_1_thread", peer.scipy_version);
            g.bench_function(id, |bench| {
                bench.iter_custom(|n| peer.time("expm.py", &args, n))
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
    targets = foh
}
criterion_main!(benches);
