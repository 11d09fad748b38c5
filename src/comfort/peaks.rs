//! Half-cycle peaks, peak-to-peak values and the nearest-rank percentile.
//!
//! - A **zero crossing** with a dead band `d ≥ 0` (hysteresis around zero): the signal, last beyond
//!   `+d` (`x > d`), is next beyond `−d` (`x < −d`), or the other way round. Samples with `|x| ≤ d`
//!   belong to no half-cycle and do not end one, so noise that wanders about zero without leaving the
//!   band splits no half-cycle. With `d = 0` this is a sign change between two consecutive non-zero
//!   samples (samples exactly 0 belong to no half-cycle).
//! - A **peak** is the sample of largest `|x|` between two consecutive zero crossings, i.e. of one
//!   complete half-cycle; every peak has `|x| > d`, every p-p value exceeds `2 d`. The open segments
//!   before the first and after the last crossing are not half-cycles and give no peak.
//!
//! ISO 18738-1 takes the peaks of the half-cycles between zero crossings of the weighted signal and
//! the p-p values of adjacent peaks; a measuring instrument's noise floor sets in practice how small a
//! crossing counts. A simulated signal has no such floor: on a quiet ride the weighted signal wanders
//! about zero by µm/s² between the ride's real oscillations, and every such wobble would be a
//! half-cycle. The dead band is the same rule as the crest/trough threshold of zero-crossing wave
//! analysis (a crest or trough counts only when the record exceeds the threshold between two
//! crossings), applied symmetrically about zero.
//! - A **peak-to-peak value** is `|p_i| + |p_{i+1}|` for two adjacent peaks (always of opposite sign):
//!   `k` peaks give `k − 1` overlapping values.
//! - Over a time region, only peaks whose sample time lies in the region count, and pairs are formed
//!   only between peaks that are adjacent in the whole signal and both in that region.
//! - **Percentile** (A95 and friends): nearest rank. With the `n` values sorted ascending, the `p`-th
//!   percentile is the value of rank `⌈p n / 100⌉` (1-based, at least 1): the smallest value that at
//!   least `p` % of the values do not exceed.

/// One half-cycle peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Sample index of the peak.
    pub index: usize,
    /// Signed peak value (unit of the signal, m/s² for vibration).
    pub value: f64,
}

/// The peaks of the complete half-cycles of `x` with no dead band (every sign change between
/// non-zero samples is a crossing), in time order.
pub fn half_cycle_peaks(x: &[f64]) -> Vec<Peak> {
    half_cycle_peaks_with_dead_band(x, 0.0)
}

/// The peaks of the complete half-cycles of `x`, in time order, a crossing being a passage from
/// beyond `+dead_band` to beyond `−dead_band` or back (`dead_band` in the unit of the signal, m/s²
/// for vibration, ≥ 0; a negative or non-finite value counts as 0).
pub fn half_cycle_peaks_with_dead_band(x: &[f64], dead_band: f64) -> Vec<Peak> {
    let d = if dead_band.is_finite() {
        dead_band.max(0.0)
    } else {
        0.0
    };
    let mut peaks = Vec::new();
    // Side of the current segment (0 before the first sample beyond the band), whether the segment
    // began at a crossing (complete), and its peak so far.
    let mut sign = 0.0f64;
    let mut complete = false;
    let mut best = Peak {
        index: 0,
        value: 0.0,
    };
    for (i, &v) in x.iter().enumerate() {
        if !v.is_finite() || v.abs() <= d {
            continue;
        }
        let s = v.signum();
        if s != sign {
            if sign != 0.0 && complete {
                peaks.push(best);
            }
            complete = sign != 0.0;
            sign = s;
            best = Peak { index: i, value: v };
        } else if v.abs() > best.value.abs() {
            best = Peak { index: i, value: v };
        }
    }
    peaks
}

/// Peak-to-peak values `|p_i| + |p_{i+1}|` of adjacent peaks whose sample times `t[index]` both lie in
/// `[t0, t1]`. `t` is the time of every sample of the signal the peaks come from \[s\].
pub fn peak_to_peak_in(peaks: &[Peak], t: &[f64], t0: f64, t1: f64) -> Vec<f64> {
    let inside = |p: &Peak| t.get(p.index).is_some_and(|&tp| tp >= t0 && tp <= t1);
    peaks
        .windows(2)
        .filter(|w| inside(&w[0]) && inside(&w[1]))
        .map(|w| w[0].value.abs() + w[1].value.abs())
        .collect()
}

/// Peak-to-peak values of all adjacent peaks.
pub fn peak_to_peak(peaks: &[Peak]) -> Vec<f64> {
    peaks
        .windows(2)
        .map(|w| w[0].value.abs() + w[1].value.abs())
        .collect()
}

