//! Analog second-order sections, their bilinear transform and forward-in-time biquad cascades.
//!
//! An analog section is `H(s) = (b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)` (first-order sections have
//! `a2 = b2 = 0`). The bilinear transform `s = K (1 − z⁻¹) / (1 + z⁻¹)` with `K = 2 f_s` (no pre-warping)
//! maps it to a digital biquad whose response at frequency `f` equals the analog response at the warped
//! frequency `f_a = (f_s / π) tan(π f / f_s)` exactly; that identity is what the tests check, and it
//! bounds the deviation from the analog response at `f` (below 1 % up to 80 Hz at 2048 Hz).
//!
//! Biquads run in transposed direct form II, forward in time. Start-up: every section starts in the
//! steady state of a signal that has been at rest at its first value forever (state such that a
//! constant input `x[0]` gives the constant output `G x[0]`, `G` the section's DC gain). For a signal that
//! starts at 0 this is the zero state; a high-pass section (DC gain 0) then starts with zero output.

use nalgebra::Complex;
use std::f64::consts::PI;

/// An analog section `(b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)`, `s` in rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalogSection {
    /// Numerator coefficients `[b2, b1, b0]` (of s², s, 1).
    pub b: [f64; 3],
    /// Denominator coefficients `[a2, a1, a0]` (of s², s, 1).
    pub a: [f64; 3],
}

impl AnalogSection {
    /// Complex response `H(j 2π f)` at frequency `f_hz` \[Hz\].
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let w = 2.0 * PI * f_hz;
        let num = Complex::new(self.b[2] - self.b[0] * w * w, self.b[1] * w);
        let den = Complex::new(self.a[2] - self.a[0] * w * w, self.a[1] * w);
        num / den
    }

    /// Bilinear transform at sample rate `fs_hz` \[Hz\] with `K = 2 f_s` (no pre-warping).
    pub fn bilinear(&self, fs_hz: f64) -> Biquad {
        let k = 2.0 * fs_hz;
        let k2 = k * k;
        let [b2, b1, b0] = self.b;
        let [a2, a1, a0] = self.a;
        let d0 = a2 * k2 + a1 * k + a0;
        let d1 = 2.0 * (a0 - a2 * k2);
        let d2 = a2 * k2 - a1 * k + a0;
        let n0 = b2 * k2 + b1 * k + b0;
        let n1 = 2.0 * (b0 - b2 * k2);
        let n2 = b2 * k2 - b1 * k + b0;
        Biquad {
            b: [n0 / d0, n1 / d0, n2 / d0],
            a: [d1 / d0, d2 / d0],
        }
    }
}

/// The frequency \[Hz\] whose analog response a bilinear (`K = 2 f_s`) digital filter shows at `f_hz`:
/// `f_a = (f_s / π) tan(π f / f_s)`.
pub fn warped_frequency(f_hz: f64, fs_hz: f64) -> f64 {
    fs_hz / PI * (PI * f_hz / fs_hz).tan()
}

/// A digital biquad `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator `[b0, b1, b2]`.
    pub b: [f64; 3],
    /// Denominator `[a1, a2]` (a0 = 1).
    pub a: [f64; 2],
}

impl Biquad {
    /// Complex response at frequency `f_hz` \[Hz\] for sample rate `fs_hz` \[Hz\].
    pub fn response(&self, f_hz: f64, fs_hz: f64) -> Complex<f64> {
        let om = 2.0 * PI * f_hz / fs_hz;
        let z1 = Complex::new(om.cos(), -om.sin());
        let z2 = z1 * z1;
        let num = Complex::new(self.b[0], 0.0) + z1 * self.b[1] + z2 * self.b[2];
        let den = Complex::new(1.0, 0.0) + z1 * self.a[0] + z2 * self.a[1];
        num / den
    }

    /// DC gain `H(z = 1)` [-].
    pub fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }
}

/// A cascade of biquads at one sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Cascade {
    /// Sections, applied in order.
    pub sections: Vec<Biquad>,
    /// Sample rate \[Hz\].
    pub fs_hz: f64,
}

impl Cascade {
    /// Digital cascade of analog sections by the bilinear transform at `fs_hz` \[Hz\].
    pub fn from_analog(sections: &[AnalogSection], fs_hz: f64) -> Cascade {
        Cascade {
            sections: sections.iter().map(|s| s.bilinear(fs_hz)).collect(),
            fs_hz,
        }
    }

