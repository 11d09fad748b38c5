//! The `[design]` and `[baseline]` tables: the raw mirror ([`RawDesign`], [`RawBaseline`],
//! [`RawJerk`]), their validated forms ([`DesignSpace`], [`Design`]), their rules and plausibility
//! ranges, and the registry of a design's named fields ([`DESIGN_FIELDS`]) that every writer and
//! override of a design reads.
//!
//! A new design variable is declared here: its `design.<name>` bounds, its `[baseline]` value, its
//! field of [`Design`] and its [`DesignField`] entry.

use super::super::defaults::MAX_BALANCE;
use super::super::errors::{fmt_ints, fmt_list, fmt_num, Errs};
use super::super::plausible::{self, Range, MM_PER_S3, TONNE};
use super::super::raw::{RawCounterweight, RawProblem};
use super::super::validate::{rope_known, KnownRopes};
use crate::motion::Jerks;
use crate::rope::standards::MIN_ROPE_COUNT;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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

/// How the optimiser parametrises the jerks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JerkMode {
    /// One jerk for all four corners.
    Uniform,
    /// Four independent corner jerks.
    Corners,
}

/// The design space that `solve` searches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSpace {
    /// Car-frame mass bounds `[lo, hi]` \[kg\].
    pub frame_mass: [f64; 2],
    /// Rope count bounds, inclusive [-].
    pub rope_count: [u32; 2],
    /// Rope ids to choose from (all present in the catalogue).
    pub ropes: Vec<String>,
    /// Jerk bounds `[lo, hi]` [m/s³].
    pub jerk: [f64; 2],
    /// Uniform or corner jerks.
    pub jerk_mode: JerkMode,
    /// Counterweight balance ratio bounds `[lo, hi]` chosen by `solve` instead of
    /// `counterweight.balance` [-].
    pub balance: Option<[f64; 2]>,
}

/// One concrete design: what `solve` recommends and `simulate` evaluates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// Car-frame mass \[kg\].
    pub frame_mass: f64,
    /// Number of hoist ropes `n` [-].
    pub rope_count: u32,
    /// Rope id (key into the catalogue).
    pub rope: String,
    /// Corner jerks of the motion profile [m/s³].
    pub jerks: Jerks,
    /// Counterweight balance ratio `q` chosen by `solve` (`design.balance`), replacing the file's
    /// `counterweight.balance`; `None` keeps the file's counterweight [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub balance: Option<f64>,
}

/// `design.balance = [lo, hi]`: `0 <= lo <= hi <= MAX_BALANCE`, with a `[counterweight]` that is not a
/// fixed `mass`.
fn validate_balance_bounds(
    e: &mut Errs,
    v: &[f64],
    cw: Option<&RawCounterweight>,
) -> Option<[f64; 2]> {
    let key = "design.balance";
    match cw {
        None => {
            e.push(
                key,
                format!(
                    "{}: the balance ratio needs a counterweight: add a [counterweight] table (top_span, no mass)",
                    fmt_list(v)
                ),
            );
            return None;
        }
        Some(c) if c.mass.is_some() => {
            e.push(
                key,
                format!(
                    "{}: a fixed counterweight.mass leaves no balance ratio to choose: remove counterweight.mass (or design.balance)",
                    fmt_list(v)
                ),
            );
            return None;
        }
        Some(_) => {}
    }
    let ok = v.len() == 2
        && v.iter()
            .all(|x| x.is_finite() && (0.0..=MAX_BALANCE).contains(x))
        && v[0] <= v[1];
    if !ok {
        let slip = v
            .iter()
            .map(|&x| plausible::hint(key, x))
            .find(|h| !h.is_empty())
            .unwrap_or_default();
        e.push(
            key,
            format!(
                "{}: must be a pair [lower, upper] with 0 <= lower <= upper <= {MAX_BALANCE} (counterweight = cabin + frame + q * rated_load){slip}",
                fmt_list(v)
            ),
        );
        return None;
    }
    if v[0] == v[1] {
        e.push(
            key,
            format!(
                "{}: lower and upper bound are the same balance ratio, nothing to choose: give counterweight.balance = {} and remove design.balance",
                fmt_list(v),
                fmt_num(v[0])
            ),
        );
        return None;
    }
    Some([v[0], v[1]])
}

