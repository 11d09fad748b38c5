//! `[damping]`: the rope's Kelvin-Voigt loss time `eta` \[s\] and the car damper (guide shoes, isolation
//! pads) \[N s/m\]; both default to 0 (undamped, conservative) and are not negative.

use crate::problem::errors::Errs;
use crate::problem::plausible::range::{Range, MS};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[damping\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawDamping {
    /// Kelvin-Voigt loss time eta of the rope (0 = undamped, conservative) \[s\].
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = 0.0))]
    pub rope_loss_time: Option<f64>,
    /// Car damper (guide shoes, isolation pads), total over all ropes [N s/m].
    #[schemars(extend("x-unit" = "N s/m", "minimum" = 0.0, "default" = 0.0))]
    pub car: Option<f64>,
}

/// Damping of the rope and the car.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Damping {
    /// Kelvin–Voigt loss time `eta` of the rope \[s\].
    pub rope_loss_time: f64,
    /// Car damper, total over all ropes [N·s/m].
    pub car: f64,
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "damping.rope_loss_time",
        unit: "s",
        // A loss time eta damps mode k by zeta_k = eta omega_k / 2: 0.2 s overdamps every rope mode
        // above 1.6 Hz, which no steel or fibre-core rope does (measured: 0.1 to 10 ms).
        possible: [0.0, 0.2],
        typical: [0.0, 0.05],
        slips: &[MS],
        zero_is_none: false,
    },
    Range {
        key: "damping.car",
        unit: "N s/m",
        possible: [0.0, 1.0e8],
        typical: [0.0, 1.0e6],
        slips: &[],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(d: &RawDamping, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("damping.rope_loss_time", d.rope_loss_time);
    put("damping.car", d.car);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["damping.rope_loss_time", "damping.car"];

/// `[damping]`.
pub(in crate::problem) fn validate_damping(e: &mut Errs, damp: Option<&RawDamping>) -> Damping {
    let damp = damp.cloned().unwrap_or_default();
    let rope_loss_time = damp.rope_loss_time.unwrap_or(0.0);
    let car_damping = damp.car.unwrap_or(0.0);
    e.non_negative("damping.rope_loss_time", rope_loss_time, "s");
    e.non_negative("damping.car", car_damping, "N s/m");
    Damping {
        rope_loss_time,
        car: car_damping,
    }
}
