//! `[drive]`: the rated motion (speed \[m/s\], acceleration below g \[m/s²\]), the traction sheave
//! (pitch diameter \[m\], groove type and angles \[deg\]: the EN 81-50:2020 Table 2 ranges, seat angle
//! at least 25 deg by EN 81-50 5.11.2.3.1.1, undercut at most 105 deg by 5.11.2.3.1), the traction
//! inputs (wrap angle \[deg\], emergency-braking retardation at least 0.5 m/s² by EN 81-50 5.11.2.2.2,
//! the stall protection of EN 81-20 5.5.3 c)) and the deflector pulleys (counts \[-\], diameter
//! \[m\]).

use crate::installation::Sheave;
use crate::problem::defaults::{UNDERCUT_ANGLE_RANGE_DEG, V_ANGLE_RANGE_DEG};
use crate::problem::errors::{fmt_num, Errs};
use crate::problem::plausible::range::{hint_in, Range, MM, MM_PER_S2, M_PER_MIN, RAD};
use crate::problem::{Groove, StallProtection, G};
use crate::traction::{
    Roping, MAX_UNDERCUT_ANGLE_DEG, MIN_BRAKING_DECELERATION, MIN_SEAT_ANGLE_DEG,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[drive\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawDrive {
    /// Rated speed v_max [m/s].
    #[schemars(required, extend("x-unit" = "m/s", "exclusiveMinimum" = 0.0))]
    pub speed: Option<f64>,
    /// Rated acceleration a_max, the same for deceleration, below g [m/s²].
    #[schemars(
        required,
        extend("x-unit" = "m/s^2", "exclusiveMinimum" = 0.0, "exclusiveMaximum" = G)
    )]
    pub acceleration: Option<f64>,
    /// Traction sheave pitch diameter D_t \[m\].
    #[schemars(required, extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub sheave_diameter: Option<f64>,
    /// Groove: "u" (no undercut), "u-undercut" or "v".
    #[schemars(extend("x-unit" = "-", "default" = "u", "enum" = ["u", "u-undercut", "v"]))]
    pub groove: Option<String>,
    /// Undercut angle (75 to 105) or V angle (35 to 50), the EN 81-50:2020 Table 2 ranges; required for a
    /// "u-undercut" or "v" groove \[deg\].
    #[schemars(extend("x-unit" = "deg", "minimum" = 35.0, "maximum" = 105.0))]
    pub groove_angle: Option<f64>,
    /// Deflector pulleys with simple bends N_ps [-].
    #[schemars(extend("x-unit" = "-", "minimum" = 0, "default" = 0))]
    pub simple_bends: Option<i64>,
    /// Pulleys with reverse bends N_pr [-].
    #[schemars(extend("x-unit" = "-", "minimum" = 0, "default" = 0))]
    pub reverse_bends: Option<i64>,
    /// Mean deflector pulley diameter D_p; defaults to the sheave diameter \[m\].
    #[schemars(extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub pulley_diameter: Option<f64>,
    /// Wrap angle `α` on the traction sheave \[deg\], in (0, 360] (single wrap ≤ 180, double wrap ≤ 360);
    /// required with `[counterweight]`.
    #[schemars(extend("x-unit" = "deg", "exclusiveMinimum" = 0.0, "maximum" = 360.0))]
    pub wrap_angle: Option<f64>,
    /// Seat angle `γ` of a U or undercut-U groove \[deg\], ≥ 25; required for those grooves with
    /// `[counterweight]`.
    #[schemars(extend("x-unit" = "deg", "minimum" = 25.0, "exclusiveMaximum" = 180.0))]
    pub seat_angle: Option<f64>,
    /// V grooves only: the groove is hardened (default false).
    #[schemars(extend("x-unit" = "-", "default" = false))]
    pub hardened: Option<bool>,
    /// Undercut angle `β` of an unhardened V groove \[deg\], in (0, 105]; required for it with
    /// `[counterweight]`.
    #[schemars(extend("x-unit" = "deg", "exclusiveMinimum" = 0.0, "maximum" = 105.0))]
    pub undercut_angle: Option<f64>,
    /// Emergency-braking retardation of the traction check [m/s²], ≥ 0.5 and < g (default 0.5).
    #[schemars(extend("x-unit" = "m/s^2", "minimum" = 0.5, "exclusiveMaximum" = G, "default" = 0.5))]
    pub braking_deceleration: Option<f64>,
    /// `"rope-slip"` (default: the stalled traction check applies) or `"safety-device"` (EN 81-20
    /// 5.5.3 c): the stalled check does not apply).
    #[schemars(extend("x-unit" = "-", "default" = "rope-slip", "enum" = ["rope-slip", "safety-device"]))]
    pub stall_protection: Option<String>,
}

