//! `[limits]`: the ride-comfort limits (peak-to-peak and A95 vibration of GB/T 10058-2009, car
//! acceleration \[m/s²\]), the optional trip time \[s\], the rope safety rule (`"en81"`: the larger of
//! the EN 81-20 minimum and the EN 81-50 S_f, or a minimum factor at least 1 \[-\]), the optional
//! dynamic traction and groove pressure constraints, the emergency stop's limits (retardation
//! \[m/s²\], no slip, no slack rope) and the levelling tolerance \[m\] (EN 81-20 5.12.1.1.4).

use crate::comfort::ComfortLimits;
use crate::problem::defaults::{
    DEFAULT_ACCELERATION_LIMIT, DEFAULT_LEVELLING_M, DEFAULT_VIBRATION_A95, DEFAULT_VIBRATION_PP,
};
use crate::problem::errors::{fmt_num, Errs};
use crate::problem::plausible::range::{Range, MIN, MM_PER_S2};
use crate::problem::{SafetyRule, G};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// "en81" or a number.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum RawSafety {
    /// A minimum safety factor, at least 1 [-].
    Number(#[schemars(extend("minimum" = 1.0))] f64),
    /// "en81": the larger of the EN 81-20 minimum and the EN 81-50 S_f.
    Rule(#[schemars(extend("enum" = ["en81"]))] String),
}

/// `\[limits\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawLimits {
    /// Maximum peak-to-peak Wk-weighted vertical vibration (GB/T 10058-2009) [m/s²].
    #[schemars(extend("x-unit" = "m/s^2", "exclusiveMinimum" = 0.0, "default" = DEFAULT_VIBRATION_PP))]
    pub vibration_pp: Option<f64>,
    /// A95 of the peak-to-peak vibration (GB/T 10058-2009) [m/s²].
    #[schemars(extend("x-unit" = "m/s^2", "exclusiveMinimum" = 0.0, "default" = DEFAULT_VIBRATION_A95))]
    pub vibration_a95: Option<f64>,
    /// Maximum car acceleration magnitude (10 Hz low-pass) [m/s²].
    #[schemars(extend("x-unit" = "m/s^2", "exclusiveMinimum" = 0.0, "default" = DEFAULT_ACCELERATION_LIMIT))]
    pub acceleration: Option<f64>,
    /// Optional maximum trip time; none by default \[s\].
    #[schemars(extend("x-unit" = "s", "exclusiveMinimum" = 0.0))]
    pub flight_time: Option<f64>,
    /// "en81" (the larger of the EN 81-20 minimum and EN 81-50 S_f) or a number (the minimum safety
    /// factor) [-].
    #[schemars(extend("x-unit" = "-", "default" = "en81"))]
    pub safety_factor: Option<RawSafety>,
    /// Also require the largest simulated sheave-tension ratio of every trip to stay within the
    /// emergency-braking `e^(f α)` (constraint `traction:dynamic`, beyond EN 81); needs
    /// `[counterweight]` (default false) [-].
    #[schemars(extend("x-unit" = "-", "default" = false))]
    pub dynamic_traction: Option<bool>,
    /// Also require the specific pressure of the ropes in the grooves to stay within the classical
    /// `(12.5 + 4 v) / (1 + v)` N/mm² of EN 81-1:1998 (constraint `groove_pressure`, informative);
    /// default false: reported only [-].
    #[schemars(extend("x-unit" = "-", "default" = false))]
    pub groove_pressure: Option<bool>,
    /// Largest car retardation during an emergency stop, default g (the buffer's average) [m/s²].
    #[schemars(extend("x-unit" = "m/s^2", "exclusiveMinimum" = 0.0, "default" = G))]
    pub stop_deceleration: Option<f64>,
    /// No rope slip on the sheave during an emergency stop (constraint), default true [-].
    #[schemars(extend("x-unit" = "-", "default" = true))]
    pub stop_traction: Option<bool>,
    /// No slack rope on either side during an emergency stop (constraint), default true [-].
    #[schemars(extend("x-unit" = "-", "default" = true))]
    pub stop_slack: Option<bool>,
    /// Largest static sink or rise of the car at a landing before re-levelling is needed, default
    /// 0.02 (EN 81-20 5.12.1.1.4) \[m\].
    #[schemars(extend("x-unit" = "m", "exclusiveMinimum" = 0.0, "default" = DEFAULT_LEVELLING_M))]
    pub levelling: Option<f64>,
}

