//! Serde mirror of the problem TOML, exactly as written in the file (no defaults filled in, no units
//! converted). Unknown keys are refused (`deny_unknown_fields`). See the README for every key.

use serde::{Deserialize, Serialize};

/// The whole file.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawProblem {
    pub title: Option<String>,
    pub hoistway: Option<RawHoistway>,
    pub car: Option<RawCar>,
    pub drive: Option<RawDrive>,
    pub compensation: Option<RawCompensation>,
    pub counterweight: Option<RawCounterweight>,
    pub damping: Option<RawDamping>,
    #[serde(default)]
    pub rope: Vec<RawRope>,
    pub design: Option<RawDesign>,
    pub baseline: Option<RawBaseline>,
    pub cases: Option<RawCases>,
    pub limits: Option<RawLimits>,
    pub objective: Option<RawObjective>,
    pub model: Option<RawModel>,
    pub solver: Option<RawSolver>,
}

/// `\[hoistway\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawHoistway {
    /// \[m\]
    pub travel: Option<f64>,
    /// \[m\]
    pub top_span: Option<f64>,
    /// \[m\], default 0
    pub pit_loop: Option<f64>,
}

/// `\[car\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCar {
    /// \[kg\]
    pub cabin_mass: Option<f64>,
    /// \[kg\]
    pub rated_load: Option<f64>,
    /// Travelling-cable mass per metre carried by the car [kg/m], ≥ 0 (default 0 = none).
    pub travelling_cable: Option<f64>,
}

/// `\[drive\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawDrive {
    /// [m/s]
    pub speed: Option<f64>,
    /// [m/s²]
    pub acceleration: Option<f64>,
    /// \[m\]
    pub sheave_diameter: Option<f64>,
    /// "u" | "u-undercut" | "v"
    pub groove: Option<String>,
    /// \[deg\]
    pub groove_angle: Option<f64>,
    /// [-]
    pub simple_bends: Option<i64>,
    /// [-]
    pub reverse_bends: Option<i64>,
    /// \[m\]
    pub pulley_diameter: Option<f64>,
    /// Wrap angle `α` on the traction sheave \[deg\], in (0, 360] (single wrap ≤ 180, double wrap ≤ 360);
    /// required with `[counterweight]`.
    pub wrap_angle: Option<f64>,
    /// Seat angle `γ` of a U or undercut-U groove \[deg\], ≥ 25; required for those grooves with
    /// `[counterweight]`.
    pub seat_angle: Option<f64>,
    /// V grooves only: the groove is hardened (default false).
    pub hardened: Option<bool>,
    /// Undercut angle `β` of an unhardened V groove \[deg\], in (0, 105]; required for it with
    /// `[counterweight]`.
    pub undercut_angle: Option<f64>,
    /// Emergency-braking retardation of the traction check [m/s²], ≥ 0.5 and < g (default 0.5).
    pub braking_deceleration: Option<f64>,
    /// `"rope-slip"` (default: the stalled traction check applies) or `"safety-device"` (EN 81-20
    /// 5.5.3 c): the stalled check does not apply).
    pub stall_protection: Option<String>,
}

/// `\[compensation\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCompensation {
    /// [-]
    pub mass_ratio: Option<f64>,
    /// \[N\]
    pub tension: Option<f64>,
}

/// `\[counterweight\]`: the counterweight hanging on the other side of the traction sheave (1:1 roping).
/// Exactly one of `balance` and `mass` is given.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCounterweight {
    /// Balance ratio `q` [-], in `[0, 1]`: counterweight mass = cabin + frame + `q` * rated load.
    pub balance: Option<f64>,
    /// Fixed counterweight mass \[kg\], > 0 (instead of `balance`).
    pub mass: Option<f64>,
    /// `l_wtop` \[m\], > 0: unstretched span from the sheave departure point to the counterweight hitch with
    /// the counterweight at its top (car at the bottom landing).
    pub top_span: Option<f64>,
}

/// `\[damping\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawDamping {
    /// \[s\]
    pub rope_loss_time: Option<f64>,
    /// [N s/m]
    pub car: Option<f64>,
}

/// One `[\[rope\]]` entry. For a built-in id the missing fields keep the built-in values.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawRope {
    pub id: String,
    /// \[m\]
    pub diameter: Option<f64>,
    /// [kg/m]
    pub linear_density: Option<f64>,
    /// \[N\]
    pub breaking_load: Option<f64>,
    /// \[N\]
    pub axial_stiffness: Option<f64>,
}

/// `\[design\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// \[kg\]
    pub frame_mass: Option<Vec<f64>>,
    /// [-]
    pub rope_count: Option<Vec<i64>>,
    pub ropes: Option<Vec<String>>,
    /// [m/s³]
    pub jerk: Option<Vec<f64>>,
    pub jerk_mode: Option<String>,
}

/// One jerk or four corner jerks [m/s³].
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged)]
pub enum RawJerk {
    One(f64),
    Four(Vec<f64>),
}

/// `\[baseline\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawBaseline {
    /// \[kg\]
    pub frame_mass: Option<f64>,
    pub rope_count: Option<i64>,
    pub rope: Option<String>,
    pub jerk: Option<RawJerk>,
}

/// `\[cases\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCases {
    pub load_fractions: Option<Vec<f64>>,
    pub directions: Option<Vec<String>>,
}

/// "en81" or a number.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged)]
pub enum RawSafety {
    Number(f64),
    Rule(String),
}

/// `\[limits\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawLimits {
    /// [m/s²]
    pub vibration_pp: Option<f64>,
    /// [m/s²]
    pub vibration_a95: Option<f64>,
    /// [m/s²]
    pub acceleration: Option<f64>,
    /// \[s\]
    pub flight_time: Option<f64>,
    pub safety_factor: Option<RawSafety>,
}

/// `\[objective\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawObjective {
    pub minimize: Option<String>,
}

/// `\[model\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    pub modes: Option<i64>,
    /// \[s\]
    pub time_step: Option<f64>,
    /// \[s\]
    pub tail: Option<f64>,
}

/// `\[solver\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawSolver {
    pub seed: Option<i64>,
    pub method: Option<String>,
    pub grid_points: Option<i64>,
}
