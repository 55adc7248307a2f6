//! The `trackdyn` binary end to end: every example runs, outputs are
//! complete and reproducible, `--set` overrides, every command answers
//! `--help`, and errors exit non-zero with the file and key path.

mod common;
use common::{bin, fails, ok, root, tmp};
use std::path::{Path, PathBuf};
use std::process::Command;

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = ["examples", "presets", "presets/aircraft"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root().join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn default_run_writes_series_summary_and_plot() {
    let out = tmp("default");
    ok(&bin().args(["run", "--out"]).arg(&out).output().unwrap());
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(
        csv.starts_with("t [s],body.z [m],body.acceleration [m/s^2]"),
        "{}",
        &csv[..80]
    );
    assert_eq!(csv.lines().count(), 1 + 5001);
    let s = summary(&out);
    assert_eq!(s["trackdyn_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(s["scenario"]["sha256"].as_str().unwrap().len(), 64);
    let body = &s["channels"]["body.z"]["statistics"];
    for k in ["min", "max", "mean", "rms", "std"] {
        assert!(body[k].is_number(), "{k}");
    }
    assert!(s["solver"]["accepted_steps"].as_u64().unwrap() > 10);
    let png = std::fs::read(out.join("series-1.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // nothing half-written left behind
    for e in std::fs::read_dir(&out).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.starts_with('.'), "temporary file left: {n}");
    }
}

#[test]
fn every_example_runs() {
    for ex in examples() {
        let name = ex.file_stem().unwrap().to_string_lossy().to_string();
        let out = tmp(&format!("ex-{name}"));
        ok(&bin()
            .arg("run")
            .arg(&ex)
            .arg("--out")
            .arg(&out)
            .arg("--no-plots")
            .output()
            .unwrap());
        assert!(
            out.join("series.csv").exists() && out.join("summary.json").exists(),
            "{name}"
        );
        ok(&bin().arg("check").arg(&ex).output().unwrap());
    }
}

#[test]
fn same_scenario_gives_identical_output_and_set_changes_it() {
    let a = tmp("rep-a");
    let b = tmp("rep-b");
    let c = tmp("rep-c");
    let ex = root().join("examples/quarter_car_harmonic.toml");
    ok(&bin()
        .arg("run")
        .arg(&ex)
        .arg("--out")
        .arg(&a)
        .arg("--no-plots")
        .output()
        .unwrap());
    ok(&bin()
        .arg("run")
        .arg(&ex)
        .arg("--out")
        .arg(&b)
        .arg("--no-plots")
        .output()
        .unwrap());
    assert_eq!(
        std::fs::read(a.join("series.csv")).unwrap(),
        std::fs::read(b.join("series.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(a.join("summary.json")).unwrap(),
        std::fs::read(b.join("summary.json")).unwrap()
    );
    ok(&bin()
        .arg("run")
        .arg(&ex)
        .args([
            "--set",
            "elements.suspension.stiffness_n_per_m=4e4",
            "--set",
            "simulation.t_end_s=1.0",
            "--no-plots",
            "--out",
        ])
        .arg(&c)
        .output()
        .unwrap());
    let (sa, sc) = (summary(&a), summary(&c));
    assert_ne!(sa["scenario"]["sha256"], sc["scenario"]["sha256"]);
    assert_eq!(sc["time"]["end_s"], 1.0);
    // a stiffer suspension: the static travel halves (−0.196 m → −0.098 m); the mean shows it
    let travel = sc["channels"]["suspension.travel"]["statistics"]["mean"]
        .as_f64()
        .unwrap();
    assert!(
        (travel + 400.0 * 9.80665 / 4e4).abs() < 0.02,
        "travel {travel}"
    );
}

#[test]
fn analysis_commands_work() {
    let ex = root().join("examples/quarter_car_harmonic.toml");
    let t = ok(&bin().arg("modes").arg(&ex).output().unwrap());
    assert!(t.contains("1.07") && t.contains("11.8"), "{t}");
    let j = ok(&bin().arg("modes").arg(&ex).arg("--json").output().unwrap());
    let v: serde_json::Value = serde_json::from_str(&j[..j.rfind('}').unwrap() + 1]).unwrap();
    let f0 = v["undamped"][0]["frequency_hz"].as_f64().unwrap();
    // closed form of the 2-DOF undamped pair
    let (mb, mw, ks, kt): (f64, f64, f64, f64) = (400.0, 40.0, 2e4, 2e5);
    let (a, b, c) = (mb * mw, -(mb * (ks + kt) + mw * ks), ks * kt);
    let w2 = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert!(
        (f0 - w2.sqrt() / std::f64::consts::TAU).abs() < 1e-9,
        "{f0}"
    );

    let m = tmp("matrices");
    ok(&bin()
        .arg("matrices")
        .arg(&ex)
        .arg("--out")
        .arg(&m)
        .output()
        .unwrap());
    let idx: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m.join("index.json")).unwrap()).unwrap();
    assert_eq!(idx["coordinates"][0]["name"], "body.z");
    assert_eq!(idx["coordinates"][0]["unit"], "m");
    let python = std::env::var("TRACKDYN_PYTHON").unwrap_or("python3".into());
    let has_numpy = Command::new(&python)
        .args(["-c", "import numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if has_numpy {
        let script = format!(
            "import numpy as np; M = np.load(r'{}'); K = np.load(r'{}'); assert M.shape == (2, 2) and abs(M[0,0] - 400) < 1e-12 and abs(K[1,1] - 2.2e5) < 1e-6, (M, K); print('numpy ok')",
            m.join("M.npy").display(),
            m.join("K.npy").display()
        );
        let o = Command::new(&python)
            .args(["-c", &script])
            .output()
            .unwrap();
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("numpy ok"),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    } else {
        eprintln!("NOTE: numpy not available to {python}; .npy files checked by the io crate's own reader only");
    }

    let f = tmp("frf");
    ok(&bin()
        .arg("frf")
        .arg(&ex)
        .arg("--out")
        .arg(&f)
        .args(["--points", "50"])
        .output()
        .unwrap());
    let csv = std::fs::read_to_string(f.join("frf.csv")).unwrap();
    assert!(
        csv.starts_with("f [Hz],body.z.abs [m/m],body.z.phase [deg]"),
        "{}",
        &csv[..60]
    );
    assert_eq!(csv.lines().count(), 51);
    assert!(f.join("frf.png").exists() && f.join("frf.npy").exists());
    let p = ok(&bin().arg("presets").output().unwrap());
    assert!(p.contains("quarter-car") && p.contains("(default)"));
}

#[test]
fn every_command_has_help() {
    for cmd in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["check", "--help"],
        vec!["modes", "--help"],
        vec!["matrices", "--help"],
        vec!["frf", "--help"],
        vec!["presets", "--help"],
        vec!["loads", "--help"],
        vec!["spectral", "--help"],
        vec!["equivalent", "--help"],
        vec!["stats", "--help"],
    ] {
        let t = ok(&bin().args(&cmd).output().unwrap());
        assert!(t.contains("Usage"), "{cmd:?}");
    }
}

#[test]
fn errors_exit_nonzero_naming_file_and_key() {
    let e = fails(
        &bin()
            .args(["check", "/nonexistent/car.toml"])
            .output()
            .unwrap(),
    );
    assert!(
        e.contains("/nonexistent/car.toml") && e.contains("cannot read"),
        "{e}"
    );
    let ex = root().join("examples/quarter_car_harmonic.toml");
    let e = fails(
        &bin()
            .arg("check")
            .arg(&ex)
            .args(["--set", "bodies.body.mass_kg=-3"])
            .output()
            .unwrap(),
    );
    assert!(
        e.contains("quarter_car_harmonic.toml: bodies.body.mass_kg: must be > 0 kg, got -3"),
        "{e}"
    );
    let e = fails(
        &bin()
            .arg("run")
            .arg("--preset")
            .arg("nope")
            .output()
            .unwrap(),
    );
    assert!(
        e.contains("<built-in nope>") && e.contains("no such built-in scenario"),
        "{e}"
    );
    let e = fails(
        &bin()
            .arg("frf")
            .arg(&ex)
            .args(["--f-min-hz", "0"])
            .output()
            .unwrap(),
    );
    assert!(e.contains("--f-min-hz"), "{e}");
}

#[test]
fn a_failed_run_leaves_no_output_files() {
    let dir = tmp("diverge");
    std::fs::create_dir_all(&dir).unwrap();
    let scen = dir.join("blowup.toml");
    std::fs::copy(root().join("crates/trackdyn/tests/data/blowup.toml"), &scen).unwrap();
    let out = dir.join("out");
    let e = fails(
        &bin()
            .arg("run")
            .arg(&scen)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap(),
    );
    assert!(e.contains("blowup.toml") && e.contains("t = "), "{e}");
    assert!(!out.join("series.csv").exists() && !out.join("summary.json").exists());
}

#[test]
fn load_study_writes_ratios_and_distributions() {
    let out = tmp("loads");
    let scen = root().join("crates/trackdyn/tests/data/railcar_one_driven_axle.toml");
    ok(&bin()
        .arg("loads")
        .arg(&scen)
        .args([
            "--set",
            "paths.rail.profile=[{kind=\"harmonic\", amplitude_m=1e-4, wavelength_m=18.0}]",
            "--set",
            "simulation.t_end_s=1.0",
            "--bins",
            "30",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("loads.json")).unwrap()).unwrap();
    let cardan = &v["channels"]["cardan.force"];
    // stationary cardan torque: Z0 R / i = 8000 N · 0.45 m / 4
    assert!(
        (cardan["stationary"].as_f64().unwrap() - 900.0).abs() < 1e-6,
        "{cardan}"
    );
    assert!(cardan["peak_to_stationary"].as_f64().unwrap() >= 1.0);
    // a 0.1 mm sinusoid keeps the model almost linear: peaks within a few %
    let d = cardan["nonlinear_above_linearised_percent"]
        .as_f64()
        .unwrap();
    assert!(d.abs() < 5.0, "non-linear vs linearised {d} %");
    let csv = std::fs::read_to_string(out.join("cardan.force.distribution.csv")).unwrap();
    assert!(
        csv.starts_with("level [N m],F [-],F_gauss [-]"),
        "{}",
        &csv[..40]
    );
    assert_eq!(csv.lines().count(), 31);
    assert!(
        out.join("cardan.force.png").exists() && out.join("cardan.force.distribution.png").exists()
    );
}

#[test]
fn spectral_response_to_erri_roughness() {
    let scen = root().join("crates/trackdyn/tests/data/railcar_one_driven_axle.toml");
    let mut stds = vec![];
    for level in ["low", "high"] {
        let out = tmp(&format!("spectral-{level}"));
        ok(&bin()
            .arg("spectral")
            .arg(&scen)
            .args([
                "--set",
                &format!("paths.rail.roughness={{model=\"erri_b176\", level=\"{level}\"}}"),
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap());
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("spectral.json")).unwrap())
                .unwrap();
        let t = &v["channels"]["w1.contact_force"];
        let sd = t["std"].as_f64().unwrap();
        assert!(
            sd > 0.0
                && (t["dynamic_coefficient"].as_f64().unwrap()
                    - sd / t["stationary"].as_f64().unwrap())
                .abs()
                    < 1e-12
        );
        // More than six channels: the PSD figure is split, every channel shown.
        assert!(out.join("psd.csv").exists() && out.join("psd-1.png").exists());
        assert!(out.join("psd-2.png").exists() && !out.join("psd.png").exists());
        stds.push(sd);
    }
    // ERRI high is the low spectrum times 2.678 at every Ω: σ scales by √2.678
    assert!(
        (stds[1] / stds[0] - 2.678f64.sqrt()).abs() < 1e-3,
        "{stds:?}"
    );
    let e = fails(&bin().arg("spectral").arg(&scen).output().unwrap());
    assert!(e.contains("no path has a `roughness` spectrum"), "{e}");
}

#[test]
fn equivalent_linearisation_of_the_oleo_strut() {
    let ex = root().join("examples/main_gear_oleo.toml");
    let j = ok(&bin()
        .arg("equivalent")
        .arg(&ex)
        .args([
            "--element",
            "strut",
            "--amplitude-m",
            "0.02",
            "--frequency-hz",
            "1.5",
            "--json",
        ])
        .output()
        .unwrap());
    let v: serde_json::Value = serde_json::from_str(&j[..j.rfind('}').unwrap() + 1]).unwrap();
    // orifice c2 v|v| dissipates like 8 c2 ω A / (3π) of viscous damping
    let w = std::f64::consts::TAU * 1.5;
    let want = 8.0 * 3.0e6 * w * 0.02 / (3.0 * std::f64::consts::PI);
    let c = v["damping"].as_f64().unwrap();
    assert!((c - want).abs() < 1e-6 * want, "{c} vs {want}");
    // the gas spring stiffens in compression: secant above the tangent at rest
    assert!(v["stiffness"].as_f64().unwrap() > v["tangent_stiffness"].as_f64().unwrap());
    // a linear element comes back unchanged
    let j = ok(&bin()
        .args([
            "equivalent",
            "--element",
            "suspension",
            "--amplitude-m",
            "0.05",
            "--frequency-hz",
            "3",
            "--json",
        ])
        .output()
        .unwrap());
    let v: serde_json::Value = serde_json::from_str(&j[..j.rfind('}').unwrap() + 1]).unwrap();
    assert!(
        (v["stiffness"].as_f64().unwrap() - 2.0e4).abs() < 1e-9
            && (v["damping"].as_f64().unwrap() - 1.5e3).abs() < 1e-9
    );
}

#[test]
fn monte_carlo_stats_are_reproducible() {
    let args = |out: &Path| {
        let mut c = bin();
        c.args([
            "stats",
            "--set",
            "paths.road.profile=[]",
            "--set",
            "paths.road.roughness={model=\"iso8608_class\", class=\"C\"}",
            "--set",
            "simulation.t_end_s=1.0",
            "--set",
            "simulation.solver=\"exact\"",
            "--realisations",
            "12",
            "--out",
        ])
        .arg(out);
        c
    };
    let (a, b) = (tmp("stats-a"), tmp("stats-b"));
    ok(&args(&a).env("RAYON_NUM_THREADS", "2").output().unwrap());
    ok(&args(&b).env("RAYON_NUM_THREADS", "1").output().unwrap());
    // the ensemble and its extremes (computed in parallel) are the same
    // bytes on 1 and 2 threads
    for f in ["stats.csv", "stats.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("stats.json")).unwrap()).unwrap();
    assert_eq!(v["realisations"], 12);
    assert!(a.join("stats.png").exists());
    let e = fails(&bin().args(["stats", "--method", "nope"]).output().unwrap());
    assert!(e.contains("nope"), "{e}");
    // the pseudo-excitation method on the same scenario
    let p = tmp("stats-pem");
    let mut c = args(&p);
    c.args(["--method", "pem"]);
    ok(&c.output().unwrap());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("stats.json")).unwrap()).unwrap();
    assert_eq!(v["method"], "pem");
    assert!(
        v["channels"]["body.acceleration"]["final_variance"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

#[test]
fn lyapunov_stats_agree_with_pem() {
    // default quarter car at 20 m/s over an exponential road without tyre
    // damping: the covariance propagation's final variances equal the
    // pseudo-excitation ones (PEM's 1e-4…100 rad/m band costs ~0.3 % here)
    let run = |method: &str, dir: &Path, tyre_damping: &str| {
        let mut c = bin();
        c.args([
            "stats",
            "--method",
            method,
            "--set",
            "paths.road.profile=[]",
            "--set",
            "paths.road.roughness={model=\"exponential\", sigma_m=0.005, corr_length_m=8.0}",
            "--set",
            &format!("wheels.tyre.damping_n_s_per_m={tyre_damping}"),
            "--set",
            "simulation.t_end_s=2.0",
            "--set",
            "simulation.output_step_s=0.002",
            "--out",
        ])
        .arg(dir);
        let err = ok(&c.output().unwrap());
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).unwrap())
                .unwrap();
        (v, err)
    };
    let (l, p) = (tmp("stats-lyapunov"), tmp("stats-lyapunov-pem"));
    let (vl, _) = run("lyapunov", &l, "0.0");
    let (vp, _) = run("pem", &p, "0.0");
    assert_eq!(vl["method"], "lyapunov");
    assert_eq!(vl["shaping_filters"]["road"]["order"], 1);
    assert!(l.join("stats.csv").exists() && l.join("stats.png").exists());
    for ch in ["body.acceleration", "suspension.travel"] {
        let a = vl["channels"][ch]["final_variance"].as_f64().unwrap();
        let b = vp["channels"][ch]["final_variance"].as_f64().unwrap();
        assert!(
            (a - b).abs() < 0.01 * b,
            "{ch}: lyapunov {a:e} vs pem {b:e}"
        );
        assert_eq!(
            vl["channels"][ch]["final_mean"],
            vp["channels"][ch]["final_mean"]
        );
    }
    // with tyre damping the contact force carries white noise: no std column
    let d = tmp("stats-lyapunov-damped");
    let (vd, err) = run("lyapunov", &d, "50.0");
    assert_eq!(
        vd["channels"]["tyre.contact_force"]["infinite_variance"],
        true
    );
    assert!(err.contains("tyre.contact_force"), "{err}");
    let csv = std::fs::read_to_string(d.join("stats.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains("tyre.contact_force.mean") && !header.contains("tyre.contact_force.std")
    );
    assert!(header.contains("body.acceleration.std"));
}

#[test]
fn compare_overlays_runs_and_their_statistics() {
    let out = tmp("compare");
    ok(&bin()
        .args([
            "compare",
            "--preset",
            "aircraft-taxi-40",
            "--preset",
            "aircraft-taxi-80",
            "--set",
            "simulation.t_end_s=1.0",
            "--channels",
            "heave,pitch,cg_accel",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 2);
    assert_eq!(v["channels"].as_array().unwrap().len(), 3);
    assert!(out.join("compare-1.png").exists());
    assert!(out.join("01-aircraft-taxi-40").join("series.csv").exists());
    assert!(out
        .join("02-aircraft-taxi-80")
        .join("summary.json")
        .exists());
    // a missing channel is an error naming the run
    let e = fails(
        &bin()
            .args([
                "compare",
                "--preset",
                "aircraft-model1",
                "--preset",
                "aircraft-model4",
                "--channels",
                "roll",
                "--set",
                "simulation.t_end_s=0.1",
                "--out",
            ])
            .arg(tmp("compare-bad"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("aircraft-model1") && e.contains("roll"), "{e}");
    // statistics by the seed's modal closed form, overlaid
    let st = tmp("compare-stats");
    ok(&bin()
        .args([
            "compare",
            "--stats",
            "modal",
            "--preset",
            "aircraft-taxi-40",
            "--preset",
            "aircraft-taxi-60",
            "--set",
            "simulation.t_end_s=0.5",
            "--set",
            "simulation.output_step_s=0.01",
            "--channels",
            "heave,cg_accel",
            "--out",
        ])
        .arg(&st)
        .output()
        .unwrap());
    assert!(st.join("std-1.png").exists() && st.join("mean-1.png").exists());
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(st.join("01-aircraft-taxi-40").join("stats.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["method"], "modal");
    assert!(s["channels"]["heave"]["final_variance"].as_f64().unwrap() > 0.0);
}

#[test]
fn stats_methods_agree_and_lyapunov_gives_the_covariance_between_two_times() {
    // quarter car at constant speed on an exponential-PSD road: after 5 s
    // the transient has died out, so the stationary spectral variance, the
    // modal closed form and the Lyapunov propagation must agree
    let road = "paths.road.roughness={model=\"exponential\", sigma_m=0.005, corr_length_m=5.0}";
    let mut finals = vec![];
    for m in ["spectral", "modal", "lyapunov"] {
        let out = tmp(&format!("stats-{m}"));
        let mut c = bin();
        c.args([
            "stats",
            "--preset",
            "quarter-car",
            "--method",
            m,
            "--set",
            road,
        ]);
        if m == "lyapunov" {
            c.args(["--between", "1.0,2.0"]);
        }
        ok(&c.arg("--out").arg(&out).output().unwrap());
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap())
                .unwrap();
        assert_eq!(v["method"], m);
        finals.push(
            v["channels"]["suspension.travel"]["final_variance"]
                .as_f64()
                .unwrap(),
        );
        if m == "lyapunov" {
            let k: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(out.join("covariance_between.json")).unwrap(),
            )
            .unwrap();
            assert_eq!(k["t1_s"], 1.0);
            let n = k["channels"].as_array().unwrap().len();
            assert_eq!(
                k["covariance_rows_at_t2_columns_at_t1"]
                    .as_array()
                    .unwrap()
                    .len(),
                n
            );
        }
    }
    for f in &finals[1..] {
        assert!((f - finals[0]).abs() < 1e-3 * finals[0], "{finals:?}");
    }
    let e = fails(
        &bin()
            .args([
                "stats",
                "--preset",
                "quarter-car",
                "--method",
                "pem",
                "--between",
                "1",
            ])
            .output()
            .unwrap(),
    );
    assert!(e.contains("--between"), "{e}");
}
