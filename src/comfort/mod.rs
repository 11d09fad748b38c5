//! Ride-quality metrics of one trip, processed as a ride-quality analyser processes a measured car
//! acceleration (ISO 18738-1 style), plus pass/fail checks against `[limits]`.
//!
//! **Input** ([`RideSignal`]): time `t` \[s\] on the motion profile's time base (departure at the start of
//! phase 0), the car acceleration `a_car` [m/s²] (z up, gravity removed, docs/model.md §5), the vibration
//! acceleration `a_vib = a_car − a_cmd` [m/s²] and the commanded velocity [m/s] (z up).
//!
//! **Processing chain** (every number is a field of [`ComfortSettings`], echoed in the report):
//! 1. *Sampling*: if the input is uniform and at least `sample_rate_hz` (default 2048 Hz, at least
//!    256 Hz), it is used as is; otherwise it is resampled linearly onto a uniform grid at
//!    `sample_rate_hz` starting at `t[0]`.
//! 2. *Motion*: `a_car` low-pass filtered by a Butterworth filter of `accel_lowpass_order` (default 2) at
//!    `accel_lowpass_hz` (10 Hz). The acceleration phase is profile phases 0..3 (`+j1, 0, −j2`), the
//!    deceleration phase phases 4..7, whatever the travel direction; in each the maximum of `|a|` and its
//!    nearest-rank `percentile` (A95) over the samples are reported. Jerk: central difference of the
//!    filtered acceleration, low-pass filtered again (Butterworth `jerk_lowpass_order`, default 2, at
//!    `jerk_lowpass_hz`, default 5 Hz); `jerk_max` is the maximum `|jerk|` over the trip. Velocity: maximum
//!    `|v|` and the nearest-rank percentile (V95) of `|v|` over the trip samples.
//! 3. *Vibration*: the car acceleration `a_car` weighted by ISO 2631-1 `Wk` ([`wk`], bilinear transform
//!    at the analysis rate); half-cycle peaks and peak-to-peak values ([`peaks`], zero crossings with a
//!    dead band of `pp_dead_band_mps2`, default 0.5 mm/s², each region analysed as a record of its
//!    own, its two edge segments clipped to it counting as half-cycles, the signal at its ends
//!    interpolated); maximum and A95 of
//!    the p-p values over the constant-acceleration regions (profile phases 1, 3, 5 with positive
//!    duration: constant acceleration, cruise, constant deceleration, [`CONSTANT_REGION_PHASES`]) and,
//!    for reference, over the whole trip. This is the figure an analyser on the car floor reports: it
//!    sees only `a_car`, so the commanded motion's own content above the `Wk` high-pass (0.4 Hz,
//!    second order) counts. Each jerk corner of the profile is a step in `da/dt`; the high-pass turns it
//!    into a decaying transient (time constant `1/(ζ ω1)` = 0.56 s for `Q1 = 1/√2`) that reaches into
//!    the following constant-acceleration region, and that transient is part of the measured p-p.
//!    The same chain applied to the residual `a_vib = a_car − a_cmd` gives the `*_residual_*` figures:
//!    the vibration of the rope–car system alone, for diagnosis (neither checked nor optimised). With
//!    `a_cmd ≡ 0` (a constant-velocity signal) both coincide.
//! 4. *Checks*: `vibration_pp` (constant-region max p-p of `Wk(a_car)` vs `limits.vibration_pp`),
//!    `vibration_a95` (its constant-region A95 vs `limits.vibration_a95`), `acceleration`
//!    (`max(accel_max, decel_max)` vs `limits.acceleration`); pass when `value <= limit`, margin
//!    `limit − value`.
//!
//! **Region boundaries.** The regions are the commanded profile's zero-jerk phases exactly, from the
//! jerk corner that starts each to the one that ends it, with no settling guard: ISO 18738-1 (as its
//! published summaries describe it) takes the vibration regions from the measured motion, not from a
//! filter-settling rule, and the open analyser code we read (an ISO 18738 / GB/T 24474 tool that
//! thresholds the integrated velocity at 5 % and 95 % of its maximum) evaluates the measured
//! acceleration from the boundary on, without a guard either. A guard would hide exactly the transient
//! an analyser shows, so none is applied. Such a 95 %-velocity boundary starts the cruise region inside
//! the last jerk phase, earlier than ours: its cruise region contains ours.
//!
//! Every filter runs forward in time (causal, like a real-time analyser) and starts in the steady state
//! of a signal at rest at its first sample ([`filters`]); the simulated car starts at rest, so there is
//! no start-up transient. The *trip* is the flight `[start of phase 0, end of phase 6]`; the settling
//! tail after arrival is not included.
//!
//! **What is ours, not ISO 18738's** (the standard is paywalled; these choices follow its published
//! summary and common analyser practice but are not checked against its text): the 10 Hz filter's type
//! and order, the jerk filter (5 Hz, Butterworth order 2) and the central-difference derivative, the
//! nearest-rank percentile convention, taking the motion phases and constant-acceleration regions
//! directly from the commanded profile (ISO 18738 finds boundaries from the measured signal; for a car
//! that follows its command the two differ by the drive's lag and the ride's ripple), overlapping
//! adjacent p-p pairs, analysing each region as a record of its own (its edge segments clipped to
//! it count, as in the open analyser above), the zero crossings' dead band (a simulated signal has
//! no instrument noise floor to set how small a crossing counts), V95 as a percentile of
//! `|v|` over the flight, and metrics of an empty region reported as 0.

