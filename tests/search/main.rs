//! The design search: solve on shipped and synthetic problems, working sets, Pareto, sensitivities, scenarios.
//!
//! One test binary per purpose (few binaries link faster than one per file); each module is one
//! topic, run with `cargo test --release --test search MODULE::`.

#[path = "../hardening/mod.rs"]
mod hardening;

mod axes;
mod optimize_synthetic;
mod optional_tables;
mod pareto;
mod pareto_mass;
mod sensitivity;
mod solve;
mod solve_balance;
mod solve_frame_window;
mod solve_screened_out;
mod solve_stops;
mod stop_price;
mod uncertainty;
mod working_set;