/// Comfort and safety limits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limits {
    /// Max peak-to-peak Wk-weighted vertical vibration (of the car acceleration, as an analyser
    /// measures it) [m/s²].
    pub vibration_pp: f64,
    /// A95 peak-to-peak vertical vibration [m/s²].
    pub vibration_a95: f64,
    /// Max |car acceleration| [m/s²].
    pub acceleration: f64,
    /// Optional maximum trip (flight) time \[s\].
    pub flight_time: Option<f64>,
    /// Rope safety-factor rule.
    pub safety_factor: SafetyRule,
    /// Require the dynamic traction margin (largest simulated sheave-tension ratio against the
    /// emergency-braking `e^(f α)`) as the constraint `traction:dynamic`.
    pub dynamic_traction: bool,
    /// Require the specific pressure of the ropes in the grooves within the classical EN 81-1:1998
    /// limit `(12.5 + 4 v) / (1 + v)` N/mm² as the constraint `groove_pressure` (informative).
    pub groove_pressure: bool,
    /// Largest car retardation during an emergency stop [m/s²].
    pub stop_deceleration: f64,
    /// No rope slip during an emergency stop (constraint).
    pub stop_traction: bool,
    /// No slack rope during an emergency stop (constraint).
    pub stop_slack: bool,
    /// Largest static sink or rise at a landing before re-levelling is needed \[m\].
    pub levelling: f64,
}

impl Limits {
    /// The ride-quality limits of [`crate::comfort`].
    pub fn comfort(&self) -> ComfortLimits {
        ComfortLimits {
            vibration_pp: self.vibration_pp,
            vibration_a95: self.vibration_a95,
            acceleration: self.acceleration,
        }
    }
}

/// `[limits]`.
pub(in crate::problem) fn validate_limits(
    e: &mut Errs,
    lim: Option<&RawLimits>,
    has_counterweight: bool,
) -> Limits {
    let lim = lim.cloned().unwrap_or_default();
    let vibration_pp = lim.vibration_pp.unwrap_or(DEFAULT_VIBRATION_PP);
    let vibration_a95 = lim.vibration_a95.unwrap_or(DEFAULT_VIBRATION_A95);
    let acc_limit = lim.acceleration.unwrap_or(DEFAULT_ACCELERATION_LIMIT);
    e.positive("limits.vibration_pp", vibration_pp, "m/s^2");
    e.positive("limits.vibration_a95", vibration_a95, "m/s^2");
    e.positive("limits.acceleration", acc_limit, "m/s^2");
    if let Some(ft) = lim.flight_time {
        e.positive("limits.flight_time", ft, "s");
    }
    let dynamic_traction = lim.dynamic_traction.unwrap_or(false);
    if dynamic_traction && !has_counterweight {
        e.push(
            "limits.dynamic_traction",
            "true: the simulated traction ratio needs the counterweight side: add a [counterweight] table or set it to false",
        );
    }
    let groove_pressure = lim.groove_pressure.unwrap_or(false);
    let stop_deceleration = lim.stop_deceleration.unwrap_or(G);
    e.positive("limits.stop_deceleration", stop_deceleration, "m/s^2");
    let stop_traction = lim.stop_traction.unwrap_or(true);
    let stop_slack = lim.stop_slack.unwrap_or(true);
    let levelling = lim.levelling.unwrap_or(DEFAULT_LEVELLING_M);
    e.positive("limits.levelling", levelling, "m");
    let safety_factor = match &lim.safety_factor {
        None => SafetyRule::En81,
        Some(RawSafety::Rule(s)) if s.eq_ignore_ascii_case("en81") => SafetyRule::En81,
        Some(RawSafety::Rule(s)) => {
            e.push(
                "limits.safety_factor",
                format!("\"{s}\": must be \"en81\" or a number (the minimum safety factor)"),
            );
            SafetyRule::En81
        }
        Some(RawSafety::Number(x)) => {
            if e.finite("limits.safety_factor", *x, "") && *x < 1.0 {
                e.push(
                    "limits.safety_factor",
                    format!("{}: a safety factor must be at least 1", fmt_num(*x)),
                );
            }
            SafetyRule::Minimum { value: *x }
        }
    };

    Limits {
        vibration_pp,
        vibration_a95,
        acceleration: acc_limit,
        flight_time: lim.flight_time,
        safety_factor,
        dynamic_traction,
        groove_pressure,
        stop_deceleration,
        stop_traction,
        stop_slack,
        levelling,
    }
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "limits.vibration_pp",
        unit: "m/s^2",
        possible: [1.0e-3, 10.0],
        typical: [0.05, 1.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "limits.vibration_a95",
        unit: "m/s^2",
        possible: [1.0e-3, 10.0],
        typical: [0.03, 1.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "limits.acceleration",
        unit: "m/s^2",
        possible: [0.01, 9.81],
        typical: [0.3, 3.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "limits.flight_time",
        unit: "s",
        possible: [0.1, 3600.0],
        typical: [2.0, 300.0],
        slips: &[MIN],
        zero_is_none: false,
    },
    Range {
        key: "limits.safety_factor",
        unit: "-",
        possible: [1.0, 1000.0],
        typical: [8.0, 40.0],
        slips: &[],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(l: &RawLimits, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("limits.vibration_pp", l.vibration_pp);
    put("limits.vibration_a95", l.vibration_a95);
    put("limits.acceleration", l.acceleration);
    put("limits.flight_time", l.flight_time);
    if let Some(RawSafety::Number(x)) = l.safety_factor {
        put("limits.safety_factor", Some(x));
    }
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["limits.flight_time"];