pub(in crate::problem) fn validate_design(
    e: &mut Errs,
    d: Option<&RawDesign>,
    cat: &KnownRopes,
    cw: Option<&RawCounterweight>,
) -> Option<DesignSpace> {
    let Some(d) = d else {
        e.push("design", "missing: the [design] table is required");
        return None;
    };
    let frame_mass = e
        .req("design.frame_mass", &d.frame_mass, "kg")
        .and_then(|v| e.bounds("design.frame_mass", &v, "kg"));
    let jerk = e
        .req("design.jerk", &d.jerk, "m/s^3")
        .and_then(|v| e.bounds("design.jerk", &v, "m/s^3"));
    let rope_count = e.req("design.rope_count", &d.rope_count, "").and_then(|v| {
        if v.len() != 2 {
            e.push(
                "design.rope_count",
                format!("{}: must be a pair [lower, upper]", fmt_ints(&v)),
            );
            return None;
        }
        if v[0] < i64::from(MIN_ROPE_COUNT) {
            e.push(
                "design.rope_count",
                format!(
                    "{}: at least {MIN_ROPE_COUNT} ropes are required (EN 81-20 5.5.2.2)",
                    fmt_ints(&v)
                ),
            );
            return None;
        }
        if v[0] > v[1] {
            e.push(
                "design.rope_count",
                format!("{}: lower bound above upper bound", fmt_ints(&v)),
            );
            return None;
        }
        if v[1] > 64 {
            e.push(
                "design.rope_count",
                format!(
                    "{}: more than 64 ropes is outside any traction sheave",
                    fmt_ints(&v)
                ),
            );
            return None;
        }
        Some([v[0] as u32, v[1] as u32])
    });
    let ropes = e.req("design.ropes", &d.ropes, "").and_then(|v| {
        if v.is_empty() {
            e.push("design.ropes", "[]: at least one rope type is required");
            return None;
        }
        let ok = v.iter().enumerate().fold(true, |ok, (i, id)| {
            rope_known(e, &format!("design.ropes[{i}]"), id, cat) && ok
        });
        ok.then_some(v)
    });
    let jerk_mode = match d.jerk_mode.as_deref().unwrap_or("uniform") {
        "uniform" => Some(JerkMode::Uniform),
        "corners" => Some(JerkMode::Corners),
        other => {
            e.push(
                "design.jerk_mode",
                format!("\"{other}\": must be \"uniform\" or \"corners\""),
            );
            None
        }
    };
    let balance = match &d.balance {
        None => Some(None),
        Some(v) => validate_balance_bounds(e, v, cw).map(Some),
    };
    Some(DesignSpace {
        frame_mass: frame_mass?,
        rope_count: rope_count?,
        ropes: ropes?,
        jerk: jerk?,
        jerk_mode: jerk_mode?,
        balance: balance?,
    })
}

/// Validate one jerk or four corner jerks at `key`.
pub(crate) fn validate_jerks(j: &RawJerk) -> Result<Jerks, String> {
    let v: Vec<f64> = match j {
        RawJerk::One(x) => vec![*x; 4],
        RawJerk::Four(v) => v.clone(),
    };
    let shown = match j {
        RawJerk::One(x) => format!("{} m/s^3", fmt_num(*x)),
        RawJerk::Four(v) => format!("{} m/s^3", fmt_list(v)),
    };
    if v.len() != 4 {
        return Err(format!(
            "{shown}: give one jerk or four corner jerks [j1, j2, j3, j4]"
        ));
    }
    if v.iter().any(|x| !x.is_finite() || *x <= 0.0) {
        return Err(format!(
            "{shown}: every jerk must be a positive finite number"
        ));
    }
    Ok(Jerks([v[0], v[1], v[2], v[3]]))
}

