//! Serde mirror of the problem TOML, exactly as written in the file (no defaults filled in, no units
//! converted). Unknown keys are refused (`deny_unknown_fields`). See the README for every key.
//!
//! The same types generate the problem file's JSON Schema ([`super::schema`]): each field's doc comment
//! is its description, and its `schemars` attributes carry the unit (`x-unit`), the default and the
//! accepted range the validation enforces.

use super::defaults::{
    DEFAULT_ACCELERATION_LIMIT, DEFAULT_BRAKE_DELAY_S, DEFAULT_BRAKE_RISE_S, DEFAULT_GRID_POINTS,
    DEFAULT_LEVELLING_M, DEFAULT_SEED, DEFAULT_VIBRATION_A95, DEFAULT_VIBRATION_PP, MAX_BALANCE,
    MAX_COMFORT_LOWPASS_HZ, MAX_GRID_POINTS, MAX_LOAD_FRACTION, MAX_MODES, MAX_TIME_STEP_S,
    MIN_GRID_POINTS,
};
use super::{ModelSettings, G};
use crate::comfort::ComfortSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A hoistopt problem file: one traction lift (1:1 roping), its design space and its limits. SI units
/// throughout (m, kg, s, N) except `drive.groove_angle` in degrees.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "hoistopt problem file")]
pub struct RawProblem {
    /// Free text shown in reports.
    #[schemars(extend("x-unit" = "-"))]
    pub title: Option<String>,
    /// Project name or number, printed in the report's title block.
    #[schemars(extend("x-unit" = "-"))]
    pub project: Option<String>,
    /// Revision of the calculation (`"A"`, `"2"`), printed in the report's title block.
    #[schemars(extend("x-unit" = "-"))]
    pub revision: Option<String>,
    /// Engineer responsible for the calculation, printed in the report's title block.
    #[schemars(extend("x-unit" = "-"))]
    pub engineer: Option<String>,
    /// The hoistway.
    #[schemars(required)]
    pub hoistway: Option<RawHoistway>,
    /// The car.
    #[schemars(required)]
    pub car: Option<RawCar>,
    /// The drive: rated motion and traction sheave.
    #[schemars(required)]
    pub drive: Option<RawDrive>,
    /// Compensation ropes and pit tension device.
    pub compensation: Option<RawCompensation>,
    /// The counterweight (optional).
    pub counterweight: Option<RawCounterweight>,
    /// Rope and car damping.
    pub damping: Option<RawDamping>,
    /// Rope catalogue entries: a built-in id overrides only the fields given, a new id needs all four
    /// figures.
    #[serde(default)]
    pub rope: Vec<RawRope>,
    /// The design space searched by `solve`.
    #[schemars(required)]
    pub design: Option<RawDesign>,
    /// Reference design (used by `simulate`, `profile`, `sweep`; compared in reports).
    pub baseline: Option<RawBaseline>,
    /// Load cases evaluated.
    pub cases: Option<RawCases>,
    /// Ride-comfort, trip-time and rope-safety limits.
    pub limits: Option<RawLimits>,
    /// What `solve` minimises.
    pub objective: Option<RawObjective>,
    /// Simulator settings.
    pub model: Option<RawModel>,
    /// Ride-quality analysis settings (rate, filters, percentile); absent keys keep the defaults.
    pub comfort: Option<RawComfort>,
    /// Optimiser settings.
    pub solver: Option<RawSolver>,
    pub machine: Option<RawMachine>,
    /// The emergency stop simulated on the coupled model (optional; present = the stop checks run in
    /// `simulate` and `solve`). Needs `[counterweight]` and `[machine]`.
    pub emergency_stop: Option<RawEmergencyStop>,
    /// Uncertain inputs: every combination of the listed values is a scenario; every constraint and
    /// the objective are taken at the worst scenario × load case.
    pub uncertainty: Option<RawUncertainty>,
}