pub mod filters;
pub mod peaks;
pub mod wk;

pub use wk::{wk_magnitude_analog, WkParameters};

use crate::motion::Profile;
use filters::{butterworth_lowpass, Cascade};
use serde::Serialize;

/// Smallest analysis sample rate accepted \[Hz\] (twice the 100 Hz upper band limit of ISO 2631-1 `Wk`, plus margin).
pub const MIN_SAMPLE_RATE_HZ: f64 = 256.0;

/// Relative spread of time steps below which an input counts as uniformly sampled [-]: float rounding of
/// `t_k = t_0 + k dt` is far below this, a genuinely non-uniform grid far above.
const UNIFORM_STEP_TOL: f64 = 1e-6;

/// Highest Butterworth order accepted for the motion filters [-].
pub const MAX_BUTTERWORTH_ORDER: u32 = 8;

/// Number of motion-profile phases.
const PHASES: usize = 7;

/// The profile phases whose p-p values are the constant-acceleration regions: constant acceleration,
/// cruise, constant deceleration (the zero-jerk phases), taken without a settling guard at their edges.
pub const CONSTANT_REGION_PHASES: [usize; 3] = [1, 3, 5];

/// Fewest p-p values above the noise floor for an A95 that is a percentile [-]: with the nearest
/// rank `⌈0.95 n⌉`, every `n ≤ 19` gives rank `n`, so the A95 of fewer than 20 values is their
/// maximum; from 20 on it is the second largest or lower.
pub const MIN_PP_VALUES: usize = 20;

/// p-p values below this are counted but not as vibration when judging whether an A95 rests on
/// enough values [m/s²]: 1/15 of the 0.015 m/s² peak Wk-weighted vertical vibration that half of
/// alert, fit persons just detect (ISO 2631-1:1997 Annex C.3). Without a dead band most half-cycles
/// of a quiet ride's simulated signal in the constant regions are a few µm/s², which dilute the
/// percentile (`midrise-60m`'s empty car going down: 76 p-p values, 73 of them below 4 µm/s², an
/// A95 of 4 µm/s² beside a maximum of 0.043 m/s²); with [`PP_DEAD_BAND_MPS2`] every p-p value
/// exceeds 1 mm/s², and the count says how many real half-cycles the A95 rests on.
pub const PP_NOISE_FLOOR_MPS2: f64 = 1.0e-3;

/// Default dead band of the zero crossings of the p-p analysis [m/s²]: half of
/// [`PP_NOISE_FLOOR_MPS2`], 1/20 of the 0.01 m/s² to which ride-quality figures are reported and
/// 1/200 of the smallest shipped limit. It keeps the µm/s² wobbles of a quiet ride's cruise about zero
/// from splitting half-cycles, so that the A95 is a percentile of the ride's real half-cycles
/// (`midrise-60m`'s recommended design, empty car going down: 2 p-p values, A95 = max = 0.057 m/s²,
/// flagged as resting on few values, instead of 0.000 m/s² from 78 values of which 74 are below
/// 1 mm/s²); each region's edge segments count ([`peaks::region_peaks`]), so a quiet region keeps
/// the p-p value of the transient that reaches into it. On a busy ride (the seed lift, 6 ×
/// 8x19S-FC-13, 1427 kg, jerk 0.305 m/s³) the band moves no maximum, and an A95 by up to 7 % (full car down, second scenario: 0.049
/// → 0.052 m/s²) where a dip inside the band had split a half-cycle in two.
pub const PP_DEAD_BAND_MPS2: f64 = 0.5e-3;

/// Percentile convention used for A95 and V95.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PercentileConvention {
    /// Sorted ascending, the value of rank `ceil(p n / 100)` (1-based).
    NearestRank,
}

/// How each filter's state is initialised at the first sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FilterStart {
    /// Steady state of a signal at rest at its first value (zero state for a zero first value).
    AtRestAtFirstValue,
}

