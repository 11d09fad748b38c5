//! Design search: one continuous sub-problem per (rope type, rope count) combination.
//!
//! # Problem
//! For a fixed (rope, count) the variables are `x = [frame_mass, jerk]` (uniform jerk) or
//! `x = [frame_mass, j1, j2, j3, j4]` (corner jerks), with exact box bounds `lo <= x <= hi`
//! (the required safety factor is an exact upper bound on the frame mass, already folded into
//! `hi` by the caller). An [`Evaluator`] returns an [`Outcome`]: an objective `f(x)` (smaller is
//! better) and constraints `g_i(x) <= 0`, each scaled relative, `g = (value - limit)/limit`.
//! This module knows nothing of the physics; it only searches.
//!
//! # Method ([`search`])
//! Work happens in normalised coordinates `u = (x - lo)/(hi - lo)` over the axes with `hi > lo`.
//! 1. **Global** (`global.rs`): a Latin-hypercube sample of `particles` points (seeded
//!    SplitMix64) plus, with [`SearchSettings::corners`], the box corners, then 1-D stratified scans of
//!    `scan_points` points along the axes of `scan_axes` (the jerk axes by default) through the
//!    best sample point: the objective is oscillatory in the jerk (a jerk phase lasting a whole
//!    number of natural periods cancels the residual vibration) and in the frame mass (which moves
//!    the natural frequency), so the scans bracket the valleys. The local
//!    minima of the sample (better than their `2n` nearest sample neighbours) and of the scans
//!    seed up to `starts` Nelder–Mead runs (`argmin::solver::neldermead::NelderMead`,
//!    `iterations` iterations each, seeded starting simplices; further starts are the best other
//!    points at least one sample spacing away) on the exact-penalty merit
//!    `f/f_s + rho * sum(max(0, g))` (`f_s` = median |f| of the sample, `rho` =
//!    [`SearchSettings::penalty`]), evaluated at the point clamped into the box plus a
//!    distance-to-box penalty, so that every evaluated point lies inside the bounds.
//!    argmin's particle swarm is not used: in argmin 0.11 it can only be seeded through a
//!    `rand::Rng` generator, and `rand` is not a dependency of this crate.
//! 2. **Local** (`local.rs`): an Sℓ1QP trust-region SQP from the best point: forward-difference
//!    gradients of `f` and of every `g` (one evaluation per axis gives all of them), a model
//!    Hessian of the Lagrangian by regression on the cached points near the iterate (damped BFGS
//!    when they do not determine it), and per iteration one convex QP solved by clarabel:
//!    `min ½dᵀBd + ∇f̃ᵀd + rho·Σs` s.t. `g + ∇gᵀd - s <= -margin`, `s >= 0`, the exact box and the
//!    trust-region box. The elastic slacks `s` keep the QP feasible when the linearisation is not;
//!    a second-order correction avoids the Maratos effect on curved boundaries. Steps are
//!    accepted on the ℓ1 merit, so the iterates land on an active constraint boundary to within
//!    the QP tolerance (`g` in `[-margin - ε, 0]`).
//! 3. The result is the best of *all* evaluated points by the ranking feasible-first, then
//!    objective (two infeasible points: smaller summed violation, then objective). Feasible means a
//!    finite objective and every `g <= 0`; a NaN objective or constraint counts as infeasible with
//!    infinite violation, and is never preferred.
//!
//! [`grid`] evaluates a full grid of the same space instead (`solver.method = "grid"`).
//! [`search_all`] runs either over all (rope, count) combinations in parallel (rayon), and
//! [`rank`] orders the per-combination winners.
//!
//! # Budget and defaults
//! Each evaluation of the real model simulates every load case (~10–40 ms); the seed problem has
//! ~15 combinations of 2 variables and must solve in ≤ 10 s on 2 cores, so the defaults of
//! [`SearchSettings`] cap a combination at 80 distinct evaluations: 12 sample points, a 12-point
//! jerk scan (+ its centre), 2 Nelder–Mead runs of ≤ 8 iterations (≈ 1.5 evaluations per
//! iteration after the n + 1 vertices), then ≤ 10 SQP iterations (n + 1 evaluations each, + 1 for
//! a second-order correction; the local stage's share, `min(local_iterations·(n+1),
//! max_evaluations/3)` evaluations, is reserved before the global stage starts). Repeated points
//! come from the cache and are not counted. 15 combinations × 80 × 20 ms / 2 cores ≈ 12 s, so
//! the caller should use cheaper screening settings of the simulator during the search (or lower
//! `max_evaluations`). For `corners` mode (5 variables, 4 scans) raise `particles` (e.g. 30) and
//! `max_evaluations` (e.g. 200).
//!
//! Measured on the synthetic problems of `tests/optimize_synthetic.rs` over 256 seeds: smooth
//! problems with an active constraint land within 5e-4 relative of the closed-form optimum
//! every time; a deliberately narrow, curved oscillatory valley ends within 1 % of a 301² grid's
//! best for 97.7 % of seeds (worst 2.5 %).
//!
//! # Determinism
//! Every random choice comes from `seed` (SplitMix64); batches evaluated in parallel are
//! collected in index order; the cache is a `BTreeMap`; argmin's Nelder–Mead and clarabel are
//! deterministic. The same seed and evaluator give a bit-identical [`SearchResult`].

