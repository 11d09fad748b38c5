//! hoistopt: design tool for high-speed traction elevator hoisting systems.
//!
//! Layers, each depending only on the ones before it: [`problem`] (file → validated SI
//! [`problem::Problem`], [`sweep`] key assignments), the physics ([`consts`], [`motion`] jerk-limited
//! profile, [`rope`] catalogue and EN 81 safety factors, [`sim`] Galerkin vibration simulator,
//! [`comfort`] ride-quality metrics, [`traction`] EN 81-50 5.11 traction, [`installation`] the
//! roping, both sides, compensation and sheave with their derived masses and forces), [`assess`] (the evaluation of one design over every load case,
//! shared by simulate, sweep and solve), [`optimize`] (design search), [`report`] (output files),
//! [`api`] (the entry points: load, check, simulate, solve, sweep, a problem builder). The command
//! line (commands, exit codes) is the binary's (`src/main.rs`, `src/cli.rs`) over [`api`].

pub mod api;
pub mod assess;
pub mod comfort;
pub mod consts;
pub mod installation;
pub mod landing;
pub mod motion;
pub mod optimize;
pub mod problem;
pub mod quantity;
pub mod report;
pub mod rope;
pub mod sheet;
pub mod sim;
pub mod stop;
pub mod sweep;
pub mod traction;
