//! The `[design]` and `[baseline]` tables: the raw mirror ([`RawDesign`], [`RawBaseline`],
//! [`RawJerk`]), their validated forms ([`DesignSpace`], [`Design`]), their rules and plausibility
//! ranges, and the registry of a design's named fields ([`DESIGN_FIELDS`]) that every writer and
//! override of a design reads.
//!
//! A new design variable is declared here: its `design.<name>` bounds, its `[baseline]` value, its
//! field of [`Design`] and its [`DesignField`] entry.

use super::super::defaults::MAX_BALANCE;
use super::super::errors::{fmt_ints, fmt_list, fmt_num, Errs};
use super::counterweight::RawCounterweight;
use super::ropes::{rope_known, KnownRopes};
use crate::motion::Jerks;
use crate::problem::plausible::range::{hint_in, Range, MM_PER_S3, TONNE};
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
            .map(|&x| hint_in(super::counterweight::RANGES, "counterweight.balance", x))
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

/// The plausibility ranges of the design's keys (the screen joins them with the other tables').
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
/// order the plausibility screen lists them.
pub(in crate::problem) fn file_values(
    design: Option<&RawDesign>,
    baseline: Option<&RawBaseline>,
    put: &mut dyn FnMut(&str, Option<f64>),
) {
    let int = |n: Option<i64>| n.map(|n| n as f64);
    let each = |put: &mut dyn FnMut(&str, Option<f64>), key: &str, xs: Option<&Vec<f64>>| {
        let mut xs = xs.cloned().unwrap_or_default();
        xs.dedup();
        for x in xs {
            put(key, Some(x));
        }
    };
    if let Some(d) = design {
        each(put, "design.frame_mass", d.frame_mass.as_ref());
        let counts = d
            .rope_count
            .as_ref()
            .map(|v| v.iter().map(|&n| n as f64).collect());
        each(put, "design.rope_count", counts.as_ref());
        each(put, "design.jerk", d.jerk.as_ref());
        each(put, "design.balance", d.balance.as_ref());
    }
    if let Some(b) = baseline {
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

/// The value of one named field of a [`Design`], in the field's SI unit.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignValue {
    /// A real number, in the field's unit.
    Number(f64),
    /// A whole count [-].
    Count(u32),
    /// An identifier (a rope id of the catalogue).
    Id(String),
    /// Four corner jerks [m/s³].
    Jerks(Jerks),
}

impl DesignValue {
    /// The value as an error message shows it, without its unit (`600`, `"seed-13"`,
    /// `[1, 1, 1.2, 1]`).
    pub fn text(&self) -> String {
        match self {
            DesignValue::Number(x) => x.to_string(),
            DesignValue::Count(n) => n.to_string(),
            DesignValue::Id(s) => format!("{s:?}"),
            DesignValue::Jerks(j) => fmt_list(&j.0),
        }
    }
}

/// The form of a [`DesignField`]'s value: which [`DesignValue`] it takes, and how text and the
/// Python dict give it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignForm {
    /// [`DesignValue::Number`]: a real number.
    Number,
    /// [`DesignValue::Count`]: a whole number.
    Count,
    /// [`DesignValue::Id`]: a word.
    Id,
    /// [`DesignValue::Jerks`]: one jerk or four corner jerks `j1,j2,j3,j4`.
    Jerks,
}

/// One named field of a [`Design`], declared once in [`DESIGN_FIELDS`]: what the report's design
/// table and comparison, the API's overrides, the command line's `simulate --design KEY=VALUE` and
/// Python's `design` dict read.
#[derive(Debug)]
pub struct DesignField {
    /// The key: the field's name in `[baseline]`, in the API's overrides, in Python's `design`
    /// dict and in `--design KEY=VALUE`.
    pub key: &'static str,
    /// The command line's own flag for it (`--frame-mass`), if it has one.
    pub flag: Option<&'static str>,
    /// Its words in the report's design table (`car-frame mass`).
    pub label: &'static str,
    /// Its words in the report's comparison with the baseline; `None` when it has no row of its
    /// own there (the rope and its count share the combination's row).
    pub compared: Option<&'static str>,
    /// ASCII SI unit of its value (`kg`, `m/s^3`; empty for a count, a ratio or an id).
    pub unit: &'static str,
    /// The quantity kind that fixes its display precision.
    pub kind: crate::quantity::Kind,
    /// Which value it takes.
    pub form: DesignForm,
    /// Whether it is part of the combination (the rope and its count: a discrete choice the search
    /// takes one by one), listed first in the report's design table; else a variable of the
    /// combination's design.
    pub combination: bool,
    /// Whether every design states it (else `get` may be `None`: the balance ratio of a design that
    /// keeps the file's counterweight).
    pub required: bool,
    /// The value of a design.
    pub get: fn(&Design) -> Option<DesignValue>,
    /// Set the value (of this field's [`DesignForm`]; another form is ignored).
    pub set: fn(&mut Design, DesignValue),
    /// The rule an override meets for this problem: `Err(rule)` when it does not.
    pub check: fn(&DesignValue, &super::super::Problem) -> Result<(), String>,
    /// The value as the report's design table shows it (Unicode units, display precision).
    pub show: fn(&DesignValue) -> String,
}