pub mod axes;
pub mod explain;
pub mod pareto;
pub mod sensitivity;
pub mod solve;
mod space;
mod working;

mod driver;
mod global;
mod grid;
mod local;
mod rank;
mod rng;
mod tracker;

pub use driver::{search_all, Combination};
pub use grid::{grid, MAX_GRID_POINTS};
pub use rank::{rank, rank_results, RankKey, RANK_TIE_REL_TOL};

use serde::Serialize;

use tracker::{Scale, Tracker};

/// Box bounds of one continuous sub-problem: `lo <= x <= hi` elementwise, in the variables' own
/// units (frame mass \[kg\], jerks [m/s³]). An axis with `lo == hi` is fixed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bounds {
    /// Lower bounds (frame mass \[kg\], jerks [m/s³]).
    pub lo: Vec<f64>,
    /// Upper bounds (frame mass \[kg\], jerks [m/s³]); the safety-factor bound on the frame mass is
    /// already folded in.
    pub hi: Vec<f64>,
}

impl Bounds {
    /// Check: same length, at least one variable, finite, `lo <= hi` on every axis.
    pub fn validate(&self) -> Result<(), OptimizeError> {
        if self.lo.len() != self.hi.len() {
            return Err(OptimizeError::DimensionMismatch {
                lo: self.lo.len(),
                hi: self.hi.len(),
            });
        }
        if self.lo.is_empty() {
            return Err(OptimizeError::NoVariables);
        }
        for (axis, (&lo, &hi)) in self.lo.iter().zip(&self.hi).enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(OptimizeError::InvalidBounds { axis, lo, hi });
            }
        }
        Ok(())
    }

    /// Number of variables.
    pub fn dims(&self) -> usize {
        self.lo.len()
    }
}

/// What one evaluation returns (computed by the caller from simulations).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// Objective, smaller is better (unit of the chosen objective: m/s², s or kg).
    pub objective: f64,
    /// `(name, g)` with `g <= 0` feasible, scaled relative: `(value - limit)/limit` [-].
    pub constraints: Vec<(String, f64)>,
}

impl Outcome {
    /// Summed violation `Σ max(0, g)` [-]; +inf when the objective or any `g` is NaN or infinite.
    pub fn violation(&self) -> f64 {
        if !self.objective.is_finite() {
            return f64::INFINITY;
        }
        let mut v = 0.0;
        for (_, g) in &self.constraints {
            if !g.is_finite() {
                return f64::INFINITY;
            }
            v += g.max(0.0);
        }
        v
    }

    /// Finite objective and every constraint `g <= 0`.
    pub fn is_feasible(&self) -> bool {
        self.objective.is_finite() && self.constraints.iter().all(|(_, g)| *g <= 0.0)
    }

