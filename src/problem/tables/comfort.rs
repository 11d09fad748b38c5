//! `[comfort]`: the ride-quality analysis of every trip (docs/model.md, ride quality): the analysis
//! sample rate \[Hz\] (at least the search's 256 Hz), the Butterworth low-passes of acceleration and jerk
//! (cut-off \[Hz\] below 128 Hz, order 1 to 8 \[-\]; ISO 18738-1 uses 10 Hz and 5 Hz), the percentile of
//! A95 and V95 \[%\] and the peak-to-peak analysis's dead band \[m/s²\]. Absent keys keep the defaults.

use crate::comfort::ComfortSettings;
use crate::problem::defaults::MAX_COMFORT_LOWPASS_HZ;
use crate::problem::errors::{fmt_num, Errs};
use crate::problem::plausible::range::{hint_in, Range, FRACTION, KHZ};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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

/// `[comfort]`: the analysis rate at least the search's 256 Hz, each low-pass below that rate's
/// Nyquist frequency (the search analyses every trip at 256 Hz), orders 1 to 8, the percentile in
/// (0, 100] %; the plausible ranges are screened with the other keys.
pub(in crate::problem) fn validate_comfort(
    e: &mut Errs,
    c: Option<&RawComfort>,
) -> crate::comfort::ComfortSettings {
    use crate::comfort::{ComfortSettings, MAX_BUTTERWORTH_ORDER, MIN_SAMPLE_RATE_HZ};
    let mut s = ComfortSettings::default();
    let Some(c) = c else {
        return s;
    };
    if let Some(r) = c.sample_rate {
        if e.finite("comfort.sample_rate", r, "Hz") && r < MIN_SAMPLE_RATE_HZ {
            let rule =
                format!("must be at least {MIN_SAMPLE_RATE_HZ} Hz (the search's analysis rate)");
            e.number(
                "comfort.sample_rate",
                format!("{} Hz: {rule}", fmt_num(r)),
                r,
                "Hz",
                &rule,
            );
        }
        s.sample_rate_hz = r;
    }
    for (key, v, field) in [
        (
            "comfort.accel_lowpass",
            c.accel_lowpass,
            &mut s.accel_lowpass_hz,
        ),
        (
            "comfort.jerk_lowpass",
            c.jerk_lowpass,
            &mut s.jerk_lowpass_hz,
        ),
    ] {
        let Some(f) = v else { continue };
        if e.positive(key, f, "Hz") && f >= MAX_COMFORT_LOWPASS_HZ {
            let rule = format!(
                "must be below {MAX_COMFORT_LOWPASS_HZ} Hz, the Nyquist frequency of the search's {MIN_SAMPLE_RATE_HZ} Hz analysis{}",
                hint_in(RANGES, key, f)
            );
            e.number(key, format!("{} Hz: {rule}", fmt_num(f)), f, "Hz", &rule);
        }
        *field = f;
    }
    for (key, v, field) in [
        (
            "comfort.accel_lowpass_order",
            c.accel_lowpass_order,
            &mut s.accel_lowpass_order,
        ),
        (
            "comfort.jerk_lowpass_order",
            c.jerk_lowpass_order,
            &mut s.jerk_lowpass_order,
        ),
    ] {
        let Some(n) = v else { continue };
        if !(1..=i64::from(MAX_BUTTERWORTH_ORDER)).contains(&n) {
            let rule = format!("must be between 1 and {MAX_BUTTERWORTH_ORDER}");
            e.number(key, format!("{n}: {rule}"), n as f64, "", &rule);
            continue;
        }
        *field = n as u32;
    }
    if let Some(q) = c.percentile {
        if e.finite("comfort.percentile", q, "%") && !(q > 0.0 && q <= 100.0) {
            let rule = format!(
                "must lie in (0, 100] %{}",
                hint_in(RANGES, "comfort.percentile", q)
            );
            e.number(
                "comfort.percentile",
                format!("{} %: {rule}", fmt_num(q)),
                q,
                "%",
                &rule,
            );
        }
        s.percentile = q;
    }
    if let Some(d) = c.pp_dead_band {
        if e.finite("comfort.pp_dead_band", d, "m/s^2") && d < 0.0 {
            let rule = "must be at least 0 m/s² (0 counts every sign change)";
            e.number(
                "comfort.pp_dead_band",
                format!("{} m/s²: {rule}", fmt_num(d)),
                d,
                "m/s^2",
                rule,
            );
        }
        s.pp_dead_band_mps2 = d;
    }
    s
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "comfort.sample_rate",
        unit: "Hz",
        // At least the search's 256 Hz; above 64 kHz the resampled trips take gigabytes. ISO 18738-1
        // analyses at 256 Hz or more; 1 to 8 kHz resolves the weighting's corners with margin.
        possible: [256.0, 65536.0],
        typical: [1000.0, 8192.0],
        slips: &[KHZ],
        zero_is_none: false,
    },
    Range {
        key: "comfort.accel_lowpass",
        unit: "Hz",
        // ISO 18738-1 low-passes the acceleration at 10 Hz; the limit is half the search's 256 Hz.
        possible: [0.1, 127.9],
        typical: [5.0, 20.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "comfort.jerk_lowpass",
        unit: "Hz",
        // ISO 18738-1 derives jerk after a 5 Hz low-pass.
        possible: [0.1, 127.9],
        typical: [2.0, 10.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "comfort.percentile",
        unit: "%",
        // A95 / V95 are 95th percentiles (ISO 18738-1); below the median the figure is no peak
        // measure at all. A fraction (0.95) is the likely slip.
        possible: [50.0, 100.0],
        typical: [90.0, 99.0],
        slips: &[FRACTION],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(c: &RawComfort, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("comfort.sample_rate", c.sample_rate);
    put("comfort.accel_lowpass", c.accel_lowpass);
    put("comfort.jerk_lowpass", c.jerk_lowpass);
    put("comfort.percentile", c.percentile);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &[];
