//! ISO 2631-1:1997 frequency weighting `Wk` (vertical whole-body vibration), Annex A.
//!
//! `Wk(s) = H_h(s) H_l(s) H_t(s) H_s(s)` with `ω_i = 2π f_i`:
//!
//! ```text
//! band-limiting high-pass  H_h = s² / (s² + ω1 s / Q1 + ω1²)                      f1 = 0.4 Hz, Q1 = 1/√2
//! band-limiting low-pass   H_l = ω2² / (s² + ω2 s / Q2 + ω2²)                     f2 = 100 Hz, Q2 = 1/√2
//! a-v transition           H_t = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²)            f3 = f4 = 12.5 Hz, Q4 = 0.63
//! upward step              H_s = (ω5/ω6)² (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²)
//!                                                                                 f5 = 2.37 Hz, Q5 = 0.91,
//!                                                                                 f6 = 3.35 Hz, Q6 = 0.91
//! ```
//!
//! The step factor `(f5/f6)²` makes `H_s` rise from 0.5 at low frequency to 1 at high frequency. The
//! band limits are two-pole Butterworth sections (Q = 1/√2). The analog magnitude reproduces the
//! tabulated ISO 2631-1 weights (0.482 at 1 Hz, 0.531 at 2 Hz, 1.039 at 5 Hz, 1.036 at 8 Hz, 0.768 at
//! 16 Hz) within 0.1 %. The digital filter is the bilinear transform of these four sections at the
//! analysis sample rate (see [`super::filters`]).

use super::filters::{AnalogSection, Cascade};
use serde::Serialize;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Parameters of the `Wk` weighting (frequencies \[Hz\], quality factors [-]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WkParameters {
    /// Band-limiting high-pass corner `f1` \[Hz\].
    pub f1_hz: f64,
    /// Band-limiting low-pass corner `f2` \[Hz\].
    pub f2_hz: f64,
    /// Quality factor of both band-limiting sections `Q1 = Q2` [-].
    pub q_band: f64,
    /// a-v transition zero `f3` \[Hz\].
    pub f3_hz: f64,
    /// a-v transition pole `f4` \[Hz\].
    pub f4_hz: f64,
    /// a-v transition quality factor `Q4` [-].
    pub q4: f64,
    /// Upward-step zero `f5` \[Hz\].
    pub f5_hz: f64,
    /// Upward-step zero quality factor `Q5` [-].
    pub q5: f64,
    /// Upward-step pole `f6` \[Hz\].
    pub f6_hz: f64,
    /// Upward-step pole quality factor `Q6` [-].
    pub q6: f64,
}

impl Default for WkParameters {
    /// ISO 2631-1:1997 Table A.2 values for `Wk`.
    fn default() -> Self {
        WkParameters {
            f1_hz: 0.4,
            f2_hz: 100.0,
            q_band: FRAC_1_SQRT_2,
            f3_hz: 12.5,
            f4_hz: 12.5,
            q4: 0.63,
            f5_hz: 2.37,
            q5: 0.91,
            f6_hz: 3.35,
            q6: 0.91,
        }
    }
}

impl WkParameters {
    /// The four analog sections `[H_h, H_l, H_t, H_s]`.
    pub fn sections(&self) -> [AnalogSection; 4] {
        let w = |f: f64| 2.0 * PI * f;
        let (w1, w2, w3, w4, w5, w6) = (
            w(self.f1_hz),
            w(self.f2_hz),
            w(self.f3_hz),
            w(self.f4_hz),
            w(self.f5_hz),
            w(self.f6_hz),
        );
        let step_gain = (w5 / w6).powi(2);
        [
            AnalogSection {
                b: [1.0, 0.0, 0.0],
                a: [1.0, w1 / self.q_band, w1 * w1],
            },
            AnalogSection {
                b: [0.0, 0.0, w2 * w2],
                a: [1.0, w2 / self.q_band, w2 * w2],
            },
            AnalogSection {
                b: [0.0, 1.0 / w3, 1.0],
                a: [1.0 / (w4 * w4), 1.0 / (self.q4 * w4), 1.0],
            },
            AnalogSection {
                b: [step_gain / (w5 * w5), step_gain / (self.q5 * w5), step_gain],
                a: [1.0 / (w6 * w6), 1.0 / (self.q6 * w6), 1.0],
            },
        ]
    }

    /// `|Wk(j 2π f)|` of the analog weighting at `f_hz` \[Hz\].
    pub fn magnitude_analog(&self, f_hz: f64) -> f64 {
        self.sections()
            .iter()
            .map(|s| s.response(f_hz).norm())
            .product()
    }

    /// The digital weighting filter at sample rate `fs_hz` \[Hz\] (bilinear transform, `K = 2 f_s`).
    pub fn digital(&self, fs_hz: f64) -> Cascade {
        Cascade::from_analog(&self.sections(), fs_hz)
    }
}

/// `|Wk(j 2π f)|` of the analog ISO 2631-1 `Wk` transfer function at `f_hz` \[Hz\] (default parameters).
pub fn wk_magnitude_analog(f_hz: f64) -> f64 {
    WkParameters::default().magnitude_analog(f_hz)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative tolerance against the tabulated ISO 2631-1 weights (printed to 3 significant digits) [-].
    const TABLE_REL_TOL: f64 = 0.01;

    #[test]
    fn analog_matches_iso_2631_table() {
        // ISO 2631-1:1997 Table 3 (Wk, as factor): 0.482 @1, 0.531 @2, 1.039 @5, 1.036 @8, 0.768 @16 Hz.
        for (f, w) in [
            (1.0, 0.482),
            (2.0, 0.531),
            (5.0, 1.039),
            (8.0, 1.036),
            (16.0, 0.768),
        ] {
            let got = wk_magnitude_analog(f);
            assert!(
                (got - w).abs() / w < TABLE_REL_TOL,
                "Wk({f}) = {got}, table {w}"
            );
        }
    }

    #[test]
    fn upward_step_rises_from_half_to_one() {
        // H_s has DC gain (f5/f6)^2 = 0.5005 and high-frequency gain 1 (the step factor's purpose).
        let s = WkParameters::default().sections()[3];
        let lo = s.response(1e-4).norm();
        let hi = s.response(1e4).norm();
        assert!((lo - (2.37f64 / 3.35).powi(2)).abs() < 1e-9);
        assert!((hi - 1.0).abs() < 1e-6);
    }
}