/// How a signal coarser than the analysis rate is brought onto the analysis grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Resampling {
    /// Linear interpolation between input samples.
    Linear,
}

/// How jerk is derived from the filtered acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum JerkDerivative {
    /// `(a[i+1] − a[i−1]) / (2 dt)`, one-sided at the ends.
    CentralDifference,
}

/// Every setting of the ride-quality analysis (echoed in every report).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComfortSettings {
    /// Analysis sample rate \[Hz\], at least [`MIN_SAMPLE_RATE_HZ`]; coarser input is resampled to it.
    pub sample_rate_hz: f64,
    /// Resampling method for coarse or non-uniform input.
    pub resampling: Resampling,
    /// Acceleration low-pass cut-off (−3 dB) \[Hz\].
    pub accel_lowpass_hz: f64,
    /// Order of the acceleration Butterworth low-pass [-].
    pub accel_lowpass_order: u32,
    /// Derivative used for jerk.
    pub jerk_derivative: JerkDerivative,
    /// Jerk low-pass cut-off (−3 dB) \[Hz\].
    pub jerk_lowpass_hz: f64,
    /// Order of the jerk Butterworth low-pass [-].
    pub jerk_lowpass_order: u32,
    /// `Wk` weighting parameters.
    pub wk: WkParameters,
    /// Percentile of A95 / V95 [%].
    pub percentile: f64,
    /// Percentile convention.
    pub percentile_convention: PercentileConvention,
    /// Filter start-up treatment.
    pub filter_start: FilterStart,
    /// Half-width of the band about zero that a Wk-weighted signal must leave on the other side for
    /// a zero crossing of the peak-to-peak analysis \[m/s²\], ≥ 0 ([`peaks`]); 0 counts every sign
    /// change.
    pub pp_dead_band_mps2: f64,
}

impl Default for ComfortSettings {
    fn default() -> Self {
        ComfortSettings {
            sample_rate_hz: 2048.0,
            resampling: Resampling::Linear,
            accel_lowpass_hz: 10.0,
            accel_lowpass_order: 2,
            jerk_derivative: JerkDerivative::CentralDifference,
            jerk_lowpass_hz: 5.0,
            jerk_lowpass_order: 2,
            wk: WkParameters::default(),
            percentile: 95.0,
            percentile_convention: PercentileConvention::NearestRank,
            filter_start: FilterStart::AtRestAtFirstValue,
            pp_dead_band_mps2: PP_DEAD_BAND_MPS2,
        }
    }
}

/// Length of the window after arrival (the end of the profile's last phase) over which the arrival
/// figures are taken \[s\]: the car at the landing with its doors opening.
pub const ARRIVAL_WINDOW_S: f64 = 2.0;

/// One sampled trip (all slices of equal length).
#[derive(Debug, Clone, Copy)]
pub struct RideSignal<'a> {
    /// Sample times \[s\], strictly increasing, on the profile's time base.
    pub t: &'a [f64],
    /// Car acceleration, z up, gravity removed [m/s²].
    pub car_accel: &'a [f64],
    /// Car vibration acceleration `a_car − a_cmd`, z up [m/s²].
    pub car_accel_vib: &'a [f64],
    /// Commanded velocity, z up [m/s].
    pub velocity: &'a [f64],
}

/// Start time and duration of one motion-profile phase [s, s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhaseSpan {
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\], ≥ 0.
    pub duration: f64,
}

impl PhaseSpan {
    /// The seven phase spans of a motion profile.
    pub fn of_profile(profile: &Profile) -> [PhaseSpan; PHASES] {
        profile.phases().map(|p| PhaseSpan {
            start: p.start,
            duration: p.duration,
        })
    }

    /// End time \[s\].
    pub fn end(&self) -> f64 {
        self.start + self.duration
    }
}

/// One pass/fail check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// `vibration_pp`, `vibration_a95` or `acceleration`.
    pub name: String,
    /// Measured value (m/s² for all three checks).
    pub value: f64,
    /// Limit (same unit).
    pub limit: f64,
    /// `limit − value` (same unit); negative when failing.
    pub margin: f64,
    /// `value <= limit`.
    pub pass: bool,
}

