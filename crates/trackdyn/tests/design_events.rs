//! Discrete profile events (1-cosine bump and dip, repair patch) through a
//! scenario: the profile a wheel sees is the events' closed form, and bad
//! events are refused with their key path.

use std::f64::consts::PI;
use std::path::PathBuf;
use trackdyn::analysis::{run, Cancel, NoProgress};
use trackdyn::scenario::Loaded;

fn example() -> (String, PathBuf) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let text = std::fs::read_to_string(dir.join("quarter_car_events.toml")).unwrap();
    (text, dir)
}

/// The three events of the example, by their definitions.
fn expected(x: f64) -> f64 {
    let cos1 = |x0: f64, l: f64, h: f64| {
        if (x0..=x0 + l).contains(&x) {
            0.5 * h * (1.0 - (2.0 * PI * (x - x0) / l).cos())
        } else {
            0.0
        }
    };
    let patch = |x0: f64, l: f64, h: f64, r: f64| {
        let u = x - x0;
        if !(0.0..=l).contains(&u) {
            0.0
        } else if u < r {
            0.5 * h * (1.0 - (PI * u / r).cos())
        } else if u > l - r {
            0.5 * h * (1.0 - (PI * (l - u) / r).cos())
        } else {
            h
        }
    };
    cos1(20.0, 5.0, 0.02) + cos1(40.0, 2.0, -0.01) + patch(60.0, 10.0, -0.015, 1.5)
}

#[test]
fn a_wheel_runs_over_the_events_as_defined() {
    let (text, dir) = example();
    let loaded = Loaded::from_str(&text, "quarter_car_events.toml", dir, &[]).unwrap();
    let r = run::run(&loaded, &Default::default(), &NoProgress, Cancel::NEVER).unwrap();
    let c = r
        .model
        .channels
        .iter()
        .position(|c| c.name.contains("profile"))
        .expect("a profile channel");
    let mut worst = 0.0f64;
    for (t, z) in r.result.time.iter().zip(&r.result.values[c]) {
        worst = worst.max((z - expected(20.0 * t)).abs());
    }
    assert!(worst < 1e-12, "largest difference {worst} m");
    // the body feels the bump: its acceleration is not zero
    let a = r
        .model
        .channels
        .iter()
        .position(|c| c.name == "body.acceleration")
        .unwrap();
    let peak = r.result.values[a]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.1, "{peak}");
}

/// The message of the first error reading or building `text`.
fn error_of(text: &str, dir: PathBuf) -> String {
    match Loaded::from_str(text, "x.toml", dir, &[]) {
        Err(e) => e.to_string(),
        Ok(l) => match trackdyn::scenario::build::build(&l.scenario, &l.base_dir) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted: {text}"),
        },
    }
}

#[test]
fn bad_events_are_refused_with_their_key_path() {
    let (text, dir) = example();
    let msg = error_of(
        &text.replace("length_m = 5.0", "length_m = 0.0"),
        dir.clone(),
    );
    assert!(
        msg.contains("paths.road.profile[0]") && msg.contains("length_m"),
        "{msg}"
    );
    let msg = error_of(&text.replace("ramp_m = 1.5", "ramp_m = 6.0"), dir);
    assert!(
        msg.contains("paths.road.profile[2]") && msg.contains("ramps"),
        "{msg}"
    );
}
