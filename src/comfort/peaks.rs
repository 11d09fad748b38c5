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
//! - **Over a time region** (a constant-acceleration or cruise region, the whole trip) the samples of
//!   the region are analysed as a record of their own, as an analyser given that stretch of the
//!   record does: its half-cycles between crossings **and its two edge segments** (from the
//!   region's start to its first crossing, from its last crossing to the region's end, each clipped
//!   to the region) give the peaks, and adjacent peaks the p-p values ([`region_peaks`]). A region
//!   with `k ≥ 1` crossings thus has `k + 1` peaks and `k` p-p values. The edge segments matter on a
//!   quiet ride: the transient a jerk corner leaves through the `Wk` high-pass is the largest
//!   motion of a quiet cruise, and it lies at the region's edges; counting only half-cycles complete
//!   inside the region (with both partners inside) can leave a region with no p-p value at all
//!   beside a 0.04 m/s² half-cycle. The open ISO 18738 / GB/T 24474 analyser `calculateStats`
//!   (`mathUtils.ts` of a public lift-vibration tool) slices the record to the boundaries the same
//!   way and keeps the last open segment's peak.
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
    let mut peaks = segment_peaks(x.iter().copied().enumerate(), dead_band);
    // The first and the last segment are open (no crossing before or after): not half-cycles.
    if peaks.len() < 2 {
        return Vec::new();
    }
    peaks.pop();
    peaks.remove(0);
    peaks
}

/// The peak of every segment of `record` (index, value): a segment runs while the samples beyond
/// the band `dead_band` (≥ 0; negative or non-finite counts as 0) keep one sign, and ends where
/// the signal passes beyond the band on the other side; samples inside the band or not finite
/// belong to no segment. The first and the last segment are included.
fn segment_peaks(record: impl Iterator<Item = (usize, f64)>, dead_band: f64) -> Vec<Peak> {
    let d = if dead_band.is_finite() {
        dead_band.max(0.0)
    } else {
        0.0
    };
    let mut peaks: Vec<Peak> = Vec::new();
    for (i, v) in record {
        if !v.is_finite() || v.abs() <= d {
            continue;
        }
        match peaks.last_mut() {
            Some(p) if p.value.signum() == v.signum() => {
                if v.abs() > p.value.abs() {
                    *p = Peak { index: i, value: v };
                }
            }
            _ => peaks.push(Peak { index: i, value: v }),
        }
    }
    peaks
}