    /// Names of the constraints with `g > 0` or NaN, in the evaluator's order; `"objective"`
    /// first if the objective itself is not finite.
    pub fn violated(&self) -> Vec<String> {
        let mut names = Vec::new();
        if !self.objective.is_finite() {
            names.push("objective".to_string());
        }
        names.extend(
            self.constraints
                .iter()
                .filter(|(_, g)| g.is_nan() || *g > 0.0)
                .map(|(n, _)| n.clone()),
        );
        names
    }
}

/// The evaluation of one design; called from rayon threads, so it must be `Sync`. It should be
/// a pure function of `x` (the search caches it) and return the same constraint names in the
/// same order at every `x` (the local stage differentiates them by position; if the list
/// changes it stops refining). Failed simulations should return a NaN objective: such points
/// count as infeasible and are never recommended.
pub trait Evaluator: Sync {
    /// Evaluate the design `x` (same layout as [`Bounds`]).
    fn evaluate(&self, x: &[f64]) -> Outcome;
}

/// An [`Evaluator`] made from a closure.
pub struct FnEvaluator<F>(pub F);

impl<F: Fn(&[f64]) -> Outcome + Sync> Evaluator for FnEvaluator<F> {
    fn evaluate(&self, x: &[f64]) -> Outcome {
        (self.0)(x)
    }
}

impl<E: Evaluator + ?Sized> Evaluator for &E {
    fn evaluate(&self, x: &[f64]) -> Outcome {
        (**self).evaluate(x)
    }
}

/// How a stage of the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageStatus {
    /// The stage met its convergence test (global: every Nelder–Mead run reached its tolerance;
    /// local: step below `tol`, or no predicted decrease; grid: complete enumeration).
    Converged,
    /// The stage ran out of iterations or of evaluations before converging.
    IterationLimit,
    /// The best point at the end of the stage violates a constraint.
    Infeasible,
    /// The stage did not run (no free variable, or zero iterations configured).
    Skipped,
}

/// Which search [`search_all`] runs per combination.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// [`search`]: global stage then local refinement.
    Search,
    /// [`grid`] with this many points per free axis.
    Grid {
        /// Points per free axis [-].
        points_per_axis: usize,
    },
}

/// Settings of [`search`]; the defaults (see [`SearchSettings::default`]) are sized for the
/// ≤ 10 s budget of the seed problem (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchSettings {
    /// Method used by [`search_all`] (default [`Method::Search`]).
    pub method: Method,
    /// Seed of every random choice (default 0).
    pub seed: u64,
    /// Latin-hypercube sample size of the global stage (default 12) [-].
    pub particles: usize,
    /// Axes scanned in 1-D through the best sample point (default `[1, 2, 3, 4]`: the jerk axes of
    /// the `[frame_mass, jerk…]` layout; `solve` appends the frame-mass axis 0, since the frame mass
    /// moves the natural frequency against the jerk-phase duration and the objective oscillates
    /// along it too); axes that are fixed or beyond the problem's dimension are skipped.
    pub scan_axes: Vec<usize>,
    /// Add the `2^n` box corners to the global sample (up to three free axes; default false). On
    /// engineering problems the optimum often sits on a bound (the smoothest admissible profile,
    /// the lightest frame), which a Latin hypercube never reaches; `solve` turns this on.
    pub corners: bool,
    /// Warm-start designs (variables' own units) added to the global sample, clamped into the box
    /// (default none). `solve` passes the uniform-jerk optimum to the corner-jerk search, so that
    /// the larger space never returns a worse design than the smaller one it contains.
    pub initial: Vec<Vec<f64>>,
    /// Points per 1-D scan (default 12; below 3 disables the scans) [-].
    pub scan_points: usize,
    /// Maximum number of Nelder–Mead runs started from the sample's and scans' local minima (default 2) [-].
    pub starts: usize,
    /// Nelder–Mead iterations per run (default 8) [-].
    pub iterations: usize,
    /// SQP iterations of the local stage (default 10; 0 skips the stage) [-].
    pub local_iterations: usize,
    /// Hard cap on distinct evaluations per combination (default 80) [-].
    pub max_evaluations: usize,
    /// Convergence tolerance in normalised coordinates (fraction of each axis' range): local step
    /// size, and Nelder–Mead's standard deviation of the merit (default 1e-4) [-].
    pub tol: f64,
    /// Forward-difference step, fraction of each axis' range (default 1e-4) [-].
    pub fd_step: f64,
    /// Initial trust-region half-width, fraction of each axis' range (default 0.05) [-].
    pub trust_radius: f64,
    /// Exact-penalty weight on the summed relative violation, per unit of scaled objective
    /// (default 100: a 1 % violation costs as much as the whole objective) [-].
    pub penalty: f64,
    /// The local stage aims at `g <= -constraint_margin` (default 1e-6) [-].
    pub constraint_margin: f64,
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            method: Method::Search,
            seed: 0,
            particles: 12,
            scan_axes: vec![1, 2, 3, 4],
            scan_points: 12,
            corners: false,
            initial: Vec::new(),
            starts: 2,
            iterations: 8,
            local_iterations: 10,
            max_evaluations: 80,
            tol: 1e-4,
            fd_step: 1e-4,
            trust_radius: 0.05,
            penalty: 100.0,
            constraint_margin: 1e-6,
        }
    }
}