/// `\[uncertainty\]`: lists of values of uncertain inputs (each 1 to 16 values, at most 64
/// combinations); a list not given keeps the nominal value.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawUncertainty {
    /// Factors multiplying every rope's EA, each in (0, 10] [-].
    #[schemars(extend("x-unit" = "-", "minItems" = 1, "maxItems" = 16))]
    pub axial_stiffness_factor: Option<Vec<f64>>,
    /// Rope loss times replacing damping.rope_loss_time, each >= 0 \[s\].
    #[schemars(extend("x-unit" = "s", "minItems" = 1, "maxItems" = 16))]
    pub rope_loss_time: Option<Vec<f64>>,
    /// Eccentricity phases replacing machine.eccentricity_phase, each finite; needs a
    /// machine.eccentricity \[deg\].
    #[schemars(extend("x-unit" = "deg", "minItems" = 1, "maxItems" = 16))]
    pub eccentricity_phase: Option<Vec<f64>>,
}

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

/// `\[car\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCar {
    /// Car without frame and load \[kg\].
    #[schemars(required, extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub cabin_mass: Option<f64>,
    /// Rated load \[kg\].
    #[schemars(required, extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub rated_load: Option<f64>,
    /// Travelling-cable mass per metre carried by the car [kg/m], ≥ 0 (default 0 = none).
    #[schemars(extend("x-unit" = "kg/m", "minimum" = 0.0, "default" = 0.0))]
    pub travelling_cable: Option<f64>,
}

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

/// `\[compensation\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCompensation {
    /// Compensation rope mass per metre over the total hoist rope mass per metre (1 = full
    /// compensation) [-].
    #[schemars(extend("x-unit" = "-", "minimum" = 0.0, "default" = 0.0))]
    pub mass_ratio: Option<f64>,
    /// Total downward pull of the pit tension device \[N\].
    #[schemars(extend("x-unit" = "N", "minimum" = 0.0, "default" = 0.0))]
    pub tension: Option<f64>,
}

/// `\[counterweight\]`: the counterweight hanging on the other side of the traction sheave (1:1 roping).
/// Exactly one of `balance` and `mass` is given.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCounterweight {
    /// Balance ratio `q` [-], in `[0, 1]`: counterweight mass = cabin + frame + `q` * rated load.
    #[schemars(extend("x-unit" = "-", "minimum" = 0.0, "maximum" = MAX_BALANCE))]
    pub balance: Option<f64>,
    /// Fixed counterweight mass \[kg\], > 0 (instead of `balance`).
    #[schemars(extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub mass: Option<f64>,
    /// `l_wtop` \[m\], > 0: unstretched span from the sheave departure point to the counterweight hitch with
    /// the counterweight at its top (car at the bottom landing).
    #[schemars(required, extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub top_span: Option<f64>,
}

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

/// One `[\[rope\]]` entry. For a built-in id the missing fields keep the built-in values.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRope {
    /// Catalogue id (see `hoistopt ropes`); a built-in id overrides only the fields given.
    #[schemars(extend("x-unit" = "-", "minLength" = 1))]
    pub id: String,
    /// Nominal diameter d; defaults to the built-in value \[m\].
    #[schemars(extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub diameter: Option<f64>,
    /// Linear density rho; defaults to the built-in value [kg/m].
    #[schemars(extend("x-unit" = "kg/m", "exclusiveMinimum" = 0.0))]
    pub linear_density: Option<f64>,
    /// Minimum breaking load MBL; defaults to the built-in value \[N\].
    #[schemars(extend("x-unit" = "N", "exclusiveMinimum" = 0.0))]
    pub breaking_load: Option<f64>,
    /// Axial stiffness EA; defaults to the built-in value \[N\].
    #[schemars(extend("x-unit" = "N", "exclusiveMinimum" = 0.0))]
    pub axial_stiffness: Option<f64>,
}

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

/// `\[emergency_stop\]`: the machine brake dropped at rated speed (docs/model.md §11).
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawEmergencyStop {
    /// Total braking torque at the sheave shaft `T_b` \[N m\], > 0.
    #[schemars(required, extend("x-unit" = "N m", "exclusiveMinimum" = 0.0))]
    pub brake_torque: Option<f64>,
    /// Time from the stop command (motor torque cut at once) to the start of the brake torque's
    /// rise (the armature dropped, the linings touching) `t_d` \[s\], >= 0, default 0.2.
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = DEFAULT_BRAKE_DELAY_S))]
    pub brake_delay: Option<f64>,
    /// Time over which the brake torque rises linearly from 0 to `brake_torque` after the delay
    /// `t_r` \[s\], >= 0 (0: the full torque at once), default 0.05.
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = DEFAULT_BRAKE_RISE_S))]
    pub brake_rise: Option<f64>,
    /// Car positions above the bottom landing where the stop is commanded while cruising \[m\];
    /// default the lowest and the highest position at which the trip is at rated speed.
    #[schemars(extend("x-unit" = "m", "minItems" = 1, "maxItems" = 16))]
    pub positions: Option<Vec<f64>>,
    /// Load fractions of the rated load, each in [0, 1.25], default [0.0, 1.25]; directions are
    /// those of `\[cases\]` [-].
    #[schemars(extend("x-unit" = "-", "minItems" = 1, "maxItems" = 16))]
    pub load_fractions: Option<Vec<f64>>,
}