/// The peaks of the half-cycles of `x` over `[t0, t1]` \[s\], analysed as a record of its own: the
/// half-cycles between the region's crossings (dead band `dead_band` as in
/// [`half_cycle_peaks_with_dead_band`]) **and** the two edge segments, from the region's start to
/// its first crossing and from its last crossing to the region's end, each clipped to the region.
/// The record is the samples inside the region with the signal at `t0` and at `t1` added, linearly
/// interpolated between the samples either side when no sample falls on them, so that an edge
/// segment's value does not depend on where the sampling grid starts (the search analyses at the
/// simulator's rate, the report at 2048 Hz). Indices are those of `x` (a boundary value carries the
/// index of the region's first or last sample). `t` must be ascending.
pub fn region_peaks(x: &[f64], t: &[f64], t0: f64, t1: f64, dead_band: f64) -> Vec<Peak> {
    let n = x.len().min(t.len());
    let (t, x) = (&t[..n], &x[..n]);
    let i0 = t.partition_point(|&ti| ti < t0);
    let i1 = t.partition_point(|&ti| ti <= t1);
    if i0 >= i1 {
        return Vec::new();
    }
    let lerp = |i: usize, tq: f64| {
        let w = (tq - t[i - 1]) / (t[i] - t[i - 1]);
        x[i - 1] + w * (x[i] - x[i - 1])
    };
    let first = if i0 > 0 && t[i0] > t0 {
        lerp(i0, t0)
    } else {
        x[i0]
    };
    let last = if i1 < n && t[i1 - 1] < t1 {
        lerp(i1, t1)
    } else {
        x[i1 - 1]
    };
    let record = std::iter::once((i0, first))
        .chain((i0..i1).map(|i| (i, x[i])))
        .chain(std::iter::once((i1 - 1, last)));
    segment_peaks(record, dead_band)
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
        // The region [0.45, 1.25] with t = index/10 is the record x[5..=12] = [0.4, -0.5, -2.0,
        // -1.0, 0.2, 0.5, 0.1, -3.0]: edge segment +0.4 (clipped: the +1.0 before it lies outside),
        // half-cycles -2.0 and +0.5, edge segment -3.0 -> p-p [2.4, 2.5, 3.5].
        let t: Vec<f64> = (0..x.len()).map(|i| i as f64 / 10.0).collect();
        let r = region_peaks(&x, &t, 0.45, 1.25, 0.0);
        assert_eq!(
            r.iter().map(|p| (p.index, p.value)).collect::<Vec<_>>(),
            vec![(5, 0.4), (7, -2.0), (10, 0.5), (12, -3.0)]
        );
        assert_eq!(peak_to_peak(&r), vec![2.4, 2.5, 3.5]);
        // A region inside one half-cycle has one peak and no p-p value; an empty region none.
        assert_eq!(region_peaks(&x, &t, 0.75, 0.85, 0.0).len(), 1);
        assert!(region_peaks(&x, &t, 5.0, 6.0, 0.0).is_empty());
    }

    #[test]
    fn a_region_starting_inside_a_half_cycle_counts_its_clipped_edges() {
        // x = A sin(2π t) at 512 Hz, region [0.375, 2.125] s. Closed form: the sine crosses zero
        // at 0.5, 1.0, 1.5 and 2.0 s (4 crossings, 5 peaks). The record starts on a falling
        // positive half-cycle at A sin(3π/4) = A/√2 and ends on a rising one at A sin(4.25π) =
        // A/√2: edge peaks A/√2 on the region's first and last samples, interior peaks −A, +A, −A
        // at 0.75, 1.25, 1.75 s.
        let (a, fs) = (0.05, 512.0);
        let t: Vec<f64> = (0..(3.0 * fs) as usize).map(|i| i as f64 / fs).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| a * (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let r = region_peaks(&x, &t, 0.375, 2.125, 0.0);
        let edge = a * std::f64::consts::FRAC_1_SQRT_2;
        let want = [edge, -a, a, -a, edge];
        assert_eq!(r.len(), want.len(), "{r:?}");
        for (p, w) in r.iter().zip(want) {
            // Samples fall on t = 0.375, 0.75, ... exactly (multiples of 1/512 s), so each peak is
            // the closed form to the rounding of sin.
            assert!((p.value - w).abs() <= 1e-12, "{p:?} against {w}");
        }
        assert_eq!(r[0].index, 192);
        assert_eq!(r[4].index, 1088);
        let pp = peak_to_peak(&r);
        let want_pp = [edge + a, 2.0 * a, 2.0 * a, a + edge];
        for (v, w) in pp.iter().zip(want_pp) {
            assert!((v - w).abs() <= 2e-12, "{v} against {w}");
        }
        // Only complete half-cycles with both partners inside (the whole signal's peaks) would
        // give 2A twice; the edges add A(1 + 1/√2) at both ends, never more than the largest
        // complete pair here.
        assert!(pp.iter().all(|&v| v <= 2.0 * a + 1e-12));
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
    fn a_region_edge_between_samples_takes_the_interpolated_signal() {
        // x = A sin(2π t) at 512 Hz, region [0.37, 2.13] s: neither end falls on a sample. The record
        // starts on a falling positive half-cycle, so its first peak is the signal at 0.37 s, linearly
        // interpolated: A sin(0.74π) within the interpolation error A (2π)² Δt² / 8 = 9.4e-7 (Δt =
        // 1/512 s); asserted at 3e-6. The same at the other end (rising, A sin(4.26π)).
        let (a, fs) = (0.05, 512.0);
        let t: Vec<f64> = (0..(3.0 * fs) as usize).map(|i| i as f64 / fs).collect();
        let w = 2.0 * std::f64::consts::PI;
        let x: Vec<f64> = t.iter().map(|&t| a * (w * t).sin()).collect();
        let r = region_peaks(&x, &t, 0.37, 2.13, 0.0);
        assert_eq!(r.len(), 5, "{r:?}");
        assert!(
            (r[0].value - a * (w * 0.37).sin()).abs() <= 3e-6,
            "{:?}",
            r[0]
        );
        assert!(
            (r[4].value - a * (w * 2.13).sin()).abs() <= 3e-6,
            "{:?}",
            r[4]
        );
        // The boundary values carry the indices of the region's first and last samples.
        assert_eq!((r[0].index, r[4].index), (190, 1090));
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
