//! Half-cycle peaks, peak-to-peak values and the nearest-rank percentile.
//!
//! - A **zero crossing** is a sign change between two consecutive non-zero samples (samples exactly 0
//!   belong to no half-cycle and do not end one).
//! - A **peak** is the sample of largest `|x|` between two consecutive zero crossings, i.e. of one
//!   complete half-cycle. The open segments before the first and after the last crossing are not
//!   half-cycles and give no peak.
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

/// The peaks of the complete half-cycles of `x`, in time order.
pub fn half_cycle_peaks(x: &[f64]) -> Vec<Peak> {
    let mut peaks = Vec::new();
    // Sign of the current segment (0 before the first non-zero sample), whether the segment began
    // at a zero crossing (complete), and its peak so far.
    let mut sign = 0.0f64;
    let mut complete = false;
    let mut best = Peak {
        index: 0,
        value: 0.0,
    };
    for (i, &v) in x.iter().enumerate() {
        if v == 0.0 || !v.is_finite() {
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
