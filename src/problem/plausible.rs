//! Plausibility ranges of the physical keys of the problem file.
//!
//! Each key has two ranges, both in the key's SI unit:
//! - **possible**: outside it the value cannot describe a lift (a 6000 km rope, a 0.5 N axial
//!   stiffness, a 1e300 kg cabin) and validation refuses it (exit 2);
//! - **typical**: the values found in traction lifts (EN 81-20 installations, the seed paper's
//!   108 m / 6 m/s case, supplier rope tables); outside it `check`, `simulate` and `solve` warn.
//!
//! Both messages name the key, the value with its unit and, when the value divided by a common unit
//! factor falls into the typical range, the likely slip ("3 s: did you mean 3 ms = 0.003?").
//! The README's problem-file table lists the same ranges. Each table's file of [`super::tables`]
//! states its keys' ranges; [`RANGES`] concatenates them.

pub mod range;

use super::raw::RawProblem;
use super::tables::{
    car, cases, comfort, compensation, counterweight, damping, design, drive, hoistway, limits,
    machine, model, ropes,
};
use super::FieldError;
use range::{inside, num, slip_hint, unit_suffix, PERCENT};
pub use range::{Range, Slip};
use std::sync::LazyLock;

/// The ranges of the `[uncertainty]` keys.
const UNCERTAINTY_RANGES: &[Range] = &[Range {
    key: "uncertainty.axial_stiffness_factor",
    unit: "-",
    // Effective rope moduli scatter by about +-30 % between catalogues and measurements.
    possible: [0.01, 10.0],
    typical: [0.5, 2.0],
    slips: &[PERCENT],
    zero_is_none: false,
}];

/// Every physical key of the problem file with its ranges: each table's ranges, in the order of the
/// tables in the file.
pub static RANGES: LazyLock<Vec<Range>> = LazyLock::new(|| {
    [
        hoistway::RANGES,
        car::RANGES,
        drive::RANGES,
        compensation::RANGES,
        counterweight::RANGES,
        damping::RANGES,
        ropes::RANGES,
        cases::RANGES,
        limits::RANGES,
        machine::RANGES,
        model::RANGES,
        comfort::RANGES,
        design::RANGES,
        UNCERTAINTY_RANGES,
    ]
    .concat()
});

/// Every physical number the file gives, with its key path (`rope.<id>.<field>`,
/// `cases.load_fractions[i]`, `machine.ripple[i].order`, `uncertainty.<list>[i]`); keys the file
/// leaves out take defaults that are typical.
pub fn file_values(raw: &RawProblem) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = Vec::new();
    let mut put = |key: &str, x: Option<f64>| {
        if let Some(x) = x {
            v.push((key.to_string(), x));
        }
    };
    if let Some(h) = &raw.hoistway {
        hoistway::file_values(h, &mut put);
    }
    if let Some(c) = &raw.car {
        car::file_values(c, &mut put);
    }
    if let Some(d) = &raw.drive {
        drive::file_values(d, &mut put);
    }
    if let Some(c) = &raw.compensation {
        compensation::file_values(c, &mut put);
    }
    if let Some(c) = &raw.counterweight {
        counterweight::file_values(c, &mut put);
    }
    if let Some(d) = &raw.damping {
        damping::file_values(d, &mut put);
    }
    ropes::file_values(&raw.rope, &mut put);
    design::file_values(raw.design.as_ref(), raw.baseline.as_ref(), &mut put);
    let indexed = |put: &mut dyn FnMut(&str, Option<f64>), key: &str, xs: Option<&Vec<f64>>| {
        for (i, &x) in xs.into_iter().flatten().enumerate() {
            put(&format!("{key}[{i}]"), Some(x));
        }
    };
    if let Some(c) = &raw.cases {
        cases::file_values(c, &mut put);
    }
    if let Some(l) = &raw.limits {
        limits::file_values(l, &mut put);
    }
    if let Some(es) = &raw.emergency_stop {
        machine::stop_file_values(es, &mut put);
    }
    if let Some(m) = &raw.model {
        model::file_values(m, &mut put);
    }
    if let Some(c) = &raw.comfort {
        comfort::file_values(c, &mut put);
    }
    if let Some(m) = &raw.machine {
        machine::file_values(m, &mut put);
    }
    if let Some(u) = &raw.uncertainty {
        for input in &super::tables::uncertainty::UNCERTAIN_INPUTS {
            indexed(&mut put, input.key, (input.raw)(u));
        }
    }
    v
}

/// Keys that share another key's ranges: the list of a scalar key and the design bounds of a
/// file value.
pub const SAME_RANGES_AS: &[(&str, &str)] = &[
    ("uncertainty.rope_loss_time", "damping.rope_loss_time"),
    (
        "uncertainty.eccentricity_phase",
        "machine.eccentricity_phase",
    ),
    ("design.balance", "counterweight.balance"),
];

