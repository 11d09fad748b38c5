//! Problem files: validation, plausibility warnings, random and fuzzed files, work limits.
//!
//! One test binary per purpose (few binaries link faster than one per file); each module is one
//! topic, run with `cargo test --release --test input MODULE::`.

#[path = "../hardening/mod.rs"]
mod hardening;

mod api_problems;
mod design_fields;
mod plausibility;
mod pp_dead_band;
mod problem_validation;
mod random_problem_files;
mod sheet_keys;
mod table_keys;
mod work_limits;