/// Ride-quality metrics of one trip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComfortReport {
    /// Max peak-to-peak of the Wk-weighted car acceleration `a_car` over the constant-acceleration
    /// regions [m/s²] (what an analyser on the car floor measures; checked and optimised).
    pub vibration_pp_max_mps2: f64,
    /// A95 of the Wk-weighted `a_car` peak-to-peak over the constant-acceleration regions [m/s²].
    pub vibration_pp_a95_mps2: f64,
    /// Max Wk-weighted `a_car` peak-to-peak over the whole trip [m/s²] (reference).
    pub vibration_pp_max_trip_mps2: f64,
    /// A95 of the Wk-weighted `a_car` peak-to-peak over the whole trip [m/s²] (reference).
    pub vibration_pp_a95_trip_mps2: f64,
    /// Max Wk-weighted peak-to-peak of the residual `a_car − a_cmd` over the constant-acceleration
    /// regions [m/s²] (diagnosis: the part not caused by the commanded motion itself).
    pub vibration_pp_residual_max_mps2: f64,
    /// A95 of the Wk-weighted residual peak-to-peak over the constant-acceleration regions [m/s²].
    pub vibration_pp_residual_a95_mps2: f64,
    /// Max Wk-weighted residual peak-to-peak over the whole trip [m/s²].
    pub vibration_pp_residual_max_trip_mps2: f64,
    /// A95 of the Wk-weighted residual peak-to-peak over the whole trip [m/s²].
    pub vibration_pp_residual_a95_trip_mps2: f64,
    /// Max |filtered acceleration| in the acceleration phase [m/s²].
    pub accel_max_mps2: f64,
    /// A95 of |filtered acceleration| in the acceleration phase [m/s²].
    pub accel_a95_mps2: f64,
    /// Max |filtered acceleration| in the deceleration phase [m/s²].
    pub decel_max_mps2: f64,
    /// A95 of |filtered acceleration| in the deceleration phase [m/s²].
    pub decel_a95_mps2: f64,
    /// Max |jerk| over the trip [m/s³].
    pub jerk_max_mps3: f64,
    /// Max |velocity| over the trip [m/s].
    pub velocity_max_mps: f64,
    /// V95: percentile of |velocity| over the trip [m/s].
    pub v95_mps: f64,
    /// Number of `a_car` p-p values in the constant-acceleration regions [-].
    pub vibration_pp_count: usize,
    /// Number of those p-p values at or above [`PP_NOISE_FLOOR_MPS2`] [-].
    pub vibration_pp_count_above_floor: usize,
    /// The A95 rests on too few p-p values: fewer than [`MIN_PP_VALUES`] at or above
    /// [`PP_NOISE_FLOOR_MPS2`], so that it is the largest value or rests on values below any
    /// perceptible vibration.
    pub vibration_pp_few_peaks: bool,
    /// Peak-to-peak (largest minus smallest value) of the Wk-weighted `a_car` in the
    /// [`ARRIVAL_WINDOW_S`] after arrival (the car at the landing, doors opening) [m/s²]: the
    /// ring-down and the transient of the last jerk corner (reported, not checked).
    pub arrival_vibration_pp_mps2: f64,
    /// Largest `|d_dyn|` in the same window \[m\] (set from the simulated dynamic displacement;
    /// `None` for a signal without one).
    pub arrival_d_dyn_max_m: Option<f64>,
    /// Time after arrival the signal covers, at most [`ARRIVAL_WINDOW_S`] \[s\]: what the two
    /// arrival figures cover (shorter when the simulated tail is).
    pub arrival_window_s: f64,
    /// Sample rate the analysis ran at \[Hz\].
    pub analysis_rate_hz: f64,
    /// Pass/fail checks.
    pub checks: Vec<Check>,
    /// The settings used.
    pub settings: ComfortSettings,
}

/// Why a signal could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComfortError {
    /// The slices have different lengths.
    #[error(
        "signal slices differ in length: t {t}, car_accel {a}, car_accel_vib {v}, velocity {vel}"
    )]
    LengthMismatch {
        /// Length of `t`.
        t: usize,
        /// Length of `car_accel`.
        a: usize,
        /// Length of `car_accel_vib`.
        v: usize,
        /// Length of `velocity`.
        vel: usize,
    },
    /// Fewer than two samples.
    #[error("signal has {0} sample(s); at least 2 are needed")]
    TooShort(usize),
    /// Time not strictly increasing at a sample.
    #[error("time is not strictly increasing at sample {0}")]
    TimeNotIncreasing(usize),
    /// A NaN or infinite sample.
    #[error("{name}[{index}] is not a finite number")]
    NonFinite {
        /// Slice name.
        name: &'static str,
        /// Sample index.
        index: usize,
    },
    /// A setting outside its admissible range.
    #[error("comfort setting {name} = {value}: {rule}")]
    Setting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule broken.
        rule: String,
    },
}