/// The ranges of a key path: `rope.<id>.<field>` matches `rope.*.<field>`, list indices are dropped
/// (`machine.ripple[2].order` is `machine.ripple.order`), and a key of [`SAME_RANGES_AS`] takes its
/// partner's ranges.
pub fn range_of(key: &str) -> Option<&'static Range> {
    let k = if let Some(rest) = key.strip_prefix("rope.") {
        let field = rest.rsplit('.').next().unwrap_or(rest);
        format!("rope.*.{field}")
    } else {
        let mut out = String::with_capacity(key.len());
        let mut depth = 0;
        for c in key.chars() {
            match c {
                '[' => depth += 1,
                ']' => depth -= 1,
                _ if depth == 0 => out.push(c),
                _ => {}
            }
        }
        out
    };
    let k = SAME_RANGES_AS
        .iter()
        .find(|(alias, _)| *alias == k)
        .map_or(k.as_str(), |(_, home)| home);
    RANGES.iter().find(|r| r.key == k)
}

/// The likely-slip hint for `x` at `key` (`": did you mean 45 % = 0.45?"`), or an empty string:
/// for the messages of the rules that refuse a value before its ranges are looked at.
pub fn hint(key: &str, x: f64) -> String {
    range_of(key).map_or_else(String::new, |r| range::hint_for(r, x))
}

/// Refusals (values outside the possible range) and warnings (outside the typical range) of the
/// file's values ([`file_values`]), one per key and value; keys in `skip` (already refused by
/// another rule, with or without a list index) and non-finite values are left out.
pub fn screen(raw: &RawProblem, skip: &dyn Fn(&str) -> bool) -> (Vec<FieldError>, Vec<FieldError>) {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    for (key, x) in file_values(raw) {
        if !x.is_finite() || skip(&key) {
            continue;
        }
        if let Some(m) = impossible(&key, x) {
            errors.push(ranged_error(key, x, m));
        } else if let Some(m) = unusual(&key, x) {
            warnings.push(ranged_error(key, x, m));
        }
    }
    (errors, warnings)
}

/// The error of [`impossible`] or [`unusual`] with its parts: the message starts with the value and
/// its unit suffix, `"<value><unit>: "`, and the rest is the rule.
fn ranged_error(key: String, x: f64, message: String) -> FieldError {
    let r = range_of(&key);
    let unit = r.map(unit_suffix).unwrap_or_default();
    let head = format!("{}{unit}: ", num(x));
    let rule = message.strip_prefix(&head).unwrap_or(&message).to_string();
    FieldError {
        key,
        value: Some(super::FieldValue::Number(x)),
        unit: (!unit.is_empty()).then(|| unit.trim().to_string()),
        rule,
        message,
    }
}

/// The refusal message for a value outside the possible range (`None` inside it or for a key
/// without ranges). Assumes a finite value.
pub fn impossible(key: &str, x: f64) -> Option<String> {
    let r = range_of(key)?;
    if inside(x, r.possible) {
        return None;
    }
    let u = unit_suffix(r);
    Some(format!(
        "{}{u}: outside the possible range {} to {}{u}{}",
        num(x),
        num(r.possible[0]),
        num(r.possible[1]),
        slip_hint(r, x)
    ))
}

/// The warning for a possible but unusual value (`None` inside the typical range).
pub fn unusual(key: &str, x: f64) -> Option<String> {
    let r = range_of(key)?;
    if inside(x, r.typical) || !inside(x, r.possible) || (r.zero_is_none && x == 0.0) {
        return None;
    }
    let u = unit_suffix(r);
    Some(format!(
        "{}{u}: outside the usual {} to {}{u}{}",
        num(x),
        num(r.typical[0]),
        num(r.typical[1]),
        slip_hint(r, x)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_ordered_and_typical_inside_possible() {
        for r in RANGES.iter() {
            assert!(r.possible[0] <= r.possible[1], "{}", r.key);
            assert!(r.typical[0] <= r.typical[1], "{}", r.key);
            assert!(
                r.typical[0] >= r.possible[0] && r.typical[1] <= r.possible[1],
                "{}",
                r.key
            );
        }
    }

    #[test]
    fn rope_keys_match_the_generic_entry() {
        assert_eq!(
            range_of("rope.seed-13.diameter").unwrap().key,
            "rope.*.diameter"
        );
        assert_eq!(range_of("rope.a.b.c.axial_stiffness").unwrap().unit, "N");
        assert!(range_of("solver.seed").is_none());
        assert_eq!(
            range_of("machine.ripple[3].amplitude").unwrap().key,
            "machine.ripple.amplitude"
        );
        assert_eq!(
            range_of("uncertainty.rope_loss_time[0]").unwrap().key,
            "damping.rope_loss_time"
        );
    }

    #[test]
    fn the_millisecond_slip_is_named() {
        let w = impossible("damping.rope_loss_time", 3.0).unwrap();
        assert!(w.contains("did you mean 3 ms = 0.003?"), "{w}");
        assert!(unusual("damping.rope_loss_time", 0.003).is_none());
    }

    #[test]
    fn percent_radian_and_weight_slips_are_named() {
        // 45 % = 0.45, 2.5 rad = 2.5 x 180 / pi = 143.2394 deg (143.239 to 6 digits), 600 kg x 9.81 m/s^2 (the G of the model) = 5886 N.
        assert!(hint("counterweight.balance", 45.0).contains("45 % = 0.45"));
        assert!(hint("drive.wrap_angle", 2.5).contains("2.5 rad = 143.239?"));
        let w = unusual("compensation.tension", 600.0).unwrap();
        assert!(w.contains("600 kg (its weight) = 5886"), "{w}");
        // No tension device is not unusual.
        assert!(unusual("compensation.tension", 0.0).is_none());
    }
}
