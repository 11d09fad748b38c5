//! The title block of the design report: the optional `project`, `revision` and `engineer` keys and
//! the date, `SOURCE_DATE_EPOCH`'s day when it is set (the reproducible-build convention,
//! <https://reproducible-builds.org/specs/source-date-epoch/>), so that two runs give the same bytes.

use crate::hardening::{seed_text, text};
use hoistopt::api::ProblemBuilder;
use std::path::Path;
use std::process::{Command, Output};

/// The seed lift with 2 or 3 seed-13 ropes (the rope rules close both: EN 81-20 asks S ≥ 16 for two
/// ropes and 12 for three, the seed rope gives about 7 and 10), so that `solve` evaluates one design
/// and writes the whole report quickly.
fn quick(b: ProblemBuilder) -> ProblemBuilder {
    b.set("design.ropes", vec!["seed-13"])
        .set("design.rope_count", vec![2, 3])
        .set("cases.load_fractions", vec![1.0])
        .set("cases.directions", vec!["up"])
}

fn solve(dir: &Path, b: ProblemBuilder, epoch: &str) -> Output {
    let file = dir.join("p.toml");
    std::fs::write(&file, b.to_toml_string()).unwrap();
    // Run inside `dir` with relative paths: the report names the problem file as given.
    Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .current_dir(dir)
        .args(["solve", "p.toml", "--out", "out", "--progress", "never"])
        .env("SOURCE_DATE_EPOCH", epoch)
        .output()
        .unwrap()
}

#[test]
fn the_title_block_carries_the_keys_and_the_source_date() {
    let dir = tempfile::tempdir().unwrap();
    let b = quick(ProblemBuilder::from_toml_str(&seed_text()))
        .set("project", "Tower & <annex>, lift 3")
        .set("revision", "B")
        .set("engineer", "A. N. Engineer");
    // 1798070400 s after the epoch is 2026-12-24 00:00 UTC (`date -u -d @1798070400 +%F`).
    let o = solve(dir.path(), b, "1798070400");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let md = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    // The user's text is escaped as every other user text of report.md (no raw HTML).
    assert!(
        md.contains("| Tower &amp; &lt;annex&gt;, lift 3 | B | A. N. Engineer | 2026-12-24 | `"),
        "{md}"
    );
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    assert!(
        html.contains("<td>Tower &amp; &lt;annex&gt;, lift 3</td>"),
        "{html}"
    );
    assert!(html.contains("<td>2026-12-24</td>"));
}

#[test]
fn without_the_keys_the_block_shows_dashes_and_reruns_are_byte_identical() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let seed = || quick(ProblemBuilder::from_toml_str(&seed_text()));
    // Epoch 0 is 1970-01-01 UTC.
    let (oa, ob) = (solve(a.path(), seed(), "0"), solve(b.path(), seed(), "0"));
    assert_eq!(oa.status.code(), Some(1), "{}", text(&oa));
    assert_eq!(ob.status.code(), Some(1), "{}", text(&ob));
    let read = |d: &Path, f: &str| std::fs::read(d.join("out").join(f)).unwrap();
    for f in ["report.md", "report.html", "results.json"] {
        assert!(read(a.path(), f) == read(b.path(), f), "{f} differs");
    }
    let md = String::from_utf8(read(a.path(), "report.md")).unwrap();
    assert!(md.contains("| – | – | – | 1970-01-01 | `"), "{md}");
}

#[test]
fn a_malformed_source_date_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let o = solve(
        dir.path(),
        quick(ProblemBuilder::from_toml_str(&seed_text())),
        "yesterday",
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("SOURCE_DATE_EPOCH = \"yesterday\"") && t.contains("whole number of seconds"),
        "{t}"
    );
    assert!(!dir.path().join("out").exists(), "no report on bad input");
}

#[test]
fn a_title_key_of_the_wrong_type_is_refused_naming_key_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.toml");
    let b = ProblemBuilder::from_toml_str(&seed_text()).set("revision", 2);
    std::fs::write(&file, b.to_toml_string()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .arg("check")
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("revision") && t.contains("quoted text"), "{t}");
}
