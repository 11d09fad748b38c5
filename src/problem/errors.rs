//! The validation's error collector ([`Errs`]: every failure kept, each with key, value, unit and
//! rule), the number and list formats of the messages, and the shortening of long error lists.

use super::{FieldError, FieldValue};
use std::collections::HashMap;

/// Collects field errors while validating.
pub(super) struct Errs(pub(super) Vec<FieldError>);

impl Errs {
    /// A message written as one sentence; [`FieldError::from_message`] reads its parts.
    pub(super) fn push(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.0.push(FieldError::from_message(key, message));
    }

    /// A message with its parts given: the number `x` in `unit`, the rule.
    pub(super) fn number(&mut self, key: &str, message: String, x: f64, unit: &str, rule: &str) {
        self.0.push(FieldError {
            key: key.into(),
            message,
            value: Some(FieldValue::Number(x)),
            unit: (!unit.is_empty()).then(|| unit.to_string()),
            rule: rule.into(),
        });
    }

    /// A message about a list of numbers in `unit`, with its parts given.
    pub(super) fn list(&mut self, key: &str, v: &[f64], unit: &str, rule: &str) {
        let shown = fmt_list(v);
        self.0.push(FieldError {
            key: key.into(),
            message: format!("{shown} {unit}: {rule}"),
            value: Some(FieldValue::Text(shown)),
            unit: (!unit.is_empty()).then(|| unit.to_string()),
            rule: rule.into(),
        });
    }

    /// A required key; records "missing" when absent.
    pub(super) fn req<T: Clone>(&mut self, key: &str, v: &Option<T>, unit: &str) -> Option<T> {
        if v.is_none() {
            let u = if unit.is_empty() {
                String::new()
            } else {
                format!(" [{unit}]")
            };
            self.0.push(FieldError {
                key: key.into(),
                message: format!("missing: this key is required{u}"),
                value: None,
                unit: (!unit.is_empty()).then(|| unit.to_string()),
                rule: "this key is required".into(),
            });
        }
        v.clone()
    }

    /// A finite number; NaN and infinities are refused.
    pub(super) fn finite(&mut self, key: &str, x: f64, unit: &str) -> bool {
        if !x.is_finite() {
            let rule = "must be a finite number";
            self.number(key, format!("{} {unit}: {rule}", fmt_num(x)), x, unit, rule);
            return false;
        }
        true
    }

    /// A finite, strictly positive number.
    pub(super) fn positive(&mut self, key: &str, x: f64, unit: &str) -> bool {
        if !self.finite(key, x, unit) {
            return false;
        }
        if x <= 0.0 {
            let rule = "must be positive";
            self.number(key, format!("{} {unit}: {rule}", fmt_num(x)), x, unit, rule);
            return false;
        }
        true
    }

    /// A finite, non-negative number.
    pub(super) fn non_negative(&mut self, key: &str, x: f64, unit: &str) -> bool {
        if !self.finite(key, x, unit) {
            return false;
        }
        if x < 0.0 {
            let rule = "must not be negative";
            self.number(key, format!("{} {unit}: {rule}", fmt_num(x)), x, unit, rule);
            return false;
        }
        true
    }

    /// A `[lo, hi]` pair of positive numbers with `lo <= hi`.
    pub(super) fn bounds(&mut self, key: &str, v: &[f64], unit: &str) -> Option<[f64; 2]> {
        if v.len() != 2 {
            self.list(key, v, unit, "must be a pair [lower, upper]");
            return None;
        }
        if v.iter().any(|x| !x.is_finite()) {
            self.list(key, v, unit, "must be finite numbers");
            return None;
        }
        if v[0] <= 0.0 || v[1] <= 0.0 {
            self.list(key, v, unit, "bounds must be positive");
            return None;
        }
        if v[0] > v[1] {
            self.list(key, v, unit, "lower bound above upper bound");
            return None;
        }
        Some([v[0], v[1]])
    }
}

/// Format a number compactly (`1.5`, `100`, `0.003`, `NaN`).
pub(crate) fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x}")
    }
}

/// Most values of a list a message shows [-].
const MAX_SHOWN_VALUES: usize = 8;

/// Format a list (`[0.3, 1.5]`); a long one shows its first [`MAX_SHOWN_VALUES`] values and its
/// length (`[1, 2, 3, 4, 5, 6, 7, 8, ... (1000000 values)]`).
pub(super) fn fmt_list(v: &[f64]) -> String {
    let shown: Vec<String> = v
        .iter()
        .take(MAX_SHOWN_VALUES)
        .map(|&x| fmt_num(x))
        .collect();
    if v.len() > MAX_SHOWN_VALUES {
        format!("[{}, ... ({} values)]", shown.join(", "), v.len())
    } else {
        format!("[{}]", shown.join(", "))
    }
}

/// [`fmt_list`] for whole numbers.
pub(super) fn fmt_ints(v: &[i64]) -> String {
    let shown: Vec<String> = v
        .iter()
        .take(MAX_SHOWN_VALUES)
        .map(|n| n.to_string())
        .collect();
    if v.len() > MAX_SHOWN_VALUES {
        format!("[{}, ... ({} values)]", shown.join(", "), v.len())
    } else {
        format!("[{}]", shown.join(", "))
    }
}

/// Most messages listed for one list key (`cases.load_fractions[i]`, `uncertainty.<list>[i]`, ...)
/// before the rest are counted in one line [-].
pub const MAX_LISTED_PER_KEY: usize = 5;
/// Most messages listed for one file before the rest are counted in one line [-].
pub const MAX_LISTED: usize = 40;

/// The messages with long runs shortened: the first [`MAX_LISTED_PER_KEY`] of each list key and the
/// first [`MAX_LISTED`] in all, each remainder counted in one closing message (a file with a
/// million bad list entries gives a few lines, not a million).
pub(super) fn condense(all: Vec<FieldError>) -> Vec<FieldError> {
    let base = |k: &str| k.split('[').next().unwrap_or(k).to_string();
    let mut per_key: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::new();
    let mut left_out = 0usize;
    for f in all {
        let n = per_key.entry(base(&f.key)).or_default();
        *n += 1;
        if *n > MAX_LISTED_PER_KEY && f.key.contains('[') {
            continue;
        }
        if out.len() >= MAX_LISTED {
            left_out += 1;
            continue;
        }
        out.push(f);
    }
    let mut more: Vec<(String, usize)> = per_key
        .into_iter()
        .filter(|(_, n)| *n > MAX_LISTED_PER_KEY)
        .collect();
    more.sort();
    for (key, n) in more {
        if out.iter().any(|f| f.key.starts_with(&format!("{key}["))) {
            out.push(FieldError::from_message(
                key,
                format!(
                    "{} more entries like these ({n} in all; the first {MAX_LISTED_PER_KEY} are listed)",
                    n - MAX_LISTED_PER_KEY
                ),
            ));
        }
    }
    if left_out > 0 {
        out.push(FieldError::from_message(
            "file",
            format!("{left_out} more messages not listed (the first {MAX_LISTED} are)"),
        ));
    }
    out
}
