//! Reference physics: closed forms, the lumped and two-chain references, published worked examples.
//!
//! One test binary per purpose (few binaries link faster than one per file); each module is one
//! topic, run with `cargo test --release --test reference MODULE::`.

#[path = "../hardening/mod.rs"]
mod hardening;

mod campbell;
mod comfort_signals;
mod coupled_reference;
mod drive_model;
mod dynamic_traction;
mod installation;
mod lumped_reference;
mod motion_profile;
mod ride_excitation;
mod sheet;
mod sim_reference;
mod standards;
mod step_schedule;
mod stops;
mod traction;
mod vacuous_vibration;
mod weighted_plot;