    /// Complex response at `f_hz` \[Hz\].
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        self.sections.iter().fold(Complex::new(1.0, 0.0), |h, s| {
            h * s.response(f_hz, self.fs_hz)
        })
    }

    /// Filter `x` forward in time; each section starts at rest at its first input value (see the module
    /// doc). An empty input gives an empty output.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            let Some(&x0) = y.first() else {
                return y;
            };
            let [b0, b1, b2] = s.b;
            let [a1, a2] = s.a;
            // Steady state for constant input x0 and output g x0.
            let y0 = s.dc_gain() * x0;
            let mut s2 = b2 * x0 - a2 * y0;
            let mut s1 = y0 - b0 * x0;
            for v in y.iter_mut() {
                let xi = *v;
                let yi = b0 * xi + s1;
                s1 = b1 * xi - a1 * yi + s2;
                s2 = b2 * xi - a2 * yi;
                *v = yi;
            }
        }
        y
    }
}

/// Analog Butterworth low-pass of order `order` (1 to 8) and cut-off `fc_hz` \[Hz\] (−3 dB), as
/// second-order sections (plus one first-order section for an odd order). Poles
/// `s_k = ω_c exp(jπ(2k + N − 1)/(2N))`.
pub fn butterworth_lowpass(fc_hz: f64, order: u32) -> Vec<AnalogSection> {
    let wc = 2.0 * PI * fc_hz;
    let n = order as f64;
    let mut out = Vec::new();
    for k in 1..=(order / 2) {
        let re = (PI * (2.0 * k as f64 + n - 1.0) / (2.0 * n)).cos();
        out.push(AnalogSection {
            b: [0.0, 0.0, wc * wc],
            a: [1.0, -2.0 * re * wc, wc * wc],
        });
    }
    if order % 2 == 1 {
        out.push(AnalogSection {
            b: [0.0, 0.0, wc],
            a: [0.0, 1.0, wc],
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounding-level agreement between two evaluations of the same rational function.
    const EXACT_TOL: f64 = 1e-9;

    #[test]
    fn butterworth_is_minus_3db_at_cutoff_and_maximally_flat() {
        // |H(j w)|^2 = 1 / (1 + (f/fc)^(2N)) for a Butterworth filter of order N.
        for order in 1..=8 {
            let secs = butterworth_lowpass(10.0, order);
            for &f in &[0.0, 3.0, 10.0, 25.0] {
                let h = secs.iter().fold(1.0, |h, s| h * s.response(f).norm());
                let want = 1.0 / (1.0 + (f / 10.0f64).powi(2 * order as i32)).sqrt();
                assert!(
                    (h - want).abs() < EXACT_TOL,
                    "order {order}, f {f}: {h} vs {want}"
                );
            }
        }
    }

    #[test]
    fn digital_response_equals_analog_at_warped_frequency() {
        // Bilinear identity: H_d(e^{j 2 pi f / fs}) = H_a(j 2 pi f_a), f_a = fs/pi tan(pi f / fs).
        let secs = butterworth_lowpass(10.0, 4);
        let fs = 256.0;
        let c = Cascade::from_analog(&secs, fs);
        for &f in &[0.5, 5.0, 10.0, 40.0, 100.0] {
            let hd = c.response(f);
            let ha = secs.iter().fold(Complex::new(1.0, 0.0), |h, s| {
                h * s.response(warped_frequency(f, fs))
            });
            assert!((hd - ha).norm() < EXACT_TOL * ha.norm().max(1e-12));
        }
    }

    #[test]
    fn filter_starts_at_rest_and_passes_dc() {
        // A constant signal is already "at rest": the low-pass output equals it from the first sample.
        let c = Cascade::from_analog(&butterworth_lowpass(10.0, 2), 1000.0);
        let y = c.filter(&[1.5; 200]);
        assert!(y.iter().all(|v| (v - 1.5).abs() < 1e-12));
        assert!(c.filter(&[]).is_empty());
    }

    #[test]
    fn filter_matches_frequency_response_for_a_sine() {
        // Steady-state output amplitude of a sine = |H_d(f)| times the input amplitude.
        let fs = 1000.0;
        let c = Cascade::from_analog(&butterworth_lowpass(10.0, 2), fs);
        let f = 15.0;
        let x: Vec<f64> = (0..4000)
            .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
            .collect();
        let y = c.filter(&x);
        let amp = y[2000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let want = c.response(f).norm();
        // Sampled peak misses the true peak by at most 1 - cos(pi f / fs) = 1.1e-3 relative.
        assert!((amp - want).abs() / want < 2e-3, "{amp} vs {want}");
    }
}