/// Drive and sheave data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Drive {
    /// Rated speed `v_max` [m/s].
    pub speed: f64,
    /// Maximum acceleration and deceleration `a_max` [m/s²].
    pub acceleration: f64,
    /// Traction sheave pitch diameter `D_t` \[m\].
    pub sheave_diameter: f64,
    /// Groove type and angles.
    pub groove: Groove,
    /// Wrap angle `α` of the ropes on the traction sheave \[deg\] (required with a counterweight).
    pub wrap_angle_deg: Option<f64>,
    /// Emergency-braking retardation of the traction check [m/s²].
    pub braking_deceleration: f64,
    /// How a stalled counterweight is made safe (EN 81-20 5.5.3 c)).
    pub stall_protection: StallProtection,
    /// Number of deflector pulleys with simple bends `N_ps` [-].
    pub simple_bends: u32,
    /// Number of pulleys with reverse bends `N_pr` [-].
    pub reverse_bends: u32,
    /// Mean deflector pulley diameter `D_p` \[m\].
    pub pulley_diameter: f64,
}

/// Keys of a layout that is not modelled, with what to do about them: the message for such a key
/// wherever it is given (a key made real here leaves this list).
pub(in crate::problem) const UNMODELLED_KEYS: &[(&str, &str)] = &[(
    "roping",
    "only 1:1 roping is modelled (car and counterweight hang from the sheave directly): remove the key",
)];

impl Drive {
    /// The roping of the installation (`Problem::installation` takes it from here): 1:1, the one
    /// layout a problem file describes (the car and the counterweight hang from the sheave).
    pub fn roping(&self) -> Roping {
        Roping::OneToOne
    }

    /// The sheave and pulley figures of EN 81-50 5.12.
    pub fn sheave(&self) -> Sheave {
        Sheave {
            sheave_diameter: self.sheave_diameter,
            groove: self.groove,
            simple_bends: self.simple_bends,
            reverse_bends: self.reverse_bends,
            pulley_diameter: self.pulley_diameter,
        }
    }
}

/// `[drive]`: the rated motion, the sheave, its groove, the traction inputs and the pulleys (the
/// required keys default to 0 here: their absence is an error already recorded).
pub(in crate::problem) fn validate_drive(
    e: &mut Errs,
    dr: Option<&RawDrive>,
    has_counterweight: bool,
) -> Drive {
    let dr = dr.cloned().unwrap_or_default();
    let speed = e.req("drive.speed", &dr.speed, "m/s");
    let acceleration = e.req("drive.acceleration", &dr.acceleration, "m/s^2");
    let sheave_diameter = e.req("drive.sheave_diameter", &dr.sheave_diameter, "m");
    speed.map(|x| e.positive("drive.speed", x, "m/s"));
    let acc_ok = acceleration.is_some_and(|x| e.positive("drive.acceleration", x, "m/s^2"));
    if let Some(a) = acceleration.filter(|_| acc_ok) {
        if a >= G {
            e.push(
                "drive.acceleration",
                format!(
                    "{} m/s^2: must be below g = {G} m/s^2 (the car would leave the ropes slack)",
                    fmt_num(a)
                ),
            );
        }
    }
    sheave_diameter.map(|x| e.positive("drive.sheave_diameter", x, "m"));
    let groove = validate_groove(e, &dr, has_counterweight);
    let traction = validate_traction_drive(e, &dr, has_counterweight);
    let simple_bends = count(e, "drive.simple_bends", dr.simple_bends.unwrap_or(0));
    let reverse_bends = count(e, "drive.reverse_bends", dr.reverse_bends.unwrap_or(0));
    let pulley_diameter = dr.pulley_diameter.or(sheave_diameter);
    if let Some(dp) = dr.pulley_diameter {
        e.positive("drive.pulley_diameter", dp, "m");
    }
    let sheave_diameter = sheave_diameter.unwrap_or_default();
    Drive {
        speed: speed.unwrap_or_default(),
        acceleration: acceleration.unwrap_or_default(),
        sheave_diameter,
        groove: groove.unwrap_or(Groove::U {
            seat_angle_deg: None,
        }),
        wrap_angle_deg: traction.wrap_angle_deg,
        braking_deceleration: traction.braking_deceleration,
        stall_protection: traction.stall_protection,
        simple_bends,
        reverse_bends,
        pulley_diameter: pulley_diameter.unwrap_or(sheave_diameter),
    }
}

