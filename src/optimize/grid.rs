//! Full grid of one sub-problem (`solver.method = "grid"`): `points_per_axis` equally spaced
//! values on every free axis including both bounds (the midpoint for one point), all
//! combinations, evaluated in parallel and ranked like [`crate::optimize::search`].

use super::tracker::{Scale, Tracker};
use super::{finish, Bounds, Evaluator, OptimizeError, SearchResult, Space, StageStatus};

/// Largest grid evaluated [-]: beyond this a grid is a mistake in the input (at ~20 ms per
/// evaluation 10⁶ points would take hours).
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// Penalty weight of the grid's convergence history [-] (same meaning as
/// [`crate::optimize::SearchSettings::penalty`]).
const GRID_HISTORY_PENALTY: f64 = 100.0;

/// Evaluate the full grid and return its best point by the search's ranking. Status: global
/// `Converged` (complete enumeration) or `Infeasible`; local `Skipped`.
/// The evaluator is a trait object: the grid is compiled once whatever the callers' types.
pub fn grid(
    eval: &dyn Evaluator,
    bounds: &Bounds,
    points_per_axis: usize,
) -> Result<SearchResult, OptimizeError> {
    bounds.validate()?;
    if points_per_axis == 0 {
        return Err(OptimizeError::InvalidSetting {
            name: "points_per_axis",
            reason: "must be at least 1".into(),
        });
    }
    let space = Space::new(bounds);
    let n = space.dims();
    let too_large = OptimizeError::GridTooLarge {
        points_per_axis,
        axes: n,
        max: MAX_GRID_POINTS,
    };
    let total = u32::try_from(n)
        .ok()
        .and_then(|n| points_per_axis.checked_pow(n))
        .ok_or(too_large.clone())?;
    if total > MAX_GRID_POINTS {
        return Err(too_large);
    }
    let level = |k: usize| {
        if points_per_axis == 1 {
            0.5
        } else {
            k as f64 / (points_per_axis - 1) as f64
        }
    };
    // Lexicographic order, last free axis fastest.
    let xs: Vec<Vec<f64>> = (0..total)
        .map(|mut idx| {
            let mut u = vec![0.0; n];
            for slot in u.iter_mut().rev() {
                *slot = level(idx % points_per_axis);
                idx /= points_per_axis;
            }
            space.to_x(&u)
        })
        .collect();
    let tr = Tracker::new(eval, &bounds.lo, &bounds.hi, total);
    tr.eval_batch(&xs);
    let mut finite: Vec<f64> = tr.with_records(|rs| {
        rs.iter()
            .map(|r| r.outcome.objective.abs())
            .filter(|f| f.is_finite())
            .collect()
    });
    finite.sort_by(f64::total_cmp);
    let f_scale = finite
        .get(finite.len() / 2)
        .copied()
        .filter(|m| *m > 0.0)
        .unwrap_or(1.0);
    let scale = Scale {
        f_scale,
        rho: GRID_HISTORY_PENALTY,
    };
    let status = if tr.best().is_some_and(|i| tr.get(i).feasible) {
        StageStatus::Converged
    } else {
        StageStatus::Infeasible
    };
    Ok(finish(&tr, scale, status, StageStatus::Skipped))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::{FnEvaluator, Outcome};

    #[test]
    fn grid_includes_both_bounds_and_finds_exact_grid_minimum() {
        // f = (x0 - 0.3)² + (x1 - 2)² on [0,1]×[0,4] with 11 points per axis: the grid nodes
        // are 0, 0.1, ..., 1 and 0, 0.4, ..., 4; the node nearest (0.3, 2) is (0.3, 2.0).
        let e = FnEvaluator(|x: &[f64]| Outcome {
            objective: (x[0] - 0.3).powi(2) + (x[1] - 2.0).powi(2),
            constraints: vec![],
        });
        let b = Bounds {
            lo: vec![0.0, 0.0],
            hi: vec![1.0, 4.0],
        };
        let r = grid(&e, &b, 11).unwrap();
        assert_eq!(r.evaluations, 121);
        assert!((r.x[0] - 0.3).abs() < 1e-12 && (r.x[1] - 2.0).abs() < 1e-12);
        assert_eq!(r.global_status, StageStatus::Converged);
        assert_eq!(r.local_status, StageStatus::Skipped);
    }

    #[test]
    fn oversized_grid_is_an_error() {
        let e = FnEvaluator(|_: &[f64]| Outcome {
            objective: 0.0,
            constraints: vec![],
        });
        let b = Bounds {
            lo: vec![0.0; 5],
            hi: vec![1.0; 5],
        };
        assert!(matches!(
            grid(&e, &b, 100),
            Err(OptimizeError::GridTooLarge { .. })
        ));
    }
}