/// `\[objective\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawObjective {
    /// What `solve` minimises: "vibration", "flight_time", "moving_mass" or "pareto" (the front of
    /// worst-case vibration against flight time, knee recommended).
    #[schemars(extend(
        "x-unit" = "-",
        "default" = "vibration",
        "enum" = ["vibration", "flight_time", "moving_mass", "pareto"]
    ))]
    pub minimize: Option<String>,
    /// The second axis of the Pareto front (with `minimize = "pareto"` only): "flight_time" (trip
    /// time, s) or "moving_mass" (frame + hoist ropes + compensation, kg).
    #[schemars(extend(
        "x-unit" = "-",
        "default" = "flight_time",
        "enum" = ["flight_time", "moving_mass"]
    ))]
    pub pareto_against: Option<String>,
}

/// `\[model\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    /// Galerkin modes N [-].
    #[schemars(extend(
        "x-unit" = "-",
        "minimum" = 1,
        "maximum" = MAX_MODES,
        "default" = ModelSettings::default().modes
    ))]
    pub modes: Option<i64>,
    /// Integration step \[s\].
    #[schemars(extend(
        "x-unit" = "s",
        "exclusiveMinimum" = 0.0,
        "maximum" = MAX_TIME_STEP_S,
        "default" = ModelSettings::default().time_step
    ))]
    pub time_step: Option<f64>,
    /// Settling time simulated after arrival \[s\].
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = ModelSettings::default().tail))]
    pub tail: Option<f64>,
}

/// `\[comfort\]`: the ride-quality analysis of every trip (docs/model.md, ride quality). The search
/// analyses at the lowest rate, 256 Hz, whatever `sample_rate` is; the report's figures use it.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawComfort {
    /// Analysis sample rate of the reported figures \[Hz\]; coarser signals are resampled to it.
    #[schemars(extend(
        "x-unit" = "Hz",
        "minimum" = crate::comfort::MIN_SAMPLE_RATE_HZ,
        "default" = ComfortSettings::default().sample_rate_hz
    ))]
    pub sample_rate: Option<f64>,
    /// Cut-off (-3 dB) of the acceleration's Butterworth low-pass \[Hz\], below half the search's
    /// 256 Hz rate.
    #[schemars(extend(
        "x-unit" = "Hz",
        "exclusiveMinimum" = 0.0,
        "exclusiveMaximum" = MAX_COMFORT_LOWPASS_HZ,
        "default" = ComfortSettings::default().accel_lowpass_hz
    ))]
    pub accel_lowpass: Option<f64>,
    /// Order of the acceleration low-pass [-].
    #[schemars(extend(
        "x-unit" = "-",
        "minimum" = 1,
        "maximum" = crate::comfort::MAX_BUTTERWORTH_ORDER,
        "default" = ComfortSettings::default().accel_lowpass_order
    ))]
    pub accel_lowpass_order: Option<i64>,
    /// Cut-off (-3 dB) of the jerk's Butterworth low-pass \[Hz\], below half the search's 256 Hz rate.
    #[schemars(extend(
        "x-unit" = "Hz",
        "exclusiveMinimum" = 0.0,
        "exclusiveMaximum" = MAX_COMFORT_LOWPASS_HZ,
        "default" = ComfortSettings::default().jerk_lowpass_hz
    ))]
    pub jerk_lowpass: Option<f64>,
    /// Order of the jerk low-pass [-].
    #[schemars(extend(
        "x-unit" = "-",
        "minimum" = 1,
        "maximum" = crate::comfort::MAX_BUTTERWORTH_ORDER,
        "default" = ComfortSettings::default().jerk_lowpass_order
    ))]
    pub jerk_lowpass_order: Option<i64>,
    /// Percentile of A95 and V95 \[%\] (nearest rank).
    #[schemars(extend(
        "x-unit" = "%",
        "exclusiveMinimum" = 0.0,
        "maximum" = 100.0,
        "default" = ComfortSettings::default().percentile
    ))]
    pub percentile: Option<f64>,
    /// Dead band of the zero crossings of the peak-to-peak analysis \[m/s²\]: a half-cycle of the
    /// Wk-weighted car acceleration starts when the signal, last beyond one side of ±pp_dead_band,
    /// passes beyond the other (default 0.5 mm/s²); 0 counts every sign change.
    #[schemars(extend(
        "x-unit" = "m/s^2",
        "minimum" = 0.0,
        "default" = ComfortSettings::default().pp_dead_band_mps2
    ))]
    pub pp_dead_band: Option<f64>,
}