/// Check every setting; the first broken rule is returned.
fn check_settings(s: &ComfortSettings) -> Result<(), ComfortError> {
    let bad = |name, value, rule: String| Err(ComfortError::Setting { name, value, rule });
    let rate_ok = s.sample_rate_hz >= MIN_SAMPLE_RATE_HZ && s.sample_rate_hz.is_finite();
    if !rate_ok {
        return bad(
            "sample_rate_hz",
            s.sample_rate_hz,
            format!("must be a finite rate of at least {MIN_SAMPLE_RATE_HZ} Hz"),
        );
    }
    let nyq = s.sample_rate_hz / 2.0;
    for (name, f) in [
        ("accel_lowpass_hz", s.accel_lowpass_hz),
        ("jerk_lowpass_hz", s.jerk_lowpass_hz),
        ("wk.f1_hz", s.wk.f1_hz),
        ("wk.f2_hz", s.wk.f2_hz),
        ("wk.f3_hz", s.wk.f3_hz),
        ("wk.f4_hz", s.wk.f4_hz),
        ("wk.f5_hz", s.wk.f5_hz),
        ("wk.f6_hz", s.wk.f6_hz),
    ] {
        if !(f > 0.0 && f < nyq) {
            return bad(
                name,
                f,
                format!("must lie between 0 and the Nyquist frequency {nyq} Hz"),
            );
        }
    }
    for (name, q) in [
        ("wk.q_band", s.wk.q_band),
        ("wk.q4", s.wk.q4),
        ("wk.q5", s.wk.q5),
        ("wk.q6", s.wk.q6),
    ] {
        if !(q > 0.0 && q.is_finite()) {
            return bad(name, q, "must be positive".into());
        }
    }
    for (name, o) in [
        ("accel_lowpass_order", s.accel_lowpass_order),
        ("jerk_lowpass_order", s.jerk_lowpass_order),
    ] {
        if !(1..=MAX_BUTTERWORTH_ORDER).contains(&o) {
            return bad(
                name,
                o as f64,
                format!("must be between 1 and {MAX_BUTTERWORTH_ORDER}"),
            );
        }
    }
    if !(s.percentile > 0.0 && s.percentile <= 100.0) {
        return bad("percentile", s.percentile, "must lie in (0, 100]".into());
    }
    Ok(())
}

/// Check the signal's shape and values.
fn check_signal(sig: &RideSignal) -> Result<(), ComfortError> {
    let n = sig.t.len();
    if sig.car_accel.len() != n || sig.car_accel_vib.len() != n || sig.velocity.len() != n {
        return Err(ComfortError::LengthMismatch {
            t: n,
            a: sig.car_accel.len(),
            v: sig.car_accel_vib.len(),
            vel: sig.velocity.len(),
        });
    }
    if n < 2 {
        return Err(ComfortError::TooShort(n));
    }
    for (name, x) in [
        ("t", sig.t),
        ("car_accel", sig.car_accel),
        ("car_accel_vib", sig.car_accel_vib),
        ("velocity", sig.velocity),
    ] {
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(ComfortError::NonFinite { name, index });
        }
    }
    if let Some(i) = sig
        .t
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(ComfortError::TimeNotIncreasing(i + 1));
    }
    Ok(())
}

/// The signal on the uniform analysis grid.
struct Grid {
    /// Sample times \[s\].
    t: Vec<f64>,
    /// Car acceleration [m/s²].
    a: Vec<f64>,
    /// Vibration acceleration [m/s²].
    a_vib: Vec<f64>,
    /// Velocity [m/s].
    v: Vec<f64>,
    /// Sample rate \[Hz\].
    fs: f64,
}

/// Linear interpolation of `(t, x)` at the increasing times `tq` (clamped at the ends).
fn interpolate_linear(t: &[f64], x: &[f64], tq: &[f64]) -> Vec<f64> {
    let mut j = 0;
    tq.iter()
        .map(|&tk| {
            while j + 2 < t.len() && t[j + 1] < tk {
                j += 1;
            }
            let (t0, t1) = (t[j], t[j + 1]);
            let w = ((tk - t0) / (t1 - t0)).clamp(0.0, 1.0);
            x[j] + w * (x[j + 1] - x[j])
        })
        .collect()
}

/// Put the signal on the analysis grid: as is when uniform and fine enough, else resampled linearly.
fn to_grid(sig: &RideSignal, fs_min: f64) -> Grid {
    let n = sig.t.len();
    let span = sig.t[n - 1] - sig.t[0];
    let dt_mean = span / (n - 1) as f64;
    let uniform = sig
        .t
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt_mean).abs() <= UNIFORM_STEP_TOL * dt_mean);
    let native = 1.0 / dt_mean;
    if uniform && native >= fs_min {
        return Grid {
            t: sig.t.to_vec(),
            a: sig.car_accel.to_vec(),
            a_vib: sig.car_accel_vib.to_vec(),
            v: sig.velocity.to_vec(),
            fs: native,
        };
    }
    let m = (span * fs_min).floor() as usize + 1;
    let t: Vec<f64> = (0..m).map(|k| sig.t[0] + k as f64 / fs_min).collect();
    Grid {
        a: interpolate_linear(sig.t, sig.car_accel, &t),
        a_vib: interpolate_linear(sig.t, sig.car_accel_vib, &t),
        v: interpolate_linear(sig.t, sig.velocity, &t),
        t,
        fs: fs_min,
    }
}

