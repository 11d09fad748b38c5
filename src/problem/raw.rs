//! Serde mirror of the problem TOML, exactly as written in the file (no defaults filled in, no units
//! converted). Unknown keys are refused (`deny_unknown_fields`). See the README for every key. The
//! tables' mirrors live in their files of [`super::tables`] and are re-exported here.
//!
//! The same types generate the problem file's JSON Schema ([`super::schema`]): each field's doc comment
//! is its description, and its `schemars` attributes carry the unit (`x-unit`), the default and the
//! accepted range the validation enforces.

use super::defaults::MAX_BALANCE;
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

/// `\[uncertainty\]`: lists of values of uncertain inputs (each 1 to 16 values, at most 64
/// combinations); a list not given keeps the nominal value.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawUncertainty {
    /// Factors multiplying every rope's EA, each in (0, 10] [-].
    #[schemars(extend("x-unit" = "-", "minItems" = 1, "maxItems" = 16))]
    pub axial_stiffness_factor: Option<Vec<f64>>,
    /// Rope loss times replacing damping.rope_loss_time, each >= 0 \[s\].
    #[schemars(extend("x-unit" = "s", "minItems" = 1, "maxItems" = 16))]
    pub rope_loss_time: Option<Vec<f64>>,
    /// Eccentricity phases replacing machine.eccentricity_phase, each finite; needs a
    /// machine.eccentricity \[deg\].
    #[schemars(extend("x-unit" = "deg", "minItems" = 1, "maxItems" = 16))]
    pub eccentricity_phase: Option<Vec<f64>>,
}

/// `\[design\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// Car-frame mass bounds [lower, upper], positive \[kg\].
    #[schemars(
        required,
        extend("x-unit" = "kg", "minItems" = 2, "maxItems" = 2, "items" = {"type": "number", "exclusiveMinimum": 0.0})
    )]
    pub frame_mass: Option<Vec<f64>>,
    /// Rope count bounds [lower, upper], inclusive, lower at least 2 (EN 81-20 5.5.2.2) [-].
    #[schemars(
        required,
        extend("x-unit" = "-", "minItems" = 2, "maxItems" = 2, "items" = {"type": "integer", "minimum": 2})
    )]
    pub rope_count: Option<Vec<i64>>,
    /// Rope ids to choose from (at least one).
    #[schemars(required, extend("x-unit" = "-", "minItems" = 1))]
    pub ropes: Option<Vec<String>>,
    /// Jerk bounds [lower, upper], positive [m/s³].
    #[schemars(
        required,
        extend("x-unit" = "m/s^3", "minItems" = 2, "maxItems" = 2, "items" = {"type": "number", "exclusiveMinimum": 0.0})
    )]
    pub jerk: Option<Vec<f64>>,
    /// "uniform" (one jerk) or "corners" (four independent corner jerks).
    #[schemars(extend("x-unit" = "-", "default" = "uniform", "enum" = ["uniform", "corners"]))]
    pub jerk_mode: Option<String>,
    /// Counterweight balance ratio bounds [lower, upper] in [0, 1] [-]: `solve` chooses `q` (counterweight =
    /// cabin + frame + q * rated load) instead of `counterweight.balance`; needs `[counterweight]`
    /// without `mass`.
    #[schemars(extend(
        "x-unit" = "-",
        "minItems" = 2,
        "maxItems" = 2,
        "items" = {"type": "number", "minimum": 0.0, "maximum": MAX_BALANCE}
    ))]
    pub balance: Option<Vec<f64>>,
}

/// One jerk or four corner jerks [m/s³].
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum RawJerk {
    /// One jerk for every corner of the profile [m/s³].
    One(#[schemars(extend("exclusiveMinimum" = 0.0))] f64),
    /// Four corner jerks [j1, j2, j3, j4] [m/s³].
    Four(
        #[schemars(extend("minItems" = 4, "maxItems" = 4, "items" = {"type": "number", "exclusiveMinimum": 0.0}))]
         Vec<f64>,
    ),
}

/// `\[baseline\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawBaseline {
    /// Car-frame mass of the reference design \[kg\].
    #[schemars(required, extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub frame_mass: Option<f64>,
    /// Number of hoist ropes, at least 2 (EN 81-20 5.5.2.2) [-].
    #[schemars(required, extend("x-unit" = "-", "minimum" = 2))]
    pub rope_count: Option<i64>,
    /// Rope id of the reference design.
    #[schemars(required, extend("x-unit" = "-"))]
    pub rope: Option<String>,
    /// One jerk, or four corner jerks [j1, j2, j3, j4] [m/s³].
    #[schemars(required, extend("x-unit" = "m/s^3"))]
    pub jerk: Option<RawJerk>,
}