impl DesignField {
    /// The field of `key`, if one is registered.
    pub fn of(key: &str) -> Option<&'static DesignField> {
        DESIGN_FIELDS.iter().find(|f| f.key == key)
    }

    /// The registered keys with their units, as a message lists them
    /// (`rope, rope_count, frame_mass [kg], ...`).
    pub fn keys_text() -> String {
        let keys: Vec<String> = DESIGN_FIELDS
            .iter()
            .map(|f| match f.unit {
                "" => f.key.to_string(),
                u => format!("{} [{u}]", f.key),
            })
            .collect();
        keys.join(", ")
    }

    /// The name an error gives this field on the command line: its flag, else `--design KEY`.
    pub fn flag_name(&self) -> String {
        self.flag
            .map_or_else(|| format!("--design {}", self.key), str::to_string)
    }

    /// A value of this field from text (`--design KEY=VALUE`): a number, a whole number, a word, or
    /// one jerk or four corner jerks `j1,j2,j3,j4`; `Err` states what the text must be.
    pub fn parse(&self, text: &str) -> Result<DesignValue, String> {
        let t = text.trim();
        match self.form {
            DesignForm::Number => t
                .parse::<f64>()
                .map(DesignValue::Number)
                .map_err(|_| "must be a number".to_string()),
            DesignForm::Count => t
                .parse::<u32>()
                .map(DesignValue::Count)
                .map_err(|_| "must be a whole number".to_string()),
            DesignForm::Id if t.is_empty() => Err("must not be empty".to_string()),
            DesignForm::Id => Ok(DesignValue::Id(t.to_string())),
            DesignForm::Jerks => {
                let bad =
                    || "give one jerk or four corner jerks j1,j2,j3,j4 in m/s^3, all positive";
                let v: Vec<f64> = t
                    .split(',')
                    .map(|p| p.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad().to_string())?;
                let raw = match v.len() {
                    1 => RawJerk::One(v[0]),
                    4 => RawJerk::Four(v),
                    _ => return Err(bad().to_string()),
                };
                validate_jerks(&raw).map(DesignValue::Jerks)
            }
        }
    }

    /// `value` in this field's form: a whole number stands for a real one; `None` for another form.
    pub fn conform(&self, value: DesignValue) -> Option<DesignValue> {
        match (self.form, value) {
            (DesignForm::Number, DesignValue::Number(x)) => Some(DesignValue::Number(x)),
            (DesignForm::Number, DesignValue::Count(n)) => Some(DesignValue::Number(f64::from(n))),
            (DesignForm::Count, v @ DesignValue::Count(_))
            | (DesignForm::Id, v @ DesignValue::Id(_))
            | (DesignForm::Jerks, v @ DesignValue::Jerks(_)) => Some(v),
            _ => None,
        }
    }
}

fn number(v: &DesignValue) -> f64 {
    match v {
        DesignValue::Number(x) => *x,
        DesignValue::Count(n) => f64::from(*n),
        _ => f64::NAN,
    }
}

/// One jerk, or the four corner jerks, as the report shows them (`1.2 m/s³`,
/// `j1 1, j2 1.2, j3 1, j4 0.8 m/s³`).
pub fn jerks_text(j: &Jerks) -> String {
    use crate::quantity::{num, qty, Kind};
    if j.is_uniform() {
        qty(Kind::Jerk, j.0[0])
    } else {
        format!(
            "j1 {}, j2 {}, j3 {}, j4 {} m/s³",
            num(Kind::Jerk, j.0[0]),
            num(Kind::Jerk, j.0[1]),
            num(Kind::Jerk, j.0[2]),
            num(Kind::Jerk, j.0[3])
        )
    }
}