/// Central-difference derivative on a uniform grid of step `dt` \[s\] (one-sided at the ends).
fn derivative(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| {
            if n < 2 {
                0.0
            } else if i == 0 {
                (x[1] - x[0]) / dt
            } else if i == n - 1 {
                (x[n - 1] - x[n - 2]) / dt
            } else {
                (x[i + 1] - x[i - 1]) / (2.0 * dt)
            }
        })
        .collect()
}

/// `|x|` of the samples whose time lies in `[t0, t1]`.
fn magnitudes_in(t: &[f64], x: &[f64], t0: f64, t1: f64) -> Vec<f64> {
    t.iter()
        .zip(x)
        .filter(|(&tk, _)| tk >= t0 && tk <= t1)
        .map(|(_, v)| v.abs())
        .collect()
}

/// Max and percentile of non-negative values (0 and 0 when empty).
fn max_and_percentile(v: &[f64], p: f64) -> (f64, f64) {
    let max = v.iter().fold(0.0f64, |m, &x| m.max(x));
    (max, peaks::percentile_nearest_rank(v, p).unwrap_or(0.0))
}

/// Peak-to-peak statistics of one Wk-weighted signal.
struct VibrationStats {
    /// Max p-p over the constant-acceleration regions [m/s²].
    max: f64,
    /// A95 of the p-p values over those regions [m/s²].
    a95: f64,
    /// Max p-p over the whole trip [m/s²].
    max_trip: f64,
    /// A95 of the p-p values over the whole trip [m/s²].
    a95_trip: f64,
    /// Number of p-p values in the constant-acceleration regions [-].
    count: usize,
    /// Number of those at or above [`PP_NOISE_FLOOR_MPS2`] [-].
    count_above_floor: usize,
}

/// Half-cycle p-p statistics of the weighted signal `a_w` (samples at times `t` \[s\]) over the
/// constant-acceleration regions (phases 1, 3, 5 of positive duration) and over `trip` \[s, s\], with
/// the `p`-th nearest-rank percentile and zero crossings of `dead_band` [m/s²].
fn vibration_stats(
    a_w: &[f64],
    t: &[f64],
    phases: &[PhaseSpan; PHASES],
    trip: (f64, f64),
    p: f64,
    dead_band: f64,
) -> VibrationStats {
    let pp_over =
        |t0: f64, t1: f64| peaks::peak_to_peak(&peaks::region_peaks(a_w, t, t0, t1, dead_band));
    let mut pp_const = Vec::new();
    for &i in &CONSTANT_REGION_PHASES {
        let ph = phases[i];
        if ph.duration > 0.0 {
            pp_const.extend(pp_over(ph.start, ph.end()));
        }
    }
    let pp_trip = pp_over(trip.0, trip.1);
    let (max, a95) = max_and_percentile(&pp_const, p);
    let (max_trip, a95_trip) = max_and_percentile(&pp_trip, p);
    VibrationStats {
        max,
        a95,
        max_trip,
        a95_trip,
        count: pp_const.len(),
        count_above_floor: pp_const
            .iter()
            .filter(|&&v| v >= PP_NOISE_FLOOR_MPS2)
            .count(),
    }
}

/// A check `value <= limit`.
fn check(name: &str, value: f64, limit: f64) -> Check {
    Check {
        name: name.to_string(),
        value,
        limit,
        margin: limit - value,
        pass: value <= limit,
    }
}

/// The ride-quality limits the checks compare against.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComfortLimits {
    /// Max peak-to-peak Wk-weighted vertical vibration in the constant-acceleration and cruise
    /// regions [m/s²].
    pub vibration_pp: f64,
    /// A95 of the peak-to-peak vertical vibration in those regions [m/s²].
    pub vibration_a95: f64,
    /// Max |car acceleration| [m/s²].
    pub acceleration: f64,
}

/// Evaluate one trip of the given motion profile (see the module doc for the processing chain). The
/// signal's time base must be the profile's (departure at `t = 0`).
pub fn evaluate(
    signal: &RideSignal,
    profile: &Profile,
    limits: &ComfortLimits,
    settings: &ComfortSettings,
) -> Result<ComfortReport, ComfortError> {
    evaluate_phases(signal, &PhaseSpan::of_profile(profile), limits, settings)
}

