//! Ranking of candidate designs (the best of each combination).
//!
//! Order: feasible candidates first, by objective; objectives within [`RANK_TIE_REL_TOL`] of a
//! tie group's best count as equal, and inside a group the fewer ropes, then the lighter frame,
//! win (fewer ropes is the cheaper installation; see the README's `solve` section). Infeasible candidates
//! follow, by summed violation, then objective. Groups are formed greedily along the objective
//! order (each group starts at its best member), which keeps the order total and deterministic.

use super::axes::FRAME;
use super::{Combination, SearchResult};

/// Relative objective difference below which two feasible candidates tie [-]: the local stage
/// converges to ~1e-4 of each axis' range, so smaller objective differences are within the
/// search's own resolution and the simpler design (fewer ropes, lighter frame) should win.
pub const RANK_TIE_REL_TOL: f64 = 1e-3;

/// What the ranking looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankKey {
    /// Every constraint met.
    pub feasible: bool,
    /// Objective (smaller is better).
    pub objective: f64,
    /// Summed violation `Σ max(0, g)` [-].
    pub violation: f64,
    /// Number of hoist ropes [-].
    pub rope_count: u32,
    /// Car-frame mass \[kg\].
    pub frame_mass: f64,
}

impl RankKey {
    /// Key of a search result (its frame mass is the entry [`FRAME`] of `x`).
    pub fn from_result(rope_count: u32, r: &SearchResult) -> RankKey {
        RankKey {
            feasible: r.feasible,
            objective: r.outcome.objective,
            violation: r.violation,
            rope_count,
            frame_mass: r.x.get(FRAME).copied().unwrap_or(f64::NAN),
        }
    }
}

/// Indices of `keys`, best first (module docs); `rel_tol` is the tie tolerance (use
/// [`RANK_TIE_REL_TOL`]).
pub fn rank(keys: &[RankKey], rel_tol: f64) -> Vec<usize> {
    let mut feasible: Vec<usize> = (0..keys.len())
        .filter(|&i| keys[i].feasible && keys[i].objective.is_finite())
        .collect();
    let mut infeasible: Vec<usize> = (0..keys.len())
        .filter(|&i| !(keys[i].feasible && keys[i].objective.is_finite()))
        .collect();
    feasible.sort_by(|&a, &b| {
        keys[a]
            .objective
            .total_cmp(&keys[b].objective)
            .then(a.cmp(&b))
    });
    let mut order = Vec::with_capacity(keys.len());
    let mut start = 0;
    while start < feasible.len() {
        let lead = keys[feasible[start]].objective;
        let width = rel_tol * lead.abs();
        let mut end = start + 1;
        while end < feasible.len() && keys[feasible[end]].objective - lead <= width {
            end += 1;
        }
        let mut group = feasible[start..end].to_vec();
        group.sort_by(|&a, &b| {
            keys[a]
                .rope_count
                .cmp(&keys[b].rope_count)
                .then(keys[a].frame_mass.total_cmp(&keys[b].frame_mass))
                .then(keys[a].objective.total_cmp(&keys[b].objective))
                .then(a.cmp(&b))
        });
        order.extend(group);
        start = end;
    }
    // A candidate without a finite objective is treated as infinitely violating.
    let viol = |k: &RankKey| {
        if k.objective.is_finite() && !k.violation.is_nan() {
            k.violation
        } else {
            f64::INFINITY
        }
    };
    let obj = |k: &RankKey| {
        if k.objective.is_nan() {
            f64::INFINITY
        } else {
            k.objective
        }
    };
    infeasible.sort_by(|&a, &b| {
        viol(&keys[a])
            .total_cmp(&viol(&keys[b]))
            .then(obj(&keys[a]).total_cmp(&obj(&keys[b])))
            .then(a.cmp(&b))
    });
    order.extend(infeasible);
    order
}

/// Rank the searched combinations (those with `Some` result): indices into `combos`, best first.
pub fn rank_results(
    combos: &[Combination],
    results: &[Option<SearchResult>],
    rel_tol: f64,
) -> Vec<usize> {
    let (idx, keys): (Vec<usize>, Vec<RankKey>) = combos
        .iter()
        .zip(results)
        .enumerate()
        .filter_map(|(i, (c, r))| {
            r.as_ref()
                .map(|r| (i, RankKey::from_result(c.rope_count, r)))
        })
        .unzip();
    rank(&keys, rel_tol).into_iter().map(|k| idx[k]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(feasible: bool, objective: f64, violation: f64, ropes: u32, mass: f64) -> RankKey {
        RankKey {
            feasible,
            objective,
            violation,
            rope_count: ropes,
            frame_mass: mass,
        }
    }

    #[test]
    fn feasible_first_then_objective() {
        let keys = [
            key(false, 0.1, 0.2, 4, 1000.0),
            key(true, 0.5, 0.0, 6, 1500.0),
            key(true, 0.3, 0.0, 8, 1500.0),
            key(false, 0.2, 0.1, 4, 1000.0),
            key(true, f64::NAN, 0.0, 4, 1000.0),
        ];
        assert_eq!(rank(&keys, RANK_TIE_REL_TOL), vec![2, 1, 3, 0, 4]);
    }

    #[test]
    fn near_ties_go_to_fewer_ropes_then_lighter_frame() {
        // 0.3000, 0.30002 and 0.30025 are within 1e-3 relative of 0.3 (width 3e-4); 0.301 is not.
        let keys = [
            key(true, 0.30025, 0.0, 6, 1200.0),
            key(true, 0.3, 0.0, 8, 1000.0),
            key(true, 0.30002, 0.0, 6, 1100.0),
            key(true, 0.301, 0.0, 4, 900.0),
        ];
        assert_eq!(rank(&keys, RANK_TIE_REL_TOL), vec![2, 0, 1, 3]);
        // With zero tolerance only the objective counts.
        assert_eq!(rank(&keys, 0.0), vec![1, 2, 0, 3]);
    }
}