fn count(e: &mut Errs, key: &str, n: i64) -> u32 {
    if n < 0 {
        e.push(key, format!("{n}: must not be negative"));
        return 0;
    }
    n as u32
}

fn validate_groove(e: &mut Errs, dr: &RawDrive, has_counterweight: bool) -> Option<Groove> {
    let kind = dr.groove.as_deref().unwrap_or("u");
    // The seat angle γ of a U groove: required by the traction check (with a counterweight).
    let seat = |e: &mut Errs, undercut: f64| -> Result<Option<f64>, ()> {
        let Some(g) = dr.seat_angle else {
            if has_counterweight {
                e.push(
                    "drive.seat_angle",
                    format!("missing [deg]: the seat angle gamma of the \"{kind}\" groove is required by the traction check (with [counterweight])"),
                );
                return Err(());
            }
            return Ok(None);
        };
        if !e.finite("drive.seat_angle", g, "deg") {
            return Err(());
        }
        if !(MIN_SEAT_ANGLE_DEG..180.0).contains(&g) {
            e.push(
                "drive.seat_angle",
                format!(
                    "{} deg: the seat angle gamma must be at least {MIN_SEAT_ANGLE_DEG} deg (EN 81-50 5.11.2.3.1.1) and below 180 deg{}",
                    fmt_num(g),
                    hint_in(RANGES, "drive.seat_angle", g)
                ),
            );
            return Err(());
        }
        if g + undercut >= 180.0 {
            e.push(
                "drive.seat_angle",
                format!(
                    "{} deg: seat angle plus undercut angle ({} deg) must stay below 180 deg (the groove would have no friction factor)",
                    fmt_num(g),
                    fmt_num(undercut)
                ),
            );
            return Err(());
        }
        Ok(Some(g))
    };
    let not_for_u = |e: &mut Errs| {
        if let Some(h) = dr.hardened {
            e.push(
                "drive.hardened",
                format!("{h}: applies to V grooves only (drive.groove = \"{kind}\")"),
            );
        }
        if let Some(b) = dr.undercut_angle {
            e.push(
                "drive.undercut_angle",
                format!(
                    "{} deg: the undercut of an unhardened V groove; a U groove's undercut is drive.groove_angle with groove = \"u-undercut\"",
                    fmt_num(b)
                ),
            );
        }
    };
    match kind {
        "u" => {
            not_for_u(e);
            seat(e, 0.0).ok().map(|s| Groove::U { seat_angle_deg: s })
        }
        "u-undercut" => {
            not_for_u(e);
            let a = groove_angle(e, dr, kind, UNDERCUT_ANGLE_RANGE_DEG);
            let s = seat(e, a.unwrap_or(0.0)).ok();
            Some(Groove::UUndercut {
                angle_deg: a?,
                seat_angle_deg: s?,
            })
        }
        "v" => v_groove(e, dr, has_counterweight),
        other => {
            e.push(
                "drive.groove",
                format!("\"{other}\": must be \"u\", \"u-undercut\" or \"v\""),
            );
            None
        }
    }
}