/// The signal the vibration checks evaluate: `Wk(a_car)`, the ISO 2631-1 weighted car acceleration on
/// the analysis grid (the input resampled to `settings.sample_rate_hz` when coarser or uneven), as
/// `(t [s], Wk(a_car) [m/s²])`; and the regions whose peak-to-peak values the checks read (the
/// constant-acceleration, cruise and constant-deceleration phases of `profile`, those of non-zero
/// duration), as `(start, end)` \[s\].
pub type WeightedSignal = (Vec<f64>, Vec<f64>, Vec<(f64, f64)>);

/// [`WeightedSignal`] of one trip, computed by the chain [`evaluate`] uses.
pub fn weighted_car_accel(
    signal: &RideSignal,
    profile: &Profile,
    settings: &ComfortSettings,
) -> Result<WeightedSignal, ComfortError> {
    check_settings(settings)?;
    check_signal(signal)?;
    let g = to_grid(signal, settings.sample_rate_hz);
    let aw = settings.wk.digital(g.fs).filter(&g.a);
    let phases = PhaseSpan::of_profile(profile);
    let regions = CONSTANT_REGION_PHASES
        .iter()
        .map(|&i| phases[i])
        .filter(|p| p.duration > 0.0)
        .map(|p| (p.start, p.end()))
        .collect();
    Ok((g.t, aw, regions))
}

