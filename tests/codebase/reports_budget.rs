//! The shipped reports fit the project's size budget: everything under `reports/` (every problem's
//! report set and the seed study) together stays below 6 MB (5 MB before the report sets carried
//! the time series of their emergency stops, 0.8 MB over the six sets), so a clone carries the reports without
//! weighing more than the code. The budget is the project's; the measures that keep it are the
//! case CSVs' rate and precision (`report::CSV_RATE_HZ`, `report::CSV_RESOLUTION_REL`), the plots'
//! envelope decimation and compact paths (`report::plot`) and the HTML page linking its plots
//! instead of carrying a second copy (`report::html`). The test reads the files as committed: it
//! fails when a regenerated report set outgrows the budget.

use std::collections::BTreeMap;
use std::path::Path;

/// The project's budget for everything under `reports/` \[bytes\] (6 MB, decimal).
const REPORTS_BUDGET_BYTES: u64 = 6_000_000;

/// Adds the size of every file under `dir` (recursively, hidden files too) to `by_kind`, keyed by
/// the file's extension.
fn sizes(dir: &Path, by_kind: &mut BTreeMap<String, (usize, u64)>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let entry = entry.unwrap();
        let meta = std::fs::symlink_metadata(entry.path()).unwrap();
        if meta.is_dir() {
            sizes(&entry.path(), by_kind);
        } else {
            let name = entry.file_name().to_string_lossy().into_owned();
            let kind = name
                .rsplit_once('.')
                .map_or("(none)", |(_, e)| e)
                .to_string();
            let slot = by_kind.entry(kind).or_default();
            slot.0 += 1;
            slot.1 += meta.len();
        }
    }
}

#[test]
fn shipped_reports_stay_within_the_budget() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
    let mut by_kind = BTreeMap::new();
    sizes(&root, &mut by_kind);
    let total: u64 = by_kind.values().map(|v| v.1).sum();
    let table: String = by_kind
        .iter()
        .map(|(k, (n, b))| format!("\n  {k}: {n} files, {b} B"))
        .collect();
    // Every problem's report is there: a missing set would pass the budget trivially.
    for problem in
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems")).unwrap()
    {
        let path = problem.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert!(
            root.join(&stem).join("results.json").is_file(),
            "reports/{stem}/results.json is missing"
        );
    }
    assert!(
        total < REPORTS_BUDGET_BYTES,
        "reports/ holds {total} B, over the {REPORTS_BUDGET_BYTES} B budget:{table}"
    );
}
