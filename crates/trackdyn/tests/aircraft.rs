//! System A (`SPEC.md`; seed 000, Yadav et al.): the aircraft presets as
//! data. Static gear loads by the lever rule, the rigid-body frequencies
//! on the gear against the series-spring closed form, the fuselage's
//! elastic modes against the uniform free–free torsion formula, symmetry
//! (identical left and right paths give no roll), the touch-down sink
//! rate, and every seed run building and running.

mod common;
use common::*;
use trackdyn::model::Model;
use trackdyn::scenario::Loaded;

const G: f64 = 9.81;
const M_FUSELAGE: f64 = 1.46e5;
const M_WING: f64 = 42.73 * 10.0 + 250.0; // wing + store
const L_NOSE: f64 = 16.68;
const L_MAIN: f64 = 1.32;

fn preset(name: &str, overrides: &[&str]) -> (Loaded, Model) {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let l = Loaded::built_in(name, &o).unwrap_or_else(|e| panic!("{e}"));
    let m = l.build().unwrap_or_else(|e| panic!("{e}"));
    (l, m)
}

fn run_preset(name: &str, overrides: &[&str]) -> (Model, trackdyn::simulation::RunResult) {
    let (l, m) = preset(name, overrides);
    let r = trackdyn::simulation::run(&m, &l.scenario.simulation, &mut |_| {})
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (m, r)
}

#[test]
fn static_gear_loads_follow_the_lever_rule() {
    // at rest (no lift): the struts carry the airframe (fuselage, wings and
    // stores, all centred at the c.g. station) by the lever rule, exactly
    // for the statically determinate tricycle; the tyres add the unsprung weight
    for model in ["aircraft-model1", "aircraft-model4"] {
        let (m, r) = run_preset(
            model,
            &["motion.coefficients=[0.0]", "simulation.t_end_s=0.01"],
        );
        let w = (M_FUSELAGE + 2.0 * M_WING) * G;
        let span = L_NOSE + L_MAIN;
        let nose = -col(&m, &r, "nose_strut_force")[0];
        let left = -col(&m, &r, "left_strut_force")[0];
        let right = -col(&m, &r, "right_strut_force")[0];
        // the wing sections' mass centre lies e_w = 0.25 m behind the elastic axis
        let aft = 2.0 * 42.73 * 10.0 * G * 0.25;
        let want_nose = (w * L_MAIN - aft) / span;
        let want_main = 0.5 * (w * L_NOSE + aft) / span;
        assert!(
            (nose - want_nose).abs() < 1e-5 * want_nose,
            "{model}: nose strut {nose} N vs {want_nose} N"
        );
        // Model 1 has no roll: its two main struts meet at one fuselage
        // point, a statically indeterminate pair whose shares follow the
        // two paths' heights; their sum is determinate
        assert!(
            (left + right - 2.0 * want_main).abs() < 1e-5 * want_main,
            "{model}: main struts {} N vs {} N",
            left + right,
            2.0 * want_main
        );
        if model == "aircraft-model1" {
            continue;
        }
        for (side, f) in [("left", left), ("right", right)] {
            assert!(
                (f - want_main).abs() < 1e-5 * want_main,
                "{model}: {side} strut {f} N vs {want_main} N"
            );
        }
        // the fuselage's own share is SPEC.md's check: 105.0 kN and 663.6 kN
        let share = M_FUSELAGE / (M_FUSELAGE + 2.0 * M_WING);
        assert!(
            (nose * share - 105.0e3).abs() < 1e-3 * 105.0e3,
            "{model}: {}",
            nose * share
        );
        assert!(
            (left * share - 663.6e3).abs() < 1e-3 * 663.6e3,
            "{model}: {}",
            left * share
        );
        let tyre = col(&m, &r, "left_gear_force")[0];
        assert!(
            (tyre - left - 1110.5 * G).abs() < 1e-3 * tyre,
            "{model}: the tyre adds the unsprung weight: {tyre} vs {left}"
        );
        // static tyre deflection ≈ 78 mm on all three (SPEC.md)
        for (f, k) in [(nose * share, 1.34e6), (left * share, 8.5e6)] {
            assert!(
                (f / k - 0.078).abs() < 0.01 * 0.078,
                "tyre deflection {}",
                f / k
            );
        }
    }
}