impl SearchSettings {
    /// Check the settings' ranges.
    pub fn validate(&self) -> Result<(), OptimizeError> {
        let bad = |name: &'static str, reason: &str| {
            Err(OptimizeError::InvalidSetting {
                name,
                reason: reason.to_string(),
            })
        };
        if self.particles == 0 {
            return bad("particles", "must be at least 1");
        }
        if self.max_evaluations == 0 {
            return bad("max_evaluations", "must be at least 1");
        }
        if !(self.tol > 0.0 && self.tol < 1.0) {
            return bad("tol", "must be in (0, 1)");
        }
        if !(self.fd_step > 0.0 && self.fd_step <= 0.5) {
            return bad("fd_step", "must be in (0, 0.5]");
        }
        if !(self.trust_radius > 0.0 && self.trust_radius <= 1.0) {
            return bad("trust_radius", "must be in (0, 1]");
        }
        if !(self.penalty > 0.0 && self.penalty.is_finite()) {
            return bad("penalty", "must be positive and finite");
        }
        if !(self.constraint_margin >= 0.0 && self.constraint_margin < 1.0) {
            return bad("constraint_margin", "must be in [0, 1)");
        }
        if let Method::Grid { points_per_axis } = self.method {
            if points_per_axis == 0 {
                return bad("points_per_axis", "must be at least 1");
            }
        }
        Ok(())
    }
}

/// Result of one sub-problem search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchResult {
    /// Best design found (layout of [`Bounds`]; frame mass \[kg\], jerks [m/s³]).
    pub x: Vec<f64>,
    /// Its evaluation.
    pub outcome: Outcome,
    /// Every constraint `g <= 0` and a finite objective.
    pub feasible: bool,
    /// Summed violation `Σ max(0, g)` of `x` (0 when feasible, +inf for NaN) [-].
    pub violation: f64,
    /// Names of the violated constraints at `x` (empty when feasible).
    pub violated: Vec<String>,
    /// Distinct evaluations spent (cache hits not counted) [-].
    pub evaluations: usize,
    /// Status of the global stage.
    pub global_status: StageStatus,
    /// Status of the local stage.
    pub local_status: StageStatus,
    /// `(evaluations so far, penalised objective of the best point so far)`, one entry whenever
    /// the best point changed and one at the end; penalised objective =
    /// `f + penalty·f_s·Σmax(0, g)` in the objective's unit (`f` itself for feasible points).
    pub history: Vec<(usize, f64)>,
}

