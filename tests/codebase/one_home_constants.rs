//! Regression: each limit has one home and every check uses it. The minimum rope count (EN 81-20
//! 5.5.2.2) is `rope::standards::MIN_ROPE_COUNT` in validation, in the `--ropes` flag and in the
//! assessment's `rope_count` constraint; the mode limit of `model.modes` and `--modes` is
//! `problem::MAX_MODES`.

use hoistopt::assess::{evaluate, ConstraintId};
use hoistopt::comfort::ComfortSettings;
use hoistopt::problem::{Problem, MAX_MODES};
use hoistopt::rope::standards::MIN_ROPE_COUNT;
use std::path::Path;
use std::process::Command;

fn seed_text() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn validation_refuses_one_rope_below_the_shared_minimum() {
    assert_eq!(MIN_ROPE_COUNT, 2, "EN 81-20 5.5.2.2: at least two ropes");
    let text = seed_text();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("rope_count") && l.contains('['))
        .expect("design.rope_count line")
        .to_string();
    let bad = text.replacen(&line, "rope_count = [1, 8]", 1);
    assert_ne!(bad, text, "the replacement must apply");
    let err = Problem::from_toml_str(&bad).unwrap_err().to_string();
    assert!(
        err.contains("design.rope_count") && err.contains(&format!("at least {MIN_ROPE_COUNT}")),
        "{err}"
    );
}

#[test]
fn the_rope_count_constraint_uses_the_shared_minimum() {
    let mut p = Problem::from_toml_str(&seed_text()).unwrap();
    p.cases.truncate(1);
    p.model.tail = 0.2;
    let d = p.baseline.clone().unwrap();
    let (ev, _) = evaluate(&p, &d, &p.model, &ComfortSettings::default()).unwrap();
    let c = ev
        .constraints
        .iter()
        .find(|c| c.name == ConstraintId::RopeCount)
        .unwrap();
    assert_eq!(c.limit, f64::from(MIN_ROPE_COUNT));
}

#[test]
fn the_flags_name_the_shared_limits() {
    let dir = tempfile::tempdir().unwrap();
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_hoistopt"))
            .arg("simulate")
            .arg(&file)
            .args(["--out", dir.path().to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&["--ropes", "1"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(&format!("at least {MIN_ROPE_COUNT} ropes")),
        "{e}"
    );
    let over = (MAX_MODES + 1).to_string();
    let o = run(&["--modes", &over]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains(&format!("between 1 and {MAX_MODES}")), "{e}");
}
