//! The command line run in temporary directories: outputs, reports, sweeps and shards, signals, schema.
//!
//! One test binary per purpose (few binaries link faster than one per file); each module is one
//! topic, run with `cargo test --release --test runs MODULE::`.

#[path = "../hardening/mod.rs"]
mod hardening;

mod campbell_report;
mod case_labels;
mod cli;
mod cli_init;
mod cli_sweep;
mod cli_sweep_choices;
mod cli_sweep_shards;
mod interrupt;
mod output_sets;
mod problems_simulate;
mod profile_csv_errors;
mod report_render;
mod schema;
mod sheet_outputs;
mod title_block;
mod traction_margin;
mod verdict;
