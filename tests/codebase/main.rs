//! The codebase's own rules: layering, one home per constant, docs that match the code, report budget.
//!
//! One test binary per purpose (few binaries link faster than one per file); each module is one
//! topic, run with `cargo test --release --test codebase MODULE::`.

#[path = "../hardening/mod.rs"]
mod hardening;

mod case_metrics;
mod constraint_names;
mod doc_matches_code;
mod layering;
mod no_process_citations;
mod no_prose_in_optimize;
mod one_home_constants;
mod reports_budget;
mod sizes;

use std::path::{Path, PathBuf};

/// Every `.rs` file below `dir`, in sorted order (the source walk of the text-reading rules).
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}