/// Evaluate one trip given the seven phase spans of its motion profile (phases 0..3 accelerate, 3 is
/// cruise, 4..7 decelerate). See the module doc for the processing chain.
pub fn evaluate_phases(
    signal: &RideSignal,
    phases: &[PhaseSpan; PHASES],
    limits: &ComfortLimits,
    settings: &ComfortSettings,
) -> Result<ComfortReport, ComfortError> {
    check_settings(settings)?;
    check_signal(signal)?;
    let g = to_grid(signal, settings.sample_rate_hz);
    let fs = g.fs;
    let p = settings.percentile;

    // Motion.
    let lp_a = Cascade::from_analog(
        &butterworth_lowpass(settings.accel_lowpass_hz, settings.accel_lowpass_order),
        fs,
    );
    let lp_j = Cascade::from_analog(
        &butterworth_lowpass(settings.jerk_lowpass_hz, settings.jerk_lowpass_order),
        fs,
    );
    let a_f = lp_a.filter(&g.a);
    let jerk = lp_j.filter(&derivative(&a_f, 1.0 / fs));
    let trip = (phases[0].start, phases[PHASES - 1].end());
    let accel = (phases[0].start, phases[2].end());
    let decel = (phases[4].start, phases[6].end());
    let (accel_max, accel_a95) =
        max_and_percentile(&magnitudes_in(&g.t, &a_f, accel.0, accel.1), p);
    let (decel_max, decel_a95) =
        max_and_percentile(&magnitudes_in(&g.t, &a_f, decel.0, decel.1), p);
    let (jerk_max, _) = max_and_percentile(&magnitudes_in(&g.t, &jerk, trip.0, trip.1), p);
    let (velocity_max, v95) = max_and_percentile(&magnitudes_in(&g.t, &g.v, trip.0, trip.1), p);

    // Vibration: the analyser's figure from the car acceleration, the residual for diagnosis.
    let wk = settings.wk.digital(fs);
    let band = settings.pp_dead_band_mps2;
    let car = vibration_stats(&wk.filter(&g.a), &g.t, phases, trip, p, band);
    let residual = vibration_stats(&wk.filter(&g.a_vib), &g.t, phases, trip, p, band);

    let arrival = phases[PHASES - 1].end();
    let arrival_end = (arrival + ARRIVAL_WINDOW_S).min(g.t[g.t.len() - 1]);
    // Max − min of the weighted signal in the window: defined whether or not it crosses zero (the
    // slow transient of the last jerk corner through Wk's high-pass can keep the ring on one side).
    let arrival_pp = {
        let aw = wk.filter(&g.a);
        let (lo, hi) =
            g.t.iter()
                .zip(&aw)
                .filter(|(&t, _)| t >= arrival && t <= arrival_end)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, &x)| {
                    (lo.min(x), hi.max(x))
                });
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    };
    let checks = vec![
        check("vibration_pp", car.max, limits.vibration_pp),
        check("vibration_a95", car.a95, limits.vibration_a95),
        check(
            "acceleration",
            accel_max.max(decel_max),
            limits.acceleration,
        ),
    ];
    Ok(ComfortReport {
        vibration_pp_max_mps2: car.max,
        vibration_pp_a95_mps2: car.a95,
        vibration_pp_max_trip_mps2: car.max_trip,
        vibration_pp_a95_trip_mps2: car.a95_trip,
        vibration_pp_residual_max_mps2: residual.max,
        vibration_pp_residual_a95_mps2: residual.a95,
        vibration_pp_residual_max_trip_mps2: residual.max_trip,
        vibration_pp_residual_a95_trip_mps2: residual.a95_trip,
        accel_max_mps2: accel_max,
        accel_a95_mps2: accel_a95,
        decel_max_mps2: decel_max,
        decel_a95_mps2: decel_a95,
        jerk_max_mps3: jerk_max,
        velocity_max_mps: velocity_max,
        v95_mps: v95,
        vibration_pp_count: car.count,
        vibration_pp_count_above_floor: car.count_above_floor,
        vibration_pp_few_peaks: car.count_above_floor < MIN_PP_VALUES,
        arrival_vibration_pp_mps2: arrival_pp,
        arrival_d_dyn_max_m: None,
        arrival_window_s: (arrival_end - arrival).max(0.0),
        analysis_rate_hz: fs,
        checks,
        settings: settings.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_interpolation_is_exact_on_lines() {
        // A straight line is reproduced exactly (up to rounding) by linear interpolation.
        let t = [0.0, 0.1, 0.25, 0.5];
        let x: Vec<f64> = t.iter().map(|t| 3.0 * t - 1.0).collect();
        let tq: Vec<f64> = (0..=50).map(|k| k as f64 * 0.01).collect();
        for (tk, v) in tq.iter().zip(interpolate_linear(&t, &x, &tq)) {
            assert!((v - (3.0 * tk - 1.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn central_difference_is_exact_on_quadratics_inside() {
        // (x(t+h) - x(t-h)) / 2h is exact for quadratics; the one-sided ends are exact for lines.
        let dt = 0.01;
        let x: Vec<f64> = (0..100).map(|i| (i as f64 * dt).powi(2)).collect();
        let d = derivative(&x, dt);
        for (i, di) in d.iter().enumerate().take(99).skip(1) {
            assert!((di - 2.0 * i as f64 * dt).abs() < 1e-9);
        }
    }

    #[test]
    fn coarse_or_uneven_input_is_resampled_to_the_analysis_rate() {
        // 100 Hz input is coarser than 256 Hz: the grid is 256 Hz from t[0]; 4096 Hz input is kept.
        let t: Vec<f64> = (0..101).map(|i| i as f64 / 100.0).collect();
        let z = vec![0.0; t.len()];
        let sig = RideSignal {
            t: &t,
            car_accel: &z,
            car_accel_vib: &z,
            velocity: &z,
        };
        let g = to_grid(&sig, 256.0);
        assert_eq!(g.fs, 256.0);
        assert_eq!(g.t.len(), 257);
        let t: Vec<f64> = (0..4097).map(|i| i as f64 / 4096.0).collect();
        let z = vec![0.0; t.len()];
        let sig = RideSignal {
            t: &t,
            car_accel: &z,
            car_accel_vib: &z,
            velocity: &z,
        };
        let g = to_grid(&sig, 256.0);
        assert!((g.fs - 4096.0).abs() < 1e-6);
        assert_eq!(g.t.len(), 4097);
    }

    #[test]
    fn bad_settings_and_signals_are_errors_not_panics() {
        let lim = ComfortLimits {
            vibration_pp: 0.3,
            vibration_a95: 0.2,
            acceleration: 1.5,
        };
        let ph = [PhaseSpan {
            start: 0.0,
            duration: 1.0,
        }; PHASES];
        let t = [0.0, 1.0, 0.5];
        let z = [0.0; 3];
        let sig = RideSignal {
            t: &t,
            car_accel: &z,
            car_accel_vib: &z,
            velocity: &z,
        };
        let s = ComfortSettings::default();
        assert_eq!(
            evaluate_phases(&sig, &ph, &lim, &s),
            Err(ComfortError::TimeNotIncreasing(2))
        );
        let low = ComfortSettings {
            sample_rate_hz: 100.0,
            ..ComfortSettings::default()
        };
        assert!(matches!(
            evaluate_phases(&sig, &ph, &lim, &low),
            Err(ComfortError::Setting { .. })
        ));
        let short = RideSignal {
            t: &t[..1],
            car_accel: &z[..1],
            car_accel_vib: &z[..1],
            velocity: &z[..1],
        };
        assert_eq!(
            evaluate_phases(&short, &ph, &lim, &s),
            Err(ComfortError::TooShort(1))
        );
    }
}