#[test]
fn lift_unloads_the_gear_by_half_rho_v2_s_cl() {
    // on a flat runway, so that no profile rate loads the tyre dampers
    let v = 60.0;
    let flat = [
        "paths.nose.profile=[]",
        "paths.left.profile=[]",
        "paths.right.profile=[]",
        "simulation.t_end_s=0.01",
    ];
    let (m0, r0) = run_preset(
        "aircraft-model4",
        &[&flat[..], &["motion.coefficients=[0.0]"]].concat(),
    );
    let (m1, r1) = run_preset(
        "aircraft-model4",
        &[&flat[..], &["motion.coefficients=[0.0, 60.0]"]].concat(),
    );
    let total = |m: &Model, r: &trackdyn::simulation::RunResult| {
        ["nose_gear_force", "left_gear_force", "right_gear_force"]
            .iter()
            .map(|c| col(m, r, c)[0])
            .sum::<f64>()
    };
    // S = (2 L_w)²/A_T with L_w = 10 m, A_T = 7.08; ρ = 1.12 kg/m³, C_L = 0.8
    let s = 400.0 / 7.08;
    let lift = 0.5 * 1.12 * v * v * s * 0.8;
    let drop = total(&m0, &r0) - total(&m1, &r1);
    assert!(
        (drop - lift).abs() < 1e-6 * lift,
        "gear unloading {drop} N vs lift {lift} N"
    );
}

/// Series stiffness of strut, tyre and runway bowl.
fn series(k: &[f64]) -> f64 {
    1.0 / k.iter().map(|k| 1.0 / k).sum::<f64>()
}

#[test]
fn rigid_body_frequencies_on_the_gear_match_the_series_spring_estimate() {
    let (_, m) = preset("aircraft-model3", &[]);
    let (w, _, _) = trackdyn::simulation::inputs_at(&m, 0.0);
    let eq = trackdyn::statics::equilibrium(&m, &w).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let modes = trackdyn::linear::modes(&lin).unwrap();
    let f = &modes.undamped.frequency_hz;
    // runway bowl under each wheel: 8 EI β³ with β = (k_f/4EI)^¼
    let beta = (1.705e8f64 / (4.0 * 1.38e7)).powf(0.25);
    let k_runway = 8.0 * 1.38e7 * beta.powi(3);
    let kn = series(&[2.36e6, 1.34e6, k_runway]);
    let km = series(&[14.5e6, 8.5e6, k_runway]);
    let mass = M_FUSELAGE + 2.0 * M_WING;
    let heave = (kn + 2.0 * km) / mass;
    let pitch = (kn * L_NOSE * L_NOSE + 2.0 * km * L_MAIN * L_MAIN) / 7.178e6;
    let tau = std::f64::consts::TAU;
    let near = |want: f64, tol: f64, what: &str| {
        let got = f
            .iter()
            .copied()
            .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))
            .unwrap();
        assert!(
            (got - want).abs() < tol * want,
            "{what}: nearest mode {got} Hz vs {want} Hz"
        );
    };
    // heave and pitch are nearly uncoupled (k_n l_1 ≈ 2 k_m l_2); the wings
    // (flexible, 2 Hz) and the unsprung masses (20 Hz) shift them by < 2 %
    near(heave.sqrt() / tau, 0.02, "heave");
    near(pitch.sqrt() / tau, 0.01, "pitch");
    // and the SPEC.md checks (fuselage mass only): 1.42 and 0.95 Hz
    near(1.42, 0.03, "SPEC heave");
    near(0.95, 0.01, "SPEC pitch");
}

#[test]
fn fuselage_torsion_and_wing_modes_are_the_beams_own() {
    // Model 4 keeps the first two elastic torsion modes of the free–free
    // fuselage; uniform GJ and roll inertia give f_k = k/(2L) √(GJ/I)
    let (_, m) = preset("aircraft-model4", &[]);
    let (w, _, _) = trackdyn::simulation::inputs_at(&m, 0.0);
    let eq = trackdyn::statics::equilibrium(&m, &w).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let modes = trackdyn::linear::modes(&lin).unwrap();
    let f = &modes.undamped.frequency_hz;
    let ft1 = 1.0 / (2.0 * 44.35) * (11.6e9f64 / 14261.55).sqrt();
    let nearest = |want: f64| {
        f.iter()
            .copied()
            .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))
            .unwrap()
    };
    // the main gears at ±3.15 m restrain the twist a little
    let got = nearest(ft1);
    assert!(
        (got - ft1).abs() < 3e-3 * ft1,
        "torsion 1: {got} vs {ft1} Hz"
    );
    assert!(
        (ft1 - 10.2).abs() < 0.05,
        "SPEC.md's uniform first torsion ≈ 10.2 Hz: {ft1}"
    );
    // Model 4 has 7 fuselage coordinates: rigid heave, pitch, roll + 2 + 2
    let n_fus = m
        .coordinates
        .iter()
        .filter(|c| c.name.starts_with("fuselage.q"))
        .count();
    assert_eq!(n_fus, 7);
    let (_, m3) = preset("aircraft-model3", &[]);
    let n3 = m3
        .coordinates
        .iter()
        .filter(|c| c.name.starts_with("fuselage.q"))
        .count();
    assert_eq!(n3, 5, "Model 3: rigid heave, pitch, roll + 2 bending");
}

