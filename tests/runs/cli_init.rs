//! `hoistopt init`: the template as a new problem file that `check` accepts; never over a file.

use std::process::Command;

fn hoistopt(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .args(args)
        .output()
        .expect("binary runs")
}

#[test]
fn init_writes_the_template_and_check_accepts_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("my-lift.toml");
    let o = hoistopt(&["init".as_ref(), path.as_os_str()]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    // The file is the shipped template byte for byte (one copy: docs/template.toml).
    let written = std::fs::read_to_string(&path).unwrap();
    assert_eq!(written, include_str!("../../docs/template.toml"));
    let o = hoistopt(&["check".as_ref(), path.as_os_str()]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    // check summarises the template's lift: hoistway.travel = 75 m, drive.speed = 4 m/s,
    // drive.acceleration = 1 m/s^2 (its [hoistway] and [drive] tables).
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.starts_with("valid: Template: hotel lift"), "{out}");
    assert!(out.contains("travel 75.0 m, 4.00 m/s, 1.00 m/s²"), "{out}");
}

#[test]
fn init_refuses_to_overwrite_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.toml");
    std::fs::write(&path, "# my own notes\n").unwrap();
    let o = hoistopt(&["init".as_ref(), path.as_os_str()]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("exists") && err.contains("mine.toml"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "# my own notes\n");
}