pub(in crate::problem) fn validate_baseline(
    e: &mut Errs,
    b: &RawBaseline,
    cat: &KnownRopes,
) -> Option<Design> {
    let frame_mass = e.req("baseline.frame_mass", &b.frame_mass, "kg");
    let rope_count = e.req("baseline.rope_count", &b.rope_count, "");
    let rope = e.req("baseline.rope", &b.rope, "");
    let jerk = e.req("baseline.jerk", &b.jerk, "m/s^3");
    let fm_ok = frame_mass.is_some_and(|x| e.positive("baseline.frame_mass", x, "kg"));
    let n_ok = rope_count.is_some_and(|n| {
        if n < i64::from(MIN_ROPE_COUNT) {
            e.push(
                "baseline.rope_count",
                format!("{n}: at least {MIN_ROPE_COUNT} ropes are required (EN 81-20 5.5.2.2)"),
            );
            false
        } else {
            true
        }
    });
    let rope_ok = rope
        .as_deref()
        .is_some_and(|id| rope_known(e, "baseline.rope", id, cat));
    let jerks = jerk.and_then(|j| match validate_jerks(&j) {
        Ok(j) => Some(j),
        Err(m) => {
            e.push("baseline.jerk", m);
            None
        }
    });
    if fm_ok && n_ok && rope_ok {
        Some(Design {
            frame_mass: frame_mass?,
            rope_count: rope_count? as u32,
            rope: rope?,
            jerks: jerks?,
            balance: None,
        })
    } else {
        None
    }
}

/// The plausibility ranges of the design's keys (see [`plausible::RANGES`] for the others).
pub const RANGES: &[Range] = &[
    Range {
        key: "design.frame_mass",
        unit: "kg",
        possible: [1.0, 1.0e5],
        typical: [50.0, 2.0e4],
        slips: &[TONNE],
        zero_is_none: false,
    },
    Range {
        key: "design.rope_count",
        unit: "-",
        possible: [2.0, 100.0],
        typical: [2.0, 20.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "design.jerk",
        unit: "m/s^3",
        possible: [0.01, 1000.0],
        typical: [0.1, 5.0],
        slips: &[MM_PER_S3],
        zero_is_none: false,
    },
    Range {
        key: "baseline.frame_mass",
        unit: "kg",
        possible: [1.0, 1.0e5],
        typical: [50.0, 2.0e4],
        slips: &[TONNE],
        zero_is_none: false,
    },
    Range {
        key: "baseline.rope_count",
        unit: "-",
        possible: [2.0, 100.0],
        typical: [2.0, 20.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "baseline.jerk",
        unit: "m/s^3",
        possible: [0.01, 1000.0],
        typical: [0.1, 5.0],
        slips: &[MM_PER_S3],
        zero_is_none: false,
    },
];

/// The physical numbers of the `[design]` and `[baseline]` tables, each with its key path, in the
/// order [`plausible::file_values`] lists them.
pub(in crate::problem) fn file_values(raw: &RawProblem, put: &mut dyn FnMut(&str, Option<f64>)) {
    let int = |n: Option<i64>| n.map(|n| n as f64);
    let each = |put: &mut dyn FnMut(&str, Option<f64>), key: &str, xs: Option<&Vec<f64>>| {
        let mut xs = xs.cloned().unwrap_or_default();
        xs.dedup();
        for x in xs {
            put(key, Some(x));
        }
    };
    if let Some(d) = &raw.design {
        each(put, "design.frame_mass", d.frame_mass.as_ref());
        let counts = d
            .rope_count
            .as_ref()
            .map(|v| v.iter().map(|&n| n as f64).collect());
        each(put, "design.rope_count", counts.as_ref());
        each(put, "design.jerk", d.jerk.as_ref());
        each(put, "design.balance", d.balance.as_ref());
    }
    if let Some(b) = &raw.baseline {
        put("baseline.frame_mass", b.frame_mass);
        put("baseline.rope_count", int(b.rope_count));
        let jerks = match &b.jerk {
            Some(RawJerk::One(x)) => vec![*x],
            Some(RawJerk::Four(v)) => v.clone(),
            None => Vec::new(),
        };
        each(put, "baseline.jerk", Some(&jerks));
    }
}