#[test]
fn identical_left_and_right_paths_give_no_roll() {
    let base = ["simulation.t_end_s=4.0"];
    let (m, r) = run_preset("aircraft-model3", &base);
    let roll = amax(col(&m, &r, "roll"));
    let pitch = amax(col(&m, &r, "pitch"));
    assert!(roll > 1e-3 * pitch, "different paths do roll: {roll} rad");
    let same = [
        "simulation.t_end_s=4.0",
        "paths.right.profile.1.amplitude_m=0.04",
    ];
    for model in ["aircraft-model3", "aircraft-model4"] {
        let (m, r) = run_preset(model, &same);
        let roll = amax(col(&m, &r, "roll"));
        assert!(
            roll < 1e-9 * pitch,
            "{model}: identical paths must keep roll at zero, got {roll} rad (pitch {pitch})"
        );
        let d = col(&m, &r, "left_gear_force")
            .iter()
            .zip(col(&m, &r, "right_gear_force"))
            .fold(0.0f64, |a, (l, r)| a.max((l - r).abs()));
        assert!(
            d < 1e-6 * 6.6e5,
            "{model}: left and right gear forces differ by {d} N"
        );
    }
}

#[test]
fn touch_down_starts_with_the_sink_rate() {
    for m in 1..=4 {
        let name = format!("aircraft-landing-model{m}");
        let (mdl, r) = run_preset(
            &name,
            &["simulation.t_end_s=0.05", "channels.heave.derivative=1"],
        );
        let v0 = col(&mdl, &r, "heave")[0];
        assert!(
            (v0 + 1.2).abs() < 1e-4,
            "{name}: initial heave rate {v0} m/s"
        );
    }
}

#[test]
fn every_seed_run_builds_and_runs() {
    for (name, _) in trackdyn::presets::BUILT_IN {
        if !name.starts_with("aircraft-") {
            continue;
        }
        let (m, r) = run_preset(name, &["simulation.t_end_s=0.5"]);
        for (c, v) in m.channels.iter().zip(&r.values) {
            assert!(v.iter().all(|x| x.is_finite()), "{name}: {}", c.name);
        }
    }
}

#[test]
fn the_seeds_analytic_modal_mean_equals_time_integration() {
    // take-off at 2 m/s² (harmonic profile under constant acceleration: the
    // complex-error-function path) and taxi at 40 km/h, Model 4: the modal
    // closed form against adaptive DOPRI5 at tight tolerances, every channel,
    // relative to the channel's excursion (issue: within 0.5 %)
    // (the exact discretisation is checked alike: both carry the lift ∝ V(t)²)
    for (name, solver) in [
        ("aircraft-takeoff-2.0", "modal"),
        ("aircraft-taxi-40", "modal"),
        ("aircraft-takeoff-2.0", "exact"),
    ] {
        let set = format!("simulation.solver=\"{solver}\"");
        let (ma, ra) = run_preset(name, &[set.as_str()]);
        let (_, rb) = run_preset(
            name,
            &[
                "simulation.solver=\"dopri54\"",
                "simulation.rtol=1e-9",
                "simulation.atol=1e-12",
            ],
        );
        assert_eq!(ra.time.len(), rb.time.len());
        for (c, (a, b)) in ma.channels.iter().zip(ra.values.iter().zip(&rb.values)) {
            let lo = b.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = b.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let scale = (hi - lo).max(1e-12 * hi.abs().max(lo.abs())).max(1e-300);
            let worst = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                worst < 5e-3 * scale,
                "{name} ({solver}): {} differs by {worst:e} (excursion {scale:e})",
                c.name
            );
        }
    }
}

#[test]
fn the_non_linear_gear_bounces_at_touch_down_and_never_pulls() {
    // the seed's equivalent linear tyre pulls the nose wheel down on the
    // rebound; the unilateral tyre lets it leave the runway instead
    let o = ["simulation.t_end_s=1.5"];
    let (m, r) = run_preset("aircraft-landing-model4", &o);
    let lin = col(&m, &r, "nose_gear_force");
    assert!(
        lin.iter().cloned().fold(f64::INFINITY, f64::min) < 0.0,
        "the linear tyre pulls"
    );
    let (m, r) = run_preset("aircraft-landing-nonlinear", &o);
    let nl = col(&m, &r, "nose_gear_force");
    let lo = nl.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(lo >= 0.0, "a unilateral tyre never pulls: {lo} N");
    let airborne = nl.iter().filter(|&&f| f == 0.0).count();
    assert!(
        airborne > 0,
        "the nose wheel leaves the runway on the rebound"
    );
    // and lands again: loaded at the end
    assert!(*nl.last().unwrap() > 5e4);
}
