//! `[compensation]`: the compensation ropes' mass per metre over the hoist ropes' \[-\] (1 = full
//! compensation) and the pit tension device's total downward pull \[N\]; both default to 0 (none) and
//! are not negative.

use crate::problem::errors::Errs;
use crate::problem::plausible::range::{Range, KG_WEIGHT, KN, PERCENT};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[compensation\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCompensation {
    /// Compensation rope mass per metre over the total hoist rope mass per metre (1 = full
    /// compensation) [-].
    #[schemars(extend("x-unit" = "-", "minimum" = 0.0, "default" = 0.0))]
    pub mass_ratio: Option<f64>,
    /// Total downward pull of the pit tension device \[N\].
    #[schemars(extend("x-unit" = "N", "minimum" = 0.0, "default" = 0.0))]
    pub tension: Option<f64>,
}

/// Compensation (balance) rope and tension device.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compensation {
    /// Compensation rope mass per metre over total hoist-rope mass per metre [-] (1 = full compensation).
    pub mass_ratio: f64,
    /// Total downward pull of the tension device \[N\].
    pub tension: f64,
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "compensation.mass_ratio",
        unit: "-",
        possible: [0.0, 10.0],
        typical: [0.0, 1.5],
        slips: &[PERCENT],
        zero_is_none: false,
    },
    Range {
        key: "compensation.tension",
        unit: "N",
        possible: [0.0, 1.0e7],
        // A tension weight of 100 kg to 20 t; 0 = no tension device.
        typical: [1.0e3, 2.0e5],
        slips: &[KG_WEIGHT, KN],
        zero_is_none: true,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(c: &RawCompensation, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("compensation.mass_ratio", c.mass_ratio);
    put("compensation.tension", c.tension);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["compensation.mass_ratio", "compensation.tension"];

/// `[compensation]`.
pub(in crate::problem) fn validate_compensation(
    e: &mut Errs,
    comp: Option<&RawCompensation>,
) -> Compensation {
    let comp = comp.cloned().unwrap_or_default();
    let mass_ratio = comp.mass_ratio.unwrap_or(0.0);
    let tension = comp.tension.unwrap_or(0.0);
    e.non_negative("compensation.mass_ratio", mass_ratio, "");
    e.non_negative("compensation.tension", tension, "N");
    Compensation {
        mass_ratio,
        tension,
    }
}