/// `drive.groove_angle` of a `kind` groove, inside the EN 81-50 table's `range` [deg].
fn groove_angle(e: &mut Errs, dr: &RawDrive, kind: &str, range: [f64; 2]) -> Option<f64> {
    let a = e.req("drive.groove_angle", &dr.groove_angle, "deg")?;
    if !e.finite("drive.groove_angle", a, "deg") {
        return None;
    }
    if a < range[0] || a > range[1] {
        e.push(
            "drive.groove_angle",
            format!(
                "{} deg: outside the EN 81-50 table for a \"{kind}\" groove ({} to {} deg){}",
                fmt_num(a),
                range[0],
                range[1],
                hint_in(RANGES, "drive.groove_angle", a)
            ),
        );
        return None;
    }
    Some(a)
}

/// A V groove: its angle, hardened or undercut (EN 81-50 5.11.2.3.1).
fn v_groove(e: &mut Errs, dr: &RawDrive, has_counterweight: bool) -> Option<Groove> {
    if let Some(g) = dr.seat_angle {
        e.push(
            "drive.seat_angle",
            format!(
                "{} deg: the seat angle belongs to U grooves; a V groove's angle is drive.groove_angle",
                fmt_num(g)
            ),
        );
    }
    let a = groove_angle(e, dr, "v", V_ANGLE_RANGE_DEG);
    let hardened = dr.hardened.unwrap_or(false);
    let undercut = match (hardened, dr.undercut_angle) {
        (true, Some(b)) => {
            e.push(
                "drive.undercut_angle",
                format!(
                    "{} deg: applies to an unhardened V groove only (a hardened V groove uses mu / sin(gamma/2))",
                    fmt_num(b)
                ),
            );
            return None;
        }
        (true, None) => None,
        (false, None) if has_counterweight => {
            e.push(
                "drive.undercut_angle",
                "missing [deg]: an unhardened V groove must be undercut (EN 81-50 5.11.2.3.1.2); give its undercut angle beta, or drive.hardened = true",
            );
            return None;
        }
        (false, None) => None,
        (false, Some(b)) => {
            if !e.finite("drive.undercut_angle", b, "deg") {
                return None;
            }
            if !(b > 0.0 && b <= MAX_UNDERCUT_ANGLE_DEG) {
                e.push(
                    "drive.undercut_angle",
                    format!(
                        "{} deg: the undercut angle beta must lie in (0, {MAX_UNDERCUT_ANGLE_DEG}] deg (EN 81-50 5.11.2.3.1){}",
                        fmt_num(b),
                        hint_in(RANGES, "drive.undercut_angle", b)
                    ),
                );
                return None;
            }
            Some(b)
        }
    };
    a.map(|a| Groove::V {
        angle_deg: a,
        hardened,
        undercut_angle_deg: undercut,
    })
}

/// The drive's traction inputs other than the groove.
struct TractionDrive {
    wrap_angle_deg: Option<f64>,
    braking_deceleration: f64,
    stall_protection: StallProtection,
}

/// Largest wrap angle: a double wrap \[deg\].
pub const MAX_WRAP_ANGLE_DEG: f64 = 360.0;

