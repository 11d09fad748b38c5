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