/// The named fields of a [`Design`], in the order the API checks the overrides (the report's design
/// table lists the combination's fields first, then the others in this order). A new design variable is one more entry here (and its field of
/// [`Design`]).
pub const DESIGN_FIELDS: &[DesignField] = &[
    DesignField {
        key: "frame_mass",
        flag: Some("--frame-mass"),
        label: "car-frame mass",
        compared: Some("frame mass"),
        unit: "kg",
        kind: crate::quantity::Kind::Mass,
        form: DesignForm::Number,
        combination: false,
        required: true,
        get: |d| Some(DesignValue::Number(d.frame_mass)),
        set: |d, v| d.frame_mass = number(&v),
        check: |v, _| {
            let x = number(v);
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err("must be positive".into())
            }
        },
        show: |v| crate::quantity::qty(crate::quantity::Kind::Mass, number(v)),
    },
    DesignField {
        key: "rope",
        flag: Some("--rope"),
        label: "rope",
        compared: None,
        unit: "",
        kind: crate::quantity::Kind::Other,
        form: DesignForm::Id,
        combination: true,
        required: true,
        get: |d| Some(DesignValue::Id(d.rope.clone())),
        set: |d, v| {
            if let DesignValue::Id(s) = v {
                d.rope = s;
            }
        },
        check: |v, p| match v {
            DesignValue::Id(s) if p.rope(s).is_some() => Ok(()),
            _ => Err("unknown rope id (see `hoistopt ropes`)".into()),
        },
        show: |v| match v {
            DesignValue::Id(s) => s.clone(),
            other => other.text(),
        },
    },
    DesignField {
        key: "rope_count",
        flag: Some("--ropes"),
        label: "rope count",
        compared: None,
        unit: "",
        kind: crate::quantity::Kind::Count,
        form: DesignForm::Count,
        combination: true,
        required: true,
        get: |d| Some(DesignValue::Count(d.rope_count)),
        set: |d, v| {
            if let DesignValue::Count(n) = v {
                d.rope_count = n;
            }
        },
        check: |v, _| match v {
            DesignValue::Count(n) if *n >= MIN_ROPE_COUNT => Ok(()),
            _ => Err(format!(
                "at least {MIN_ROPE_COUNT} ropes are required (EN 81-20 5.5.2.2)"
            )),
        },
        show: DesignValue::text,
    },
    DesignField {
        key: "balance",
        flag: None,
        label: "counterweight balance q",
        compared: None,
        unit: "",
        kind: crate::quantity::Kind::Ratio,
        form: DesignForm::Number,
        combination: false,
        required: false,
        get: |d| d.balance.map(DesignValue::Number),
        set: |d, v| d.balance = Some(number(&v)),
        check: |v, p| {
            let q = number(v);
            match &p.counterweight {
                None => Err("the balance ratio needs a counterweight: add a [counterweight] table (top_span, no mass)".into()),
                Some(c) if c.balance().is_none() => Err("a fixed counterweight.mass leaves no balance ratio to choose: remove counterweight.mass".into()),
                Some(_) if !(0.0..=MAX_BALANCE).contains(&q) => Err(format!(
                    "must lie in [0, {MAX_BALANCE}] (counterweight = cabin + frame + q * rated_load)"
                )),
                Some(_) => Ok(()),
            }
        },
        show: |v| {
            format!(
                "{:.4} (counterweight = cabin + frame + q × rated load, chosen from design.balance)",
                number(v)
            )
        },
    },
    DesignField {
        key: "jerk",
        flag: Some("--jerk"),
        label: "jerk",
        compared: Some("jerk"),
        unit: "m/s^3",
        kind: crate::quantity::Kind::Jerk,
        form: DesignForm::Jerks,
        combination: false,
        required: true,
        get: |d| Some(DesignValue::Jerks(d.jerks)),
        set: |d, v| {
            if let DesignValue::Jerks(j) = v {
                d.jerks = j;
            }
        },
        check: |v, _| match v {
            DesignValue::Jerks(j) if j.0.iter().all(|x| x.is_finite() && *x > 0.0) => Ok(()),
            _ => Err("every jerk must be a positive finite number".into()),
        },
        show: |v| match v {
            DesignValue::Jerks(j) => jerks_text(j),
            other => other.text(),
        },
    },
];

/// Fields are the same when their keys are (a key is registered once).
impl PartialEq for DesignField {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}

impl Eq for DesignField {}
