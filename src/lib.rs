//! hoistopt: design tool for high-speed traction elevator hoisting systems.
//!
//! Layers: [`problem`] (file → validated SI [`problem::Problem`]), [`motion`] (jerk-limited profile),
//! [`rope`] (catalogue, EN 81 safety factors), [`traction`] (EN 81-50 5.11 traction), [`sim`] (Galerkin vibration simulator), [`comfort`]
//! (ride-quality metrics), [`optimize`] (design search), [`report`] (output files).

pub mod cli;
pub mod comfort;
pub mod motion;
pub mod optimize;
pub mod problem;
pub mod report;
pub mod rope;
pub mod sim;
pub mod sweep;
pub mod traction;
