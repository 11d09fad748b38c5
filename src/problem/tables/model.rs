//! `[model]`: the simulator's settings, the number of Galerkin modes \[-\] (1 to the simulator's
//! maximum), the integration step \[s\] (at most 0.02 s: coarser steps cannot resolve the rope's first
//! mode) and the settling time simulated after arrival \[s\] (not negative).

use crate::problem::defaults::{MAX_MODES, MAX_TIME_STEP_S};
use crate::problem::errors::{fmt_num, Errs};
use crate::problem::plausible::range::{Range, MS};
use crate::problem::ModelSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[model\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    /// Galerkin modes N [-].
    #[schemars(extend(
        "x-unit" = "-",
        "minimum" = 1,
        "maximum" = MAX_MODES,
        "default" = ModelSettings::default().modes
    ))]
    pub modes: Option<i64>,
    /// Integration step \[s\].
    #[schemars(extend(
        "x-unit" = "s",
        "exclusiveMinimum" = 0.0,
        "maximum" = MAX_TIME_STEP_S,
        "default" = ModelSettings::default().time_step
    ))]
    pub time_step: Option<f64>,
    /// Settling time simulated after arrival \[s\].
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = ModelSettings::default().tail))]
    pub tail: Option<f64>,
}

/// `[model]`.
pub(in crate::problem) fn validate_model(e: &mut Errs, md: Option<&RawModel>) -> ModelSettings {
    let md = md.cloned().unwrap_or_default();
    let defaults = ModelSettings::default();
    let modes = md.modes.unwrap_or(defaults.modes as i64);
    if !(1..=MAX_MODES).contains(&modes) {
        e.push(
            "model.modes",
            format!("{modes}: must be between 1 and {MAX_MODES}"),
        );
    }
    let time_step = md.time_step.unwrap_or(defaults.time_step);
    if e.positive("model.time_step", time_step, "s") && time_step > MAX_TIME_STEP_S {
        e.push(
            "model.time_step",
            format!(
                "{} s: must not exceed {MAX_TIME_STEP_S} s (too coarse to resolve the rope's first mode)",
                fmt_num(time_step)
            ),
        );
    }
    let tail = md.tail.unwrap_or(defaults.tail);
    e.non_negative("model.tail", tail, "s");

    ModelSettings {
        modes: modes as usize,
        time_step,
        tail,
    }
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "model.time_step",
        unit: "s",
        possible: [1.0e-6, 0.02],
        typical: [1.0e-4, 0.005],
        slips: &[MS],
        zero_is_none: false,
    },
    Range {
        key: "model.tail",
        unit: "s",
        possible: [0.0, 120.0],
        typical: [0.0, 10.0],
        slips: &[MS],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(m: &RawModel, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("model.time_step", m.time_step);
    put("model.tail", m.tail);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["model.modes", "model.time_step", "model.tail"];
