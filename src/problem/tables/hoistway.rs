//! `[hoistway]`: the travel `H` \[m\], the top span `l_top` from the sheave departure point to the car
//! hitch with the car at the top landing \[m\], and the compensation loop `l_pit` below the car at the
//! bottom landing \[m\] (docs/model.md §1). The travel and the top span are required and positive;
//! the pit loop defaults to 0 and is not negative.

use crate::problem::errors::Errs;
use crate::problem::plausible::range::{Range, MM};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[hoistway\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawHoistway {
    /// Travel H, bottom to top landing \[m\].
    #[schemars(required, extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub travel: Option<f64>,
    /// Unstretched rope from the sheave departure point to the car hitch with the car at the top
    /// landing, l_top \[m\].
    #[schemars(required, extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub top_span: Option<f64>,
    /// Compensation rope hanging below the car with the car at the bottom landing, l_pit \[m\].
    #[schemars(extend("x-unit" = "m", "minimum" = 0.0, "default" = 0.0))]
    pub pit_loop: Option<f64>,
}

/// Hoistway geometry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hoistway {
    /// Travel `H`, bottom to top landing \[m\].
    pub travel: f64,
    /// `l_top`: unstretched rope from the sheave departure point to the car hitch, car at the top landing \[m\].
    pub top_span: f64,
    /// `l_pit`: compensation rope hanging below the car with the car at the bottom landing \[m\].
    pub pit_loop: f64,
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "hoistway.travel",
        unit: "m",
        possible: [0.5, 1500.0],
        typical: [3.0, 800.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "hoistway.top_span",
        unit: "m",
        possible: [0.1, 500.0],
        typical: [0.5, 60.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "hoistway.pit_loop",
        unit: "m",
        possible: [0.0, 500.0],
        typical: [0.0, 30.0],
        slips: &[MM],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(h: &RawHoistway, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("hoistway.travel", h.travel);
    put("hoistway.top_span", h.top_span);
    put("hoistway.pit_loop", h.pit_loop);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["hoistway.pit_loop"];

/// `[hoistway]`, and the travel as the file gives it (`None` when missing: the rules that compare
/// with it are then left out; the missing key is an error already recorded).
pub(in crate::problem) fn validate_hoistway(
    e: &mut Errs,
    hw: Option<&RawHoistway>,
) -> (Hoistway, Option<f64>) {
    let hw = hw.cloned().unwrap_or_default();
    let travel = e.req("hoistway.travel", &hw.travel, "m");
    let top_span = e.req("hoistway.top_span", &hw.top_span, "m");
    let pit_loop = hw.pit_loop.unwrap_or(0.0);
    travel.map(|x| e.positive("hoistway.travel", x, "m"));
    top_span.map(|x| e.positive("hoistway.top_span", x, "m"));
    e.non_negative("hoistway.pit_loop", pit_loop, "m");
    let hoistway = Hoistway {
        travel: travel.unwrap_or_default(),
        top_span: top_span.unwrap_or_default(),
        pit_loop,
    };
    (hoistway, travel)
}
