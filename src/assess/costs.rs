//! What the simulations of a solve cost, per scenario of `[uncertainty]`: a counter value owned by
//! its caller (one per solve, shared by the threads), returned in the solve's info for
//! `solve --timing` (no process-wide state).

use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

/// Simulation cost of one scenario, summed over the runs of one [`SimCosts`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScenarioCost {
    /// Case simulations run (with their ride-quality analysis) [-].
    pub simulations: u64,
    /// Wall time of those simulations, summed over the threads \[s\].
    pub wall_s: f64,
}

/// The simulation cost of each scenario, accumulated by the runs it is given to
/// ([`super::simulate_runs_costed`], [`super::evaluate_costed`]); owned by its caller (one per solve), shared by
/// the threads. [`SimCosts::default`] has no scenario and counts nothing.
#[derive(Debug, Default)]
pub struct SimCosts {
    /// Per scenario: (simulations [-], wall time \[ns\]).
    per_scenario: Vec<(AtomicU64, AtomicU64)>,
}

impl SimCosts {
    /// Zero counters for `scenarios` scenarios (runs of scenarios past these are not counted).
    pub fn new(scenarios: usize) -> Self {
        SimCosts {
            per_scenario: (0..scenarios)
                .map(|_| (AtomicU64::new(0), AtomicU64::new(0)))
                .collect(),
        }
    }

    /// Count one simulation of scenario `s` that took `wall`.
    pub(super) fn add(&self, s: usize, wall: std::time::Duration) {
        if let Some((n, t)) = self.per_scenario.get(s) {
            n.fetch_add(1, Ordering::Relaxed);
            t.fetch_add(wall.as_nanos() as u64, Ordering::Relaxed);
        }
    }

    /// The cost of each scenario so far.
    pub fn totals(&self) -> Vec<ScenarioCost> {
        self.per_scenario
            .iter()
            .map(|(n, t)| ScenarioCost {
                simulations: n.load(Ordering::Relaxed),
                wall_s: t.load(Ordering::Relaxed) as f64 * 1e-9,
            })
            .collect()
    }
}