/// `\[solver\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSolver {
    /// Seed of every random choice of the optimiser [-].
    #[schemars(extend("x-unit" = "-", "minimum" = 0, "default" = DEFAULT_SEED))]
    pub seed: Option<i64>,
    /// "optimize" (global search and local refinement) or "grid" (full grid).
    #[schemars(extend("x-unit" = "-", "default" = "optimize", "enum" = ["optimize", "grid"]))]
    pub method: Option<String>,
    /// Points per continuous axis for the grid method [-].
    #[schemars(extend(
        "x-unit" = "-",
        "minimum" = MIN_GRID_POINTS,
        "maximum" = MAX_GRID_POINTS,
        "default" = DEFAULT_GRID_POINTS
    ))]
    pub grid_points: Option<i64>,
}

/// `\[machine\]`: the coupled drive (sheave inertia, speed loop, eccentricity, torque ripple); absent =
/// rigid sheave. Needs `\[counterweight\]`. With `inertia` alone it is the sheave inertia of the
/// emergency stops only: the trips keep the rigid sheave at ideal speed control.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMachine {
    /// `J` \[kg m²\], > 0: sheave + rotor inertia on the sheave shaft (gearless).
    #[schemars(required, extend("x-unit" = "kg m^2", "exclusiveMinimum" = 0.0))]
    pub inertia: Option<f64>,
    /// `f_b` \[Hz\], > 0: speed-loop bandwidth (the rigid-body mode of the system on the loop);
    /// required for the coupled drive, absent only in a table that gives `inertia` alone.
    #[schemars(extend("x-unit" = "Hz", "exclusiveMinimum" = 0.0))]
    pub speed_loop: Option<f64>,
    /// `zeta_b` [-], >= 0: speed-loop damping ratio, default 0.7.
    #[schemars(extend("x-unit" = "-", "minimum" = 0.0, "default" = 0.7))]
    pub speed_loop_damping: Option<f64>,
    /// `e` \[m\], >= 0: sheave eccentricity / radial runout, default 0.
    #[schemars(extend("x-unit" = "m", "minimum" = 0.0, "default" = 0.0))]
    pub eccentricity: Option<f64>,
    /// `phi_e` \[deg\]: phase of the eccentricity, default 0.
    #[schemars(extend("x-unit" = "deg", "default" = 0.0))]
    pub eccentricity_phase: Option<f64>,
    /// `T_rated` \[N m\], > 0: rated motor torque, required when ripple is given.
    #[schemars(extend("x-unit" = "N m", "exclusiveMinimum" = 0.0))]
    pub rated_torque: Option<f64>,
    /// `[[machine.ripple]]`: torque-ripple harmonics, zero or more.
    #[serde(default)]
    pub ripple: Vec<RawRipple>,
}

/// `[[machine.ripple]]`: one torque-ripple harmonic.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRipple {
    /// Harmonic order per sheave revolution [-], > 0.
    #[schemars(required, extend("x-unit" = "-", "exclusiveMinimum" = 0.0))]
    pub order: Option<f64>,
    /// Amplitude as a fraction of the rated torque [-], >= 0.
    #[schemars(required, extend("x-unit" = "-", "minimum" = 0.0))]
    pub amplitude: Option<f64>,
    /// Phase \[deg\], default 0.
    #[schemars(extend("x-unit" = "deg", "default" = 0.0))]
    pub phase: Option<f64>,
}
