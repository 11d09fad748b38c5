//! Driver over all (rope, count) combinations: each searched (or gridded) independently, in
//! parallel with rayon, results in combination order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use super::{grid, search, Bounds, Evaluator, Method, OptimizeError, SearchResult, SearchSettings};

/// One discrete design choice and its continuous sub-problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Combination {
    /// Rope designation (catalogue name).
    pub rope: String,
    /// Number of hoist ropes [-].
    pub rope_count: u32,
    /// Counterweight balance ratio `q` of this combination (one value of `design.balance`'s grid),
    /// `None` for the file's counterweight [-].
    pub balance: Option<f64>,
    /// Bounds of the continuous variables; `None` = screened out before any simulation.
    pub bounds: Option<Bounds>,
    /// Why the combination was screened out (`None` when it is searched).
    pub screened_reason: Option<super::explain::ScreenReason>,
}

/// Search every combination that has bounds (in parallel), with the method of
/// `settings.method`; screened-out combinations give `None`. Each combination's search uses the
/// same `settings` (and seed), so entry `k` equals `search(&make_eval(&combos[k]), bounds_k,
/// settings)` exactly. `progress(done, best)` is called after each searched combination with the
/// number done so far and the best feasible objective so far (+inf while none is feasible); it
/// may be called from any rayon thread, in any order of combinations. The first error in
/// combination order is returned (invalid bounds or settings).
pub fn search_all<E, F>(
    combos: &[Combination],
    make_eval: F,
    settings: &SearchSettings,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<Vec<Option<SearchResult>>, OptimizeError>
where
    E: Evaluator,
    F: Fn(&Combination) -> E + Sync,
{
    settings.validate()?;
    let done = AtomicUsize::new(0);
    let best = Mutex::new(f64::INFINITY);
    let results: Vec<Option<Result<SearchResult, OptimizeError>>> = combos
        .par_iter()
        .map(|combo| {
            let bounds = combo.bounds.as_ref()?;
            let eval = make_eval(combo);
            let result = match settings.method {
                Method::Search => search(&eval, bounds, settings),
                Method::Grid { points_per_axis } => grid(&eval, bounds, points_per_axis),
            };
            let best_now = {
                // A poisoned lock only means another progress call panicked; the value is fine.
                let mut b = best.lock().unwrap_or_else(|e| e.into_inner());
                if let Ok(r) = &result {
                    if r.feasible && r.outcome.objective < *b {
                        *b = r.outcome.objective;
                    }
                }
                *b
            };
            let n = done.fetch_add(1, Ordering::SeqCst) + 1;
            progress(n, best_now);
            Some(result)
        })
        .collect();
    results.into_iter().map(|r| r.transpose()).collect()
}
