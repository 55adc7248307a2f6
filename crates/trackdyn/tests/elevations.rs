//! Profiles from an elevation record at a constant station spacing
//! (`kind = "elevations"`): the spline passes through every record at
//! `start_m + k·spacing_m` in metres (feet converted exactly), a header and
//! comments are skipped, the file's bytes are in the scenario hash, and bad
//! files and keys are errors naming the key, the file and the line.

use std::path::{Path, PathBuf};
use trackdyn::scenario::Loaded;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trackdyn-elevations-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scenario(profile: &str) -> String {
    let example =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/quarter_car_harmonic.toml");
    let text = std::fs::read_to_string(example).unwrap();
    // the example's road: replace its profile by the elevation record
    let start = text
        .find("[[paths.profile]]")
        .expect("the example has a profile");
    let end = text[start..]
        .find("\n[[")
        .map_or(text.len(), |e| start + e + 1);
    format!("{}{profile}\n{}", &text[..start], &text[end..])
}

fn load(d: &Path, profile: &str) -> Result<Loaded, String> {
    Loaded::from_str(&scenario(profile), "x.toml", d.to_path_buf(), &[]).map_err(|e| e.to_string())
}

#[test]
fn the_profile_passes_through_every_record_in_metres() {
    let d = dir("ok");
    let z_ft: Vec<f64> = (0..40)
        .map(|k| 0.01 * ((k * 7 % 11) as f64 - 5.0))
        .collect();
    let mut text = String::from("# runway 09L centreline, survey 2026\nStation  Elevation\n");
    for (k, z) in z_ft.iter().enumerate() {
        text += &format!("{:.2}\t{z}\n", 10.0 + 0.5 * k as f64);
    }
    std::fs::write(d.join("rw.txt"), &text).unwrap();
    let l = load(
        &d,
        "[[paths.profile]]\nkind = \"elevations\"\nfile = \"rw.txt\"\nspacing_m = 0.5\nstart_m = 10.0\nunit = \"ft\"\ncolumn = 2",
    )
    .unwrap();
    let m = l.build().unwrap();
    let p = &m.paths[0].profile;
    for (k, z) in z_ft.iter().enumerate() {
        let x = 10.0 + 0.5 * k as f64;
        assert!(
            (p.z(x) - z * 0.3048).abs() < 1e-15,
            "station {x}: {} against {}",
            p.z(x),
            z * 0.3048
        );
    }
    // held flat outside, and the hash sees the file's bytes
    assert_eq!(p.z(0.0), z_ft[0] * 0.3048);
    let h1 = l.hash();
    std::fs::write(d.join("rw.txt"), text.replace("\t0.05\n", "\t0.06\n")).unwrap();
    let h2 = load(
        &d,
        "[[paths.profile]]\nkind = \"elevations\"\nfile = \"rw.txt\"\nspacing_m = 0.5\nstart_m = 10.0\nunit = \"ft\"\ncolumn = 2",
    )
    .unwrap()
    .hash();
    assert_ne!(h1, h2);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_records_and_keys_name_the_key_the_file_and_the_line() {
    let d = dir("bad");
    std::fs::write(d.join("a.txt"), "1.0\n2.0\nx\n").unwrap();
    std::fs::write(d.join("one.txt"), "header\n1.0\n").unwrap();
    let build = |p: &str| match load(&d, p) {
        Err(e) => e,
        Ok(l) => match l.build() {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted: {p}"),
        },
    };
    let e = build("[[paths.profile]]\nkind = \"elevations\"\nfile = \"a.txt\"\nspacing_m = 0.25");
    assert!(
        e.contains("profile[0].file") && e.contains("a.txt:3"),
        "{e}"
    );
    let e = build("[[paths.profile]]\nkind = \"elevations\"\nfile = \"one.txt\"\nspacing_m = 0.25");
    assert!(e.contains("at least 2"), "{e}");
    let e = build("[[paths.profile]]\nkind = \"elevations\"\nfile = \"a.txt\"\nspacing_m = 0.0");
    assert!(e.contains("profile[0].spacing_m"), "{e}");
    let e = build(
        "[[paths.profile]]\nkind = \"elevations\"\nfile = \"a.txt\"\nspacing_m = 0.25\ncolumn = 0",
    );
    assert!(e.contains("profile[0].column"), "{e}");
    let e = build(
        "[[paths.profile]]\nkind = \"elevations\"\nfile = \"a.txt\"\nspacing_m = 0.25\ncolumn = 2",
    );
    assert!(e.contains("a.txt") && e.contains("column"), "{e}");
    let e = build("[[paths.profile]]\nkind = \"elevations\"\nfile = \"a.txt\"\nspacing_m = 0.25\nunit = \"yd\"");
    assert!(e.contains("unit") || e.contains("yd"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}
