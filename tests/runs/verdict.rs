//! One verdict: every check a shipped report marks FAIL is named in its recommendation sentence, a
//! report never says "meets" beside a FAIL, and `results.json` lists every failing reported-only check
//! in `warnings` (with value, limit and case).

use std::path::{Path, PathBuf};

fn report_dirs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("reports/ exists")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("report.md").is_file() && p.join("results.json").is_file())
        .collect();
    dirs.sort();
    dirs
}

/// The recommendation sentence: the first paragraph after `## Recommendation`.
fn headline(md: &str) -> String {
    let start = md
        .find("## Recommendation")
        .expect("a Recommendation section");
    md[start..]
        .lines()
        .skip(1)
        .skip_while(|l| l.trim().is_empty())
        .take_while(|l| !l.trim().is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The name a FAIL line's check carries in the headline.
fn check_name(line: &str) -> Result<String, String> {
    let t = line.trim();
    // A row of the Stops table that fails on a reported-only check is named by that check, which the
    // headline gives with the number of stops it fails in and the worst of them.
    if t.starts_with('|') && t.contains("(rope slip, reported only)") {
        return Ok("stop_traction".to_string());
    }
    if t.starts_with('|') && t.contains("(slack rope, reported only)") {
        return Ok("stop_slack".to_string());
    }
    if let Some(row) = t.strip_prefix('|') {
        let first = row.split('|').next().unwrap_or("").trim();
        // A label in words with its key beside it, "Rope safety factor (`safety_factor`)": the key.
        let key = first
            .split('`')
            .nth(1)
            .filter(|_| first.matches('`').count() >= 2);
        return Ok(key.unwrap_or(first).to_string());
    }
    if t.starts_with("Dynamic traction margin") {
        return Ok("traction:dynamic".to_string());
    }
    Err(format!("a FAIL line of unknown form: {t}"))
}

#[test]
fn every_fail_of_a_shipped_report_is_named_in_its_headline() {
    let dirs = report_dirs();
    assert!(dirs.len() >= 6, "shipped reports: {dirs:?}");
    for dir in &dirs {
        let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
        let head = headline(&md);
        let mut fails = 0;
        for line in md
            .lines()
            .filter(|l| l.contains("FAIL") && !head.contains(l.trim()))
        {
            fails += 1;
            let name = check_name(line).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
            assert!(
                head.contains(&name),
                "{}: \"{name}\" fails but the recommendation does not name it:\n{head}",
                dir.display()
            );
        }
        if fails > 0 {
            assert!(
                !head.contains(" meets the rope safety") && !head.contains("it meets"),
                "{}: the recommendation says \"meets\" beside a FAIL:\n{head}",
                dir.display()
            );
        }
    }
}

#[test]
fn results_name_every_failing_check_and_warn_of_each_reported_only_one() {
    for dir in report_dirs() {
        let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
        let head = headline(&md);
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap())
                .unwrap();
        let warnings = doc["warnings"]
            .as_array()
            .unwrap_or_else(|| panic!("{}: results.json has no warnings array", dir.display()));
        for c in doc["recommended"]["constraints"].as_array().unwrap() {
            if c["pass"] == false {
                let name = c["name"].as_str().unwrap();
                assert!(head.contains(name), "{}: {name} not named", dir.display());
            }
        }
        let dynamic = &doc["recommended"]["traction"]["dynamic"];
        let is_constraint = doc["problem"]["limits"]["dynamic_traction"] == true;
        let failing = dynamic.is_object() && dynamic["pass"] == false && !is_constraint;
        let listed: Vec<&serde_json::Value> = warnings
            .iter()
            .filter(|w| w["check"] == "traction:dynamic")
            .collect();
        assert_eq!(listed.len(), usize::from(failing), "{}", dir.display());
        if let Some(w) = listed.first() {
            // The entry carries the figures the traction section prints.
            assert_eq!(w["value"], dynamic["ratio"]);
            assert_eq!(w["limit"], dynamic["e_f_alpha"]);
            assert_eq!(w["case"], dynamic["case"]);
            assert!(w["margin"].as_f64().unwrap() < 0.0);
        }
        // The groove pressure (reported only unless limits.groove_pressure) is warned of exactly when
        // the calculation sheet's figure exceeds its limit (reports written before the sheet have no
        // `installation`).
        let sheet = &doc["installation"];
        if sheet.is_object() {
            let failing = sheet["groove_pressure_pass"] == false
                && doc["problem"]["limits"]["groove_pressure"] != true;
            let listed = warnings
                .iter()
                .filter(|w| w["check"] == "groove_pressure")
                .count();
            assert_eq!(listed, usize::from(failing), "{}", dir.display());
        }
        for w in warnings {
            let check = w["check"].as_str().unwrap();
            assert!(head.contains(check), "{}: {check} not named", dir.display());
        }
    }
}
