//! End-to-end runs of `hoistopt sweep --set` with word and true/false keys (`drive.stall_protection`,
//! `limits.dynamic_traction`, `drive.hardened`, `drive.groove`): the values reach the problem file,
//! `sweep.csv` prints them as written, and wrong values end with exit 2 naming the key.

use crate::hardening;
use crate::hardening::Edit;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The seed problem with its one nominal scenario (the shipped file without `[uncertainty]`): these
/// tests count one row and one plot per case.
fn seed() -> PathBuf {
    hardening::seed_nominal_path()
}

fn sweep(file: &Path, args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .arg("sweep")
        .arg(file)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `sweep.csv` as rows keyed by column name.
fn read_csv(dir: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).expect("sweep.csv written");
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            names
                .iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

#[test]
fn words_and_booleans_are_swept_and_printed_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stall");
    let o = sweep(
        &seed(),
        &[
            "--set",
            "drive.stall_protection=rope-slip,safety-device",
            "--set",
            "limits.dynamic_traction=false,true",
            "--case",
            "up-1.00",
        ],
        &out,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = read_csv(&out);
    let got: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| {
            (
                r["drive.stall_protection"].as_str(),
                r["limits.dynamic_traction"].as_str(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("rope-slip", "false"),
            ("rope-slip", "true"),
            ("safety-device", "false"),
            ("safety-device", "true")
        ]
    );
    // Both keys decide static checks and constraints only: the simulated trip is the same at every
    // point (same inputs to the simulator, deterministic), so every printed metric agrees exactly.
    for r in &rows[1..] {
        for col in [
            "vibration_pp_max_mps2",
            "peak_accel_vib_mps2",
            "max_tension_n",
        ] {
            assert_eq!(r[col], rows[0][col], "{col}");
        }
    }
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(md.contains("| safety-device | true |"), "{md}");
}

#[test]
fn hardened_v_groove_is_settable() {
    // A hardened V groove of 40 deg (inside the EN 81-50 V range 35-50 deg) without an undercut angle
    // and without a seat angle (U grooves only); set unhardened, it needs its undercut angle for the
    // traction check (with a counterweight).
    let text = std::fs::read_to_string(seed())
        .unwrap()
        .edit("groove = \"u-undercut\"", "groove = \"v\"\nhardened = true")
        .edit("groove_angle = 95.0", "groove_angle = 40.0")
        .edit("seat_angle = 30.0", "");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("v.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let o = sweep(
        &file,
        &["--set", "drive.hardened=true", "--case", "down-0.00"],
        &out,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = read_csv(&out);
    let h: Vec<&str> = rows.iter().map(|r| r["drive.hardened"].as_str()).collect();
    assert_eq!(h, ["true"]);
    let o = sweep(
        &file,
        &["--set", "drive.hardened=false"],
        &dir.path().join("out2"),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("drive.undercut_angle"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn wrong_words_end_with_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str); 4] = [
        // The seed's 95 deg groove angle is an undercut angle, outside the V range 35-50 deg.
        ("drive.groove=v", "drive.groove_angle"),
        ("drive.stall_protection=brake", "drive.stall_protection"),
        ("drive.speed=fast", "drive.speed"),
        ("drive.speed=1,fast", "drive.speed=1,fast"),
    ];
    for (i, (set, named)) in cases.iter().enumerate() {
        let o = sweep(&seed(), &["--set", set], &dir.path().join(i.to_string()));
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(named), "{set}: {}", stderr(&o));
    }
    // Shard files hold numbers only: refused, not written half.
    let o = sweep(
        &seed(),
        &[
            "--set",
            "drive.stall_protection=rope-slip",
            "--shard",
            "1/2",
        ],
        &dir.path().join("shard"),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--shard"), "{}", stderr(&o));
}
