//! `[cases]`: the load cases, every travel direction (`"up"`, `"down"`) × every fraction of the rated
//! load in \[0, 1.25\] \[-\] (EN 81-20 tests with 125 % of the rated load), none twice and none two
//! with the same two-decimal label.

use crate::problem::defaults::MAX_LOAD_FRACTION;
use crate::problem::errors::{fmt_num, Errs};
use crate::problem::plausible::range::{hint_in, Range, PERCENT};
use crate::problem::TravelDirection;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// `\[cases\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCases {
    /// Fractions of rated load to evaluate, each in [0, 1.25], none twice [-].
    #[schemars(extend(
        "x-unit" = "-",
        "default" = [0.0, 1.0],
        "minItems" = 1,
        "uniqueItems" = true,
        "items" = {"type": "number", "minimum": 0.0, "maximum": MAX_LOAD_FRACTION}
    ))]
    pub load_fractions: Option<Vec<f64>>,
    /// Travel directions to evaluate, "up" and/or "down".
    #[schemars(extend(
        "x-unit" = "-",
        "default" = ["up", "down"],
        "minItems" = 1,
        "uniqueItems" = true,
        "items" = {"type": "string", "enum": ["up", "down"]}
    ))]
    pub directions: Option<Vec<String>>,
}

/// One load case: a direction and a fraction of the rated load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Case {
    /// Travel direction.
    pub direction: TravelDirection,
    /// Fraction of the rated load in the car [-], in `[0, 1.25]`.
    pub load_fraction: f64,
}

impl Case {
    /// The case label used in file names and tables, e.g. `up-1.00`.
    pub fn label(&self) -> String {
        format!("{}-{:.2}", self.direction, self.load_fraction)
    }
}

pub(in crate::problem) fn validate_cases(e: &mut Errs, c: Option<&RawCases>) -> Vec<Case> {
    let fractions = c
        .and_then(|c| c.load_fractions.clone())
        .unwrap_or_else(|| vec![0.0, 1.0]);
    let directions = c
        .and_then(|c| c.directions.clone())
        .unwrap_or_else(|| vec!["up".into(), "down".into()]);
    if fractions.is_empty() {
        e.push(
            "cases.load_fractions",
            "[]: at least one load fraction is required",
        );
    }
    if directions.is_empty() {
        e.push("cases.directions", "[]: at least one direction is required");
    }
    let mut fr_ok = Vec::new();
    let mut labels: HashMap<String, f64> = HashMap::new();
    for (i, &f) in fractions.iter().enumerate() {
        let key = format!("cases.load_fractions[{i}]");
        if !e.finite(&key, f, "") {
            continue;
        }
        if !(0.0..=MAX_LOAD_FRACTION).contains(&f) {
            e.push(
                key,
                format!(
                    "{}: a load fraction must lie in [0, {MAX_LOAD_FRACTION}]{}",
                    fmt_num(f),
                    hint_in(RANGES, "cases.load_fractions", f)
                ),
            );
            continue;
        }
        // Case labels (file names, tables) show two decimals: two fractions with the same label
        // would overwrite each other's outputs.
        let label = format!("{f:.2}");
        if let Some(&other) = labels.get(&label) {
            if other == f {
                e.push(key, format!("{}: listed twice", fmt_num(f)));
                continue;
            }
            e.push(
                key,
                format!(
                    "{}: same case label as {} (labels show two decimals, e.g. up-{}): give load \
                     fractions at least 0.01 apart",
                    fmt_num(f),
                    fmt_num(other),
                    label
                ),
            );
            continue;
        }
        labels.insert(label, f);
        fr_ok.push(f);
    }
    let mut dirs = Vec::new();
    for (i, d) in directions.iter().enumerate() {
        let key = format!("cases.directions[{i}]");
        let dir = match d.as_str() {
            "up" => TravelDirection::Up,
            "down" => TravelDirection::Down,
            other => {
                e.push(key, format!("\"{other}\": must be \"up\" or \"down\""));
                continue;
            }
        };
        if dirs.contains(&dir) {
            e.push(key, format!("\"{d}\": listed twice"));
            continue;
        }
        dirs.push(dir);
    }
    let mut cases = Vec::new();
    for &direction in &dirs {
        for &load_fraction in &fr_ok {
            cases.push(Case {
                direction,
                load_fraction,
            });
        }
    }
    cases
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[Range {
    key: "cases.load_fractions",
    unit: "-",
    // EN 81-20 tests with 125 % of the rated load.
    possible: [0.0, 1.25],
    typical: [0.0, 1.25],
    slips: &[PERCENT],
    zero_is_none: false,
}];

/// The table's numbers for the plausibility screen, with their key paths `cases.load_fractions[i]`.
pub fn file_values(c: &RawCases, put: &mut dyn FnMut(&str, Option<f64>)) {
    for (i, &x) in c.load_fractions.iter().flatten().enumerate() {
        put(&format!("cases.load_fractions[{i}]"), Some(x));
    }
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &[];