fn validate_traction_drive(e: &mut Errs, dr: &RawDrive, has_counterweight: bool) -> TractionDrive {
    let wrap_angle_deg = match dr.wrap_angle {
        None => {
            if has_counterweight {
                e.push(
                    "drive.wrap_angle",
                    "missing [deg]: the wrap angle on the traction sheave is required with [counterweight] (no default: it moves the traction verdict both ways); single wrap <= 180, double wrap <= 360",
                );
            }
            None
        }
        Some(a) => {
            if e.finite("drive.wrap_angle", a, "deg") && !(a > 0.0 && a <= MAX_WRAP_ANGLE_DEG) {
                e.push(
                    "drive.wrap_angle",
                    format!(
                        "{} deg: the wrap angle must lie in (0, {MAX_WRAP_ANGLE_DEG}] deg (single wrap <= 180, double wrap <= 360){}",
                        fmt_num(a),
                        hint_in(RANGES, "drive.wrap_angle", a)
                    ),
                );
            }
            Some(a)
        }
    };
    let braking_deceleration = dr.braking_deceleration.unwrap_or(MIN_BRAKING_DECELERATION);
    if e.finite("drive.braking_deceleration", braking_deceleration, "m/s^2") {
        if braking_deceleration < MIN_BRAKING_DECELERATION {
            e.push(
                "drive.braking_deceleration",
                format!(
                    "{} m/s^2: must be at least {MIN_BRAKING_DECELERATION} m/s^2 (EN 81-50 5.11.2.2.2; 0.8 with reduced-stroke buffers)",
                    fmt_num(braking_deceleration)
                ),
            );
        } else if braking_deceleration >= G {
            e.push(
                "drive.braking_deceleration",
                format!(
                    "{} m/s^2: must be below g = {G} m/s^2 (the ropes would go slack)",
                    fmt_num(braking_deceleration)
                ),
            );
        }
    }
    let stall_protection = match dr.stall_protection.as_deref().unwrap_or("rope-slip") {
        "rope-slip" => StallProtection::RopeSlip,
        "safety-device" => StallProtection::SafetyDevice,
        other => {
            e.push(
                "drive.stall_protection",
                format!(
                    "\"{other}\": must be \"rope-slip\" or \"safety-device\" (EN 81-20 5.5.3 c))"
                ),
            );
            StallProtection::RopeSlip
        }
    };
    TractionDrive {
        wrap_angle_deg,
        braking_deceleration,
        stall_protection,
    }
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "drive.speed",
        unit: "m/s",
        possible: [0.01, 30.0],
        typical: [0.25, 20.0],
        slips: &[M_PER_MIN],
        zero_is_none: false,
    },
    Range {
        key: "drive.acceleration",
        unit: "m/s^2",
        possible: [0.01, 9.81],
        typical: [0.2, 2.5],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "drive.sheave_diameter",
        unit: "m",
        possible: [0.02, 10.0],
        typical: [0.1, 2.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "drive.pulley_diameter",
        unit: "m",
        possible: [0.02, 10.0],
        typical: [0.1, 2.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "drive.simple_bends",
        unit: "-",
        possible: [0.0, 100.0],
        typical: [0.0, 6.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "drive.reverse_bends",
        unit: "-",
        possible: [0.0, 100.0],
        typical: [0.0, 4.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "drive.groove_angle",
        unit: "deg",
        // The EN 81-50 tables: V 35-45 deg, undercut 75-105 deg (each groove's own range is checked
        // by the groove rule).
        possible: [35.0, 105.0],
        typical: [35.0, 105.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.wrap_angle",
        unit: "deg",
        // Single wrap 135-180 deg (with or without a deflector), double wrap up to 360 deg; below
        // 60 deg the ropes could not be driven at all.
        possible: [60.0, 360.0],
        typical: [135.0, 360.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.seat_angle",
        unit: "deg",
        // EN 81-50 5.11.2.3.1.1 asks for at least 25 deg; grooves are cut at 25-45 deg.
        possible: [25.0, 180.0],
        typical: [25.0, 45.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.undercut_angle",
        unit: "deg",
        // EN 81-50 5.11.2.3.1: at most 105 deg; cut at 75-105 deg as the undercut U grooves.
        possible: [0.0, 105.0],
        typical: [75.0, 105.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.braking_deceleration",
        unit: "m/s^2",
        // EN 81-50 5.11.2.2.2: at least 0.5 (0.8 with reduced-stroke buffers); brakes and safety
        // gear stop the car at up to 1 g.
        possible: [0.5, 9.81],
        typical: [0.5, 5.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(d: &RawDrive, put: &mut dyn FnMut(&str, Option<f64>)) {
    let int = |n: Option<i64>| n.map(|n| n as f64);
    put("drive.speed", d.speed);
    put("drive.acceleration", d.acceleration);
    put("drive.sheave_diameter", d.sheave_diameter);
    put("drive.pulley_diameter", d.pulley_diameter);
    put("drive.simple_bends", int(d.simple_bends));
    put("drive.reverse_bends", int(d.reverse_bends));
    put("drive.groove_angle", d.groove_angle);
    put("drive.wrap_angle", d.wrap_angle);
    put("drive.seat_angle", d.seat_angle);
    put("drive.undercut_angle", d.undercut_angle);
    put("drive.braking_deceleration", d.braking_deceleration);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &[
    "drive.simple_bends",
    "drive.reverse_bends",
    "drive.pulley_diameter",
    "drive.groove_angle",
    "drive.wrap_angle",
    "drive.seat_angle",
    "drive.undercut_angle",
    "drive.braking_deceleration",
];