/// Errors of the search layer (bad input; the search itself never fails).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// `lo` and `hi` have different lengths.
    #[error("bounds have {lo} lower and {hi} upper values")]
    DimensionMismatch {
        /// Length of `lo`.
        lo: usize,
        /// Length of `hi`.
        hi: usize,
    },
    /// No variables at all.
    #[error("bounds have no variables")]
    NoVariables,
    /// An axis with non-finite bounds or `lo > hi`.
    #[error("axis {axis}: bounds [{lo}, {hi}] must be finite with lo <= hi")]
    InvalidBounds {
        /// Axis index.
        axis: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// A setting out of range.
    #[error("invalid search setting `{name}`: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The grid would have more points than [`MAX_GRID_POINTS`].
    #[error("a grid of {points_per_axis} points on each of {axes} free axes exceeds {max} points")]
    GridTooLarge {
        /// Points per axis.
        points_per_axis: usize,
        /// Free axes.
        axes: usize,
        /// Largest grid allowed.
        max: usize,
    },
}

/// Normalised coordinates over the free axes (`hi > lo`).
pub(crate) struct Space {
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Indices of the free axes.
    pub free: Vec<usize>,
}

impl Space {
    pub(crate) fn new(bounds: &Bounds) -> Space {
        let free = (0..bounds.dims())
            .filter(|&i| bounds.hi[i] > bounds.lo[i])
            .collect();
        Space {
            lo: bounds.lo.clone(),
            hi: bounds.hi.clone(),
            free,
        }
    }

    /// Number of free axes.
    pub(crate) fn dims(&self) -> usize {
        self.free.len()
    }

    /// Number of variables, free or fixed.
    pub(crate) fn full_dims(&self) -> usize {
        self.lo.len()
    }

    /// Design for normalised `u` (over the free axes), exactly `lo`/`hi` at `u <= 0`/`u >= 1`.
    pub(crate) fn to_x(&self, u: &[f64]) -> Vec<f64> {
        let mut x = self.lo.clone();
        for (&i, &ui) in self.free.iter().zip(u) {
            let (lo, hi) = (self.lo[i], self.hi[i]);
            x[i] = if ui.is_nan() || ui <= 0.0 {
                lo
            } else if ui >= 1.0 {
                hi
            } else {
                (lo + ui * (hi - lo)).clamp(lo, hi)
            };
        }
        x
    }

    /// Normalised coordinates of `x`.
    pub(crate) fn to_u(&self, x: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .map(|&i| ((x[i] - self.lo[i]) / (self.hi[i] - self.lo[i])).clamp(0.0, 1.0))
            .collect()
    }
}

/// Assemble the result from the tracker's records.
fn finish<E: Evaluator + ?Sized>(
    tr: &Tracker<'_, E>,
    scale: Scale,
    global_status: StageStatus,
    local_status: StageStatus,
) -> SearchResult {
    let best = tr.best().map(|i| tr.get(i));
    let history = tr.with_records(|records| {
        let mut history = Vec::new();
        let mut best: Option<&tracker::Record> = None;
        for (k, r) in records.iter().enumerate() {
            if best.is_none_or(|b| r.better_than(b)) {
                best = Some(r);
                history.push((k + 1, scale.penalised(r)));
            }
        }
        if let Some(b) = best {
            history.push((records.len(), scale.penalised(b)));
        }
        history
    });
    match best {
        Some(b) => SearchResult {
            violated: b.outcome.violated(),
            x: b.x,
            feasible: b.feasible,
            violation: b.violation,
            outcome: b.outcome,
            evaluations: tr.count(),
            global_status,
            local_status,
            history,
        },
        // Unreachable with max_evaluations >= 1 (the first point is always evaluated), but
        // reported as a value rather than a panic.
        None => SearchResult {
            x: Vec::new(),
            outcome: Outcome {
                objective: f64::NAN,
                constraints: Vec::new(),
            },
            feasible: false,
            violation: f64::INFINITY,
            violated: vec!["objective".to_string()],
            evaluations: 0,
            global_status,
            local_status,
            history,
        },
    }
}

