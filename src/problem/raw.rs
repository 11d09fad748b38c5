//! Serde mirror of the problem TOML, exactly as written in the file (no defaults filled in, no units
//! converted). Unknown keys are refused (`deny_unknown_fields`). See the README for every key. The
//! tables' mirrors live in their files of [`super::tables`] and are re-exported here.
//!
//! The same types generate the problem file's JSON Schema ([`super::schema`]): each field's doc comment
//! is its description, and its `schemars` attributes carry the unit (`x-unit`), the default and the
//! accepted range the validation enforces.

pub use super::tables::design::{RawBaseline, RawDesign, RawJerk};
pub use super::tables::uncertainty::RawUncertainty;
pub use super::tables::{
    RawCar, RawCases, RawComfort, RawCompensation, RawCounterweight, RawDamping, RawDrive,
    RawEmergencyStop, RawHoistway, RawLimits, RawMachine, RawModel, RawObjective, RawRipple,
    RawRope, RawSafety, RawSolver,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A hoistopt problem file: one traction lift (1:1 roping), its design space and its limits. SI units
/// throughout (m, kg, s, N) except `drive.groove_angle` in degrees.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "hoistopt problem file")]
pub struct RawProblem {
    /// Free text shown in reports.
    #[schemars(extend("x-unit" = "-"))]
    pub title: Option<String>,
    /// Project name or number, printed in the report's title block.
    #[schemars(extend("x-unit" = "-"))]
    pub project: Option<String>,
    /// Revision of the calculation (`"A"`, `"2"`), printed in the report's title block.
    #[schemars(extend("x-unit" = "-"))]
    pub revision: Option<String>,
    /// Engineer responsible for the calculation, printed in the report's title block.
    #[schemars(extend("x-unit" = "-"))]
    pub engineer: Option<String>,
    /// The hoistway.
    #[schemars(required)]
    pub hoistway: Option<RawHoistway>,
    /// The car.
    #[schemars(required)]
    pub car: Option<RawCar>,
    /// The drive: rated motion and traction sheave.
    #[schemars(required)]
    pub drive: Option<RawDrive>,
    /// Compensation ropes and pit tension device.
    pub compensation: Option<RawCompensation>,
    /// The counterweight (optional).
    pub counterweight: Option<RawCounterweight>,
    /// Rope and car damping.
    pub damping: Option<RawDamping>,
    /// Rope catalogue entries: a built-in id overrides only the fields given, a new id needs all four
    /// figures.
    #[serde(default)]
    pub rope: Vec<RawRope>,
    /// The design space searched by `solve`.
    #[schemars(required)]
    pub design: Option<RawDesign>,
    /// Reference design (used by `simulate`, `profile`, `sweep`; compared in reports).
    pub baseline: Option<RawBaseline>,
    /// Load cases evaluated.
    pub cases: Option<RawCases>,
    /// Ride-comfort, trip-time and rope-safety limits.
    pub limits: Option<RawLimits>,
    /// What `solve` minimises.
    pub objective: Option<RawObjective>,
    /// Simulator settings.
    pub model: Option<RawModel>,
    /// Ride-quality analysis settings (rate, filters, percentile); absent keys keep the defaults.
    pub comfort: Option<RawComfort>,
    /// Optimiser settings.
    pub solver: Option<RawSolver>,
    pub machine: Option<RawMachine>,
    /// The emergency stop simulated on the coupled model (optional; present = the stop checks run in
    /// `simulate` and `solve`). Needs `[counterweight]` and `[machine]`.
    pub emergency_stop: Option<RawEmergencyStop>,
    /// Uncertain inputs: every combination of the listed values is a scenario; every constraint and
    /// the objective are taken at the worst scenario × load case.
    pub uncertainty: Option<RawUncertainty>,
}