/// Nearest-rank `p`-th percentile (`p` in `(0, 100]`) of `values`; `None` when empty.
pub fn percentile_nearest_rank(values: &[f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    // p * n / 100 is exact for integer p and any realistic n, so the ceiling does not jump a rank.
    let rank = ((p * n as f64) / 100.0).ceil() as usize;
    Some(v[rank.clamp(1, n) - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_peaks_give_the_exact_pp_list() {
        // Open start (-0.1), half-cycles with peaks +1, -2, +0.5, -3, open end (+0.2); zeros inside a
        // half-cycle do not split it. p-p = [1+2, 2+0.5, 0.5+3] = [3, 2.5, 3.5].
        let x = [
            -0.1, -0.05, 0.3, 1.0, 0.0, 0.4, -0.5, -2.0, -1.0, 0.2, 0.5, 0.1, -3.0, -0.1, 0.2,
        ];
        let p = half_cycle_peaks(&x);
        let vals: Vec<f64> = p.iter().map(|p| p.value).collect();
        assert_eq!(vals, vec![1.0, -2.0, 0.5, -3.0]);
        assert_eq!(
            p.iter().map(|p| p.index).collect::<Vec<_>>(),
            vec![3, 7, 10, 12]
        );
        assert_eq!(peak_to_peak(&p), vec![3.0, 2.5, 3.5]);
        // Region [0.65, 1.2] with t = index/10 holds peaks at 0.7, 1.0 and 1.2 -> pairs (2, 0.5), (0.5, 3).
        let t: Vec<f64> = (0..x.len()).map(|i| i as f64 / 10.0).collect();
        assert_eq!(peak_to_peak_in(&p, &t, 0.65, 1.2), vec![2.5, 3.5]);
    }

    #[test]
    fn a_sine_with_noise_inside_the_dead_band_gives_the_sine_alone() {
        // x = A sin(2π t) + ε (−1)^i cos²(2π t) at 256 Hz over 10 s, A = 2 mm/s², ε = 0.4 mm/s²: the
        // noise flips sign at every sample and is largest at the sine's zero crossings, where it
        // splits the signal into one-sample half-cycles; it vanishes at the sine's peaks, and
        // A|sin| + ε cos² < A elsewhere (its derivative in |sin| is A − 2ε|sin| > 0), so every
        // half-cycle's peak is the sine's ±A. Closed form with a 0.5 mm/s² dead band: 20 half-cycles,
        // the first and last open, 18 peaks, 17 p-p values all 2A (to rounding of sin at the peaks).
        let (a, eps, d, fs, cycles) = (2.0e-3, 0.4e-3, 0.5e-3, 256.0, 10usize);
        let x: Vec<f64> = (0..(fs as usize) * cycles)
            .map(|i| {
                let w = 2.0 * std::f64::consts::PI * i as f64 / fs;
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                a * w.sin() + eps * sign * w.cos().powi(2)
            })
            .collect();
        let pk = half_cycle_peaks_with_dead_band(&x, d);
        assert_eq!(pk.len(), 2 * cycles - 2);
        for (k, p) in pk.iter().enumerate() {
            // The k-th complete half-cycle is the (k+1)-th of the sine: its peak at t = (k+1)/2 + 1/4 s.
            assert_eq!(p.index, (k + 1) * 128 + 64, "peak {k}");
            assert!(
                (p.value.abs() - a).abs() <= 1e-12 * a,
                "peak {k}: {}",
                p.value
            );
        }
        let pp = peak_to_peak(&pk);
        assert_eq!(pp.len(), 2 * cycles - 3);
        assert!(
            pp.iter().all(|&v| (v - 2.0 * a).abs() <= 2e-12 * a),
            "{pp:?}"
        );
        let a95 = percentile_nearest_rank(&pp, 95.0).unwrap();
        assert!((a95 - 2.0 * a).abs() <= 2e-12 * a, "{a95}");
        // Without the dead band every flip of the noise about zero is a crossing: many more
        // half-cycles, and p-p values of the noise's size (2ε at most) beside the sine's 2A.
        let raw = half_cycle_peaks(&x);
        assert!(
            raw.len() > 4 * pk.len(),
            "{} peaks without the band",
            raw.len()
        );
        let raw_pp = peak_to_peak(&raw);
        assert!(raw_pp.iter().any(|&v| v < 2.0 * eps + 1e-15));
        // A band of 0 is the band-less definition.
        assert_eq!(half_cycle_peaks_with_dead_band(&x, 0.0), raw);
    }

    #[test]
    fn no_crossing_no_peak() {
        assert!(half_cycle_peaks(&[1.0, 2.0, 0.5]).is_empty());
        assert!(half_cycle_peaks(&[]).is_empty());
        // One crossing: two open segments, still no complete half-cycle.
        assert!(half_cycle_peaks(&[1.0, -1.0]).is_empty());
    }

    #[test]
    fn nearest_rank_percentile_on_known_sets() {
        // 1..=100: the 95th percentile by nearest rank is rank 95, the value 95.
        let v: Vec<f64> = (1..=100).rev().map(|i| i as f64).collect();
        assert_eq!(percentile_nearest_rank(&v, 95.0), Some(95.0));
        // 1..=20: rank ceil(19) = 19. 1..=10: rank ceil(9.5) = 10 (the maximum).
        let v: Vec<f64> = (1..=20).map(|i| i as f64).collect();
        assert_eq!(percentile_nearest_rank(&v, 95.0), Some(19.0));
        let v: Vec<f64> = (1..=10).map(|i| i as f64).collect();
        assert_eq!(percentile_nearest_rank(&v, 95.0), Some(10.0));
        assert_eq!(percentile_nearest_rank(&v, 100.0), Some(10.0));
        assert_eq!(percentile_nearest_rank(&[], 95.0), None);
    }
}
