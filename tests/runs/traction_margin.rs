//! One traction margin on the report: the Traction (EN 81-50 5.11) table's `margin` column is the
//! margin of the ratio, `e^(fα) − ratio` for a `≤` condition and `ratio − e^(fα)` for a `≥` one,
//! the same figure the checks table gives for that condition, and the ratio's fraction of its limit
//! is a separately headed `ratio / e^(fα)` column: no row carries two different margins.

use crate::hardening::{seed_text, text};
use hoistopt::api::ProblemBuilder;
use std::process::Command;

/// Cells of a Markdown table row (without the outer pipes).
fn cells(row: &str) -> Vec<String> {
    let t = row.trim().trim_start_matches('|').trim_end_matches('|');
    t.split('|').map(|c| c.trim().to_string()).collect()
}

fn num(cell: &str) -> f64 {
    cell.trim_start_matches('+')
        .replace('−', "-")
        .parse()
        .unwrap_or_else(|_| panic!("not a number: {cell}"))
}

#[test]
fn every_traction_row_has_one_margin_that_of_the_checks_table() {
    // The seed lift with 2 or 3 seed-13 ropes: the rope rules close both combinations, so `solve`
    // evaluates one design and writes the whole report quickly (exit 1, infeasible).
    let dir = tempfile::tempdir().unwrap();
    let b = ProblemBuilder::from_toml_str(&seed_text())
        .set("design.ropes", vec!["seed-13"])
        .set("design.rope_count", vec![2, 3])
        .set("cases.load_fractions", vec![1.0])
        .set("cases.directions", vec!["up"]);
    let file = dir.path().join("p.toml");
    std::fs::write(&file, b.to_toml_string()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .current_dir(dir.path())
        .args(["solve", "p.toml", "--out", "out", "--progress", "never"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let md = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();

    let start = md
        .find("## Traction (EN 81-50 5.11)")
        .expect("the report has the traction section");
    let section = &md[start..];
    let lines: Vec<&str> = section.lines().filter(|l| l.starts_with('|')).collect();
    let head = cells(lines[0]);
    // Exactly one column is a margin; the fraction of the limit is headed as such.
    assert_eq!(
        head.iter().filter(|h| h.contains("margin")).count(),
        1,
        "{head:?}"
    );
    let col = |name: &str| {
        head.iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}: {head:?}"))
    };
    let (c_lim, c_ratio, c_rule, c_margin, c_frac) = (
        col("e^(fα)"),
        col("ratio"),
        col("rule"),
        col("margin"),
        col("ratio / e^(fα)"),
    );
    let rows: Vec<Vec<String>> = lines[2..]
        .iter()
        .take_while(|l| l.contains("(`traction:"))
        .map(|l| cells(l))
        .collect();
    assert!(rows.len() >= 3, "{section}");
    for r in &rows {
        let (lim, ratio, margin, frac) = (
            num(&r[c_lim]),
            num(&r[c_ratio]),
            num(&r[c_margin]),
            num(&r[c_frac]),
        );
        // The margin of the ratio (closed form from the row's own figures, each printed to three
        // decimals: within 1.5e-3).
        let want = if r[c_rule] == "≤" {
            lim - ratio
        } else {
            ratio - lim
        };
        assert!(
            (margin - want).abs() <= 1.5e-3,
            "{r:?}: margin {margin} vs {want}"
        );
        assert!(
            (frac - ratio / lim).abs() <= 2e-3,
            "{r:?}: {frac} vs {}",
            ratio / lim
        );
        // The checks table's row of the same condition (its key in backticks) gives the same
        // margin (to the rounding of the two tables).
        let key = r[0].split('`').nth(1).expect("a label with its key");
        let check = md
            .lines()
            .find(|l| l.contains(&format!("(`{key}`)")) && !section.contains(*l))
            .unwrap_or_else(|| panic!("no checks-table row of {key}"));
        let cc = cells(check);
        let m = cc
            .iter()
            .rev()
            .find(|c| c.starts_with('+') || c.starts_with('−') || c.starts_with('-'))
            .map(|c| num(c))
            .unwrap_or_else(|| panic!("no margin in {check}"));
        assert!(
            (m - margin).abs() <= 1.5e-3,
            "{key}: checks {m}, traction {margin}"
        );
    }
}