/// Global search then local refinement of one sub-problem (module docs). Never panics; bad
/// bounds or settings are an [`OptimizeError`].
///
/// The evaluator is taken as a trait object so that the search is compiled once, in this crate,
/// whatever the callers' evaluator types (a closure per test or per stage would otherwise each
/// instantiate the whole global and local stages again); the arithmetic is the same.
pub fn search(
    eval: &dyn Evaluator,
    bounds: &Bounds,
    settings: &SearchSettings,
) -> Result<SearchResult, OptimizeError> {
    bounds.validate()?;
    settings.validate()?;
    let space = Space::new(bounds);
    let tr = Tracker::new(eval, &bounds.lo, &bounds.hi, settings.max_evaluations);
    let n = space.dims();
    if n == 0 {
        tr.eval_one(&bounds.lo);
        let scale = Scale {
            f_scale: 1.0,
            rho: settings.penalty,
        };
        let status = if tr.best().is_some_and(|i| tr.get(i).feasible) {
            StageStatus::Skipped
        } else {
            StageStatus::Infeasible
        };
        return Ok(finish(&tr, scale, status, status));
    }
    let reserve = if settings.local_iterations == 0 {
        0
    } else {
        (settings.local_iterations * (n + 1)).min(settings.max_evaluations / 3)
    };
    tr.set_limit(settings.max_evaluations - reserve);
    let (global_status, scale) = global::run(&tr, &space, settings);
    tr.set_limit(settings.max_evaluations);
    let local_status = local::run(&tr, &space, settings, scale);
    Ok(finish(&tr, scale, global_status, local_status))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcome_violation_and_names() {
        let o = Outcome {
            objective: 1.0,
            constraints: vec![("a".into(), 0.25), ("b".into(), -1.0), ("c".into(), 0.5)],
        };
        assert_eq!(o.violation(), 0.75); // 0.25 + 0.5, exact in binary
        assert!(!o.is_feasible());
        assert_eq!(o.violated(), vec!["a".to_string(), "c".to_string()]);
        let nan = Outcome {
            objective: f64::NAN,
            constraints: vec![("a".into(), -1.0)],
        };
        assert!(nan.violation().is_infinite());
        assert!(!nan.is_feasible());
        assert_eq!(nan.violated(), vec!["objective".to_string()]);
    }

    #[test]
    fn invalid_bounds_and_settings_are_errors_not_panics() {
        let b = Bounds {
            lo: vec![1.0, 0.0],
            hi: vec![0.0, 1.0],
        };
        assert!(matches!(
            b.validate(),
            Err(OptimizeError::InvalidBounds { axis: 0, .. })
        ));
        let b = Bounds {
            lo: vec![0.0],
            hi: vec![1.0, 2.0],
        };
        assert!(matches!(
            b.validate(),
            Err(OptimizeError::DimensionMismatch { .. })
        ));
        let s = SearchSettings {
            tol: 0.0,
            ..SearchSettings::default()
        };
        assert!(s.validate().is_err());
        assert!(SearchSettings::default().validate().is_ok());
    }

    #[test]
    fn space_maps_bounds_exactly() {
        let s = Space::new(&Bounds {
            lo: vec![0.1, 5.0, 2.0],
            hi: vec![0.7, 5.0, 3.0],
        });
        assert_eq!(s.free, vec![0, 2]);
        assert_eq!(s.to_x(&[1.0, 0.0]), vec![0.7, 5.0, 2.0]);
        assert_eq!(s.to_x(&[1.5, -0.5]), vec![0.7, 5.0, 2.0]);
        let u = s.to_u(&[0.4, 5.0, 2.5]);
        assert!((u[0] - 0.5).abs() < 1e-15 && (u[1] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn fixed_point_problem_is_evaluated_once() {
        let e = FnEvaluator(|x: &[f64]| Outcome {
            objective: x[0],
            constraints: vec![],
        });
        let b = Bounds {
            lo: vec![2.0],
            hi: vec![2.0],
        };
        let r = search(&e, &b, &SearchSettings::default()).unwrap();
        assert_eq!(r.x, vec![2.0]);
        assert_eq!(r.evaluations, 1);
        assert_eq!(r.global_status, StageStatus::Skipped);
    }
}
