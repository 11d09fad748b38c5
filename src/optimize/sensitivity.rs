//! Design sensitivities: what each binding bound or limit of the recommended design costs.
//!
//! # What
//! For the recommended design `x*` of its (rope, count) combination, the change of the optimal
//! objective per unit of relaxation of every item that binds there:
//! - **box bounds** the variables sit on: the frame-mass lower bound (typed `design.frame_mass`, or the
//!   exact traction minimum), its upper bound (typed, the rope safety-factor maximum or the traction
//!   maximum), the jerk bounds (typed `design.jerk`, or the smallest jerk meeting `limits.flight_time`),
//!   and the balance ratio when `design.balance` is searched and the recommendation sits on its end;
//! - **limits** `g <= 0` within [`super::space::BINDING_MARGIN_REL`] of their value (vibration,
//!   acceleration, flight time, dynamic traction, slack): `d f*/d(limit)`;
//! - **discrete bounds**: a rope count at the top (bottom) of `design.rope_count` is priced by the
//!   best design with one rope more (less), re-optimised with the solve's own search. A rope type at an
//!   end of `design.ropes` is not a bound (the list is a set of choices, not a range) and is listed as such.
//!
//! # Method
//! With `A` the binding limits and `F` the variables not on a bound, the first-order optimality
//! conditions are `∇_F f + Σ_a λ_a ∇_F g_a = 0`; the multipliers `λ` are their least-squares solution
//! (exact when `|A| = |F|`, the residual is reported as a stationarity check otherwise; `|A| > |F|` is a
//! degenerate vertex whose prices are not unique and are reported as not determined). Relaxing limit
//! `a` (scaled `g_a = (value - limit)/|limit|`) by a fraction `ε` of its limit changes the optimum by
//! `-λ_a ε`. The bound on axis `i` has the multiplier `μ_i = ∂f/∂x_i + Σ_a λ_a ∂g_a/∂x_i`; relaxing it by
//! `δ` (lowering a lower bound, raising an upper one) changes the optimum by `∓μ_i δ`. By the envelope
//! theorem these first-order changes include the re-optimisation of the free variables.
//!
//! Gradients are finite differences of the evaluator: central on the free axes, one-sided on an
//! axis at a bound (outward, beyond the design space, where the bound may be relaxed: a typed bound
//! down to the physical one, e.g. the traction minimum; inward where relaxing is not physical, a frame
//! below the traction minimum slips, and the item's price is then reported as `relaxation_infeasible`:
//! the cost of tightening, not a value of relaxing). Each derivative is taken at two steps,
//! [`FD_STEP_REL`] and half of it, of the axis' range, combined by Richardson extrapolation, and the
//! relative disagreement of the two is reported. Each price is then **checked** by one evaluation at
//! the first-order relaxed optimum (the relaxed bound or limit moved by [`CHECK_STEP_REL`], the free
//! variables moved along the linearised active limits): the evaluated change of the objective must
//! agree with the predicted one within [`CHECK_REL_TOL`].
//!
//! # Assumptions
//! The objective and the active constraints are differentiable at `x*` (the worst case over the load
//! cases does not switch within a step); the step agreement and the check show when they are not.
//! Sign convention: a negative change means relaxing improves (lowers) the objective.
//!
//! The module is pure: it takes the problem, the recommended design and an evaluator closure, reads
//! no clock or file, and returns values.

use super::axes::{Axis as DesignAxis, Layout, FRAME};
use super::explain::{BoundItem, Discrete, Priced, Source};
use super::space::{design_at, frame_window, FrameWindow};
use super::{Bounds, Outcome, SearchSettings};
use crate::assess::{ConstraintId, Evaluation};
use crate::problem::{Design, Problem};
use rayon::prelude::*;
use serde::Serialize;

mod discrete;
use discrete::discrete;

/// First finite-difference step, fraction of each axis' range [-]: 1e-3 of a 700 kg frame range is
/// 0.7 kg, far above the simulator's rounding (the search's own forward differences use 1e-4) and
/// small enough that the curvature term stays below the check tolerance.
pub const FD_STEP_REL: f64 = 1e-3;

/// The second step is this fraction of the first [-]: two steps agreeing show the derivative is
/// resolved (neither rounding- nor curvature-dominated).
pub const FD_STEP_RATIO: f64 = 0.5;

/// Relaxation of the check evaluation, fraction of the axis' range for a bound and of the limit for a
/// limit [-]: 1 %, large against the finite-difference steps, small enough for the first-order
/// prediction.
pub const CHECK_STEP_REL: f64 = 0.01;

/// Largest relative difference between the predicted and the evaluated change of the check [-]: the
/// second-order term over a 1 % relaxation of a curved (oscillatory) objective stays well below it.
pub const CHECK_REL_TOL: f64 = 0.2;

/// Largest relative disagreement of the two finite-difference steps for a resolved derivative [-]:
/// above it the objective or a constraint has a kink within the steps (the worst case over the load
/// cases switches), and a first-order price is not confirmed.
pub const STEP_AGREEMENT_TOL: f64 = 0.1;

/// Largest stationarity residual, relative to the full objective gradient, for a first-order optimum
/// [-]: above it the free variables are not at a smooth stationary point (e.g. a kink minimum of an
/// oscillatory objective), and the multipliers do not price the bounds.
pub const STATIONARITY_TOL: f64 = 0.1;

/// Changes below this fraction of |f*| count as zero in the check and the step agreement [-] (a
/// price that is exactly zero, e.g. the moving mass against the jerk).
pub const ZERO_CHANGE_REL: f64 = 1e-9;

pub use super::explain::Side;

pub use super::axes::{AxisBound, Room};

/// One continuous variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Which design variable.
    pub axis: DesignAxis,
    /// Unit of the variable (`kg`, `m/s^3`, `-`).
    pub unit: String,
    /// Natural amount for a sentence, in the variable's unit (100 kg, 0.1 m/s³).
    pub natural_step: f64,
    /// Lower side of the box.
    pub lower: AxisBound,
    /// Upper side of the box.
    pub upper: AxisBound,
}

/// A constraint of the evaluator's outcome that is priced as a limit when it binds.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitSpec {
    /// Which constraint (named so in the outcome).
    pub id: ConstraintId,
    /// Limit value (unit `unit`).
    pub limit: f64,
    /// Unit of the limit.
    pub unit: String,
}

/// The continuous part of a sensitivity problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Local {
    /// The optimum (layout of `bounds`).
    pub x: Vec<f64>,
    /// The box the search used.
    pub bounds: Bounds,
    /// One entry per variable.
    pub axes: Vec<Axis>,
    /// Constraints priced as limits when they bind (others, e.g. those already folded into a bound,
    /// are left out).
    pub limits: Vec<LimitSpec>,
    /// Unit of the objective.
    pub objective_unit: String,
}

/// What kind of item a sensitivity prices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A box bound of a continuous variable.
    Bound,
    /// A limit `g <= 0`.
    Limit,
    /// A discrete bound (rope count at the end of its range).
    Discrete,
    /// A choice at the end of a list that is not a bound (rope type).
    NotABound,
}

/// Whether a price could be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PriceStatus {
    /// Priced (first order, or directly for a discrete bound).
    Priced,
    /// Relaxing is not physical (the bound is a physical one); the price given is that of
    /// tightening it (inward derivative).
    RelaxationInfeasible,
    /// The design one step beyond the discrete bound meets no design (screened or infeasible); the
    /// change given, if any, is that of its least-violating design.
    NeighbourInfeasible,
    /// More binding items than free variables (a degenerate vertex): the multipliers are not unique.
    NotDetermined,
    /// Not a bound; nothing to price.
    NotABound,
}

/// The check of one price.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// Largest relative disagreement of the two finite-difference steps over the derivatives the
    /// price uses [-].
    pub step_agreement_rel: f64,
    /// Stationarity residual `|∇_F f + Σ λ ∇_F g|` relative to the whole objective gradient `|∇f|`
    /// (all axes, per unit of each axis' range) at the optimum [-] (0 when no variable is free).
    pub stationarity_rel: f64,
    /// Relaxation of the check evaluation (unit of the item; negative: a tightening, when relaxing
    /// is not physical).
    pub relaxation: f64,
    /// Predicted change of the objective over that relaxation (objective unit).
    pub predicted_change: f64,
    /// Evaluated change at the first-order relaxed optimum (objective unit).
    pub evaluated_change: f64,
    /// `|evaluated - predicted| / max(|predicted|, |evaluated|)` [-] (0 when both are zero).
    pub rel_error: f64,
    /// `rel_error <= CHECK_REL_TOL`, `step_agreement_rel <= STEP_AGREEMENT_TOL` and
    /// `stationarity_rel <= STATIONARITY_TOL`: the first-order price is confirmed.
    pub passed: bool,
}

/// The price of one binding item.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// Kind of item.
    pub kind: Kind,
    /// What it prices.
    pub item: Priced,
    /// What sets it.
    pub source: Source,
    /// Change of the optimal objective per unit of relaxation (objective unit per `unit`; negative:
    /// relaxing improves), absent when not determined.
    pub per_unit: Option<f64>,
    /// Unit of the relaxation.
    pub unit: String,
    /// The relaxation of the sentence (unit `unit`): 100 kg, 0.1 m/s³, 1 % of a limit, one rope.
    pub step: f64,
    /// Change of the objective over `step` (objective unit).
    pub change: Option<f64>,
    /// Unit of the objective.
    pub objective_unit: String,
    /// Whether a price could be computed.
    pub status: PriceStatus,
    /// The finite-difference check (absent for discrete items).
    pub check: Option<Check>,
    /// What the neighbouring rope count's search found, or why the rope type is not a bound
    /// (discrete items only).
    pub discrete: Option<Discrete>,
}

/// The derivative of every outcome quantity along one axis, at two steps.
struct AxisDerivative {
    /// Direction of the difference: +1, -1 (one-sided) or 0 (central).
    dir: f64,
    /// Richardson-extrapolated derivatives `[f, g_0, g_1, ...]` per unit of the variable.
    d: Vec<f64>,
    /// Relative disagreement of the two steps per quantity.
    agreement: Vec<f64>,
}

fn values(o: &Outcome) -> Vec<f64> {
    std::iter::once(o.objective)
        .chain(o.constraints.iter().map(|(_, g)| *g))
        .collect()
}

fn lookup(o: &Outcome, name: &str) -> Option<usize> {
    o.constraints.iter().position(|(n, _)| n == name)
}

/// Solve the small dense system `m x = r` (Gaussian elimination, partial pivoting); `None` when
/// singular.
fn solve_dense(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Option<Vec<f64>> {
    let n = r.len();
    let scale = m
        .iter()
        .flatten()
        .fold(0.0_f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for k in 0..n {
        let p = (k..n).max_by(|&a, &b| m[a][k].abs().total_cmp(&m[b][k].abs()))?;
        if m[p][k].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(k, p);
        r.swap(k, p);
        let (pivot_rows, rest) = m.split_at_mut(k + 1);
        let pivot = &pivot_rows[k];
        for (i, row) in rest.iter_mut().enumerate() {
            let f = row[k] / pivot[k];
            for (a, p) in row[k..].iter_mut().zip(&pivot[k..]) {
                *a -= f * p;
            }
            r[k + 1 + i] -= f * r[k];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| m[k][j] * x[j]).sum();
        x[k] = (r[k] - s) / m[k][k];
    }
    Some(x)
}

/// Minimum-norm `d` (length `n`) with `j d = r` (`j`: rows over the `n` free axes, in scaled
/// coordinates); zero without rows.
fn min_norm(j: &[Vec<f64>], r: &[f64], n: usize) -> Option<Vec<f64>> {
    if j.is_empty() {
        return Some(vec![0.0; n]);
    }
    let m: Vec<Vec<f64>> = j
        .iter()
        .map(|a| j.iter().map(|b| dot(a, b)).collect())
        .collect();
    let y = solve_dense(m, r.to_vec())?;
    Some(
        (0..n)
            .map(|k| j.iter().zip(&y).map(|(row, yi)| row[k] * yi).sum())
            .collect(),
    )
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn rel_diff(a: f64, b: f64, floor: f64) -> f64 {
    let d = (a - b).abs();
    let s = a.abs().max(b.abs());
    if d <= floor {
        0.0
    } else {
        d / s.max(floor)
    }
}

/// Is `x` on the lower or upper side of axis `i` (within the search's active-bound tolerance)?
fn on_bound(b: &Bounds, x: &[f64], i: usize) -> Option<Side> {
    let span = (b.hi[i] - b.lo[i]).abs();
    if span == 0.0 {
        return Some(Side::Lower);
    }
    let tol = super::space::ACTIVE_BOUND_REL_TOL * span;
    if (x[i] - b.lo[i]).abs() <= tol {
        Some(Side::Lower)
    } else if (x[i] - b.hi[i]).abs() <= tol {
        Some(Side::Upper)
    } else {
        None
    }
}

/// Distance available outward of a bound at `value` on `side` under `room`.
fn outward_room(room: Room, side: Side, value: f64) -> f64 {
    match room {
        Room::Open => f64::INFINITY,
        Room::Closed => 0.0,
        Room::To(v) => match side {
            Side::Lower => value - v,
            Side::Upper => v - value,
        }
        .max(0.0),
    }
}

/// Prices of the binding bounds and limits of the continuous optimum `local.x` (module docs).
/// `eval` is called at a few dozen points (in parallel) and must give the constraints in the same
/// order at every point.
pub fn continuous<F>(local: &Local, eval: F) -> Vec<Sensitivity>
where
    F: Fn(&[f64]) -> Outcome + Sync,
{
    let b = &local.bounds;
    let x0 = &local.x;
    let n = x0.len();
    let span: Vec<f64> = (0..n)
        .map(|i| (b.hi[i] - b.lo[i]).abs().max(1e-9 * x0[i].abs().max(1.0)))
        .collect();
    let sides: Vec<Option<Side>> = (0..n).map(|i| on_bound(b, x0, i)).collect();
    let dirs = fd_directions(local, &span, &sides);
    let points = fd_points(x0, &span, &dirs);
    let outcomes: Vec<Outcome> = points.par_iter().map(|p| eval(p)).collect();
    let base = &outcomes[0];
    let v0 = values(base);
    let f0 = base.objective;
    let zero = ZERO_CHANGE_REL * f0.abs().max(f64::MIN_POSITIVE);
    let derivs = fd_derivatives(&outcomes, &span, &dirs, zero);
    let free: Vec<usize> = (0..n).filter(|&i| sides[i].is_none()).collect();
    let active = active_limits(local, base, &v0);
    // Gradients in scaled coordinates (per unit of each axis' range).
    let grad = |q: usize, i: usize| derivs[i].d[q] * span[i];
    let gf: Vec<f64> = free.iter().map(|&i| grad(0, i)).collect();
    let jac: Vec<Vec<f64>> = active
        .iter()
        .map(|(c, _)| free.iter().map(|&i| grad(*c, i)).collect())
        .collect();
    let lambda = multipliers(&gf, &jac, free.len());
    let full: Vec<f64> = (0..n).map(|i| grad(0, i)).collect();
    let stationarity_rel = stationarity(lambda.as_deref(), &gf, &jac, &full, zero);
    let qs: Vec<usize> = std::iter::once(0)
        .chain(active.iter().map(|(c, _)| *c))
        .collect();
    let unit = &local.objective_unit;

    let mut pending: Vec<Pending> = Vec::new();
    let mut out: Vec<Sensitivity> = Vec::new();
    for i in 0..n {
        let Some(side) = sides[i] else { continue };
        if b.hi[i] == b.lo[i] {
            continue;
        }
        let axis = &local.axes[i];
        let bound = local_bound(local, i, side);
        let out_sign = if side == Side::Lower { -1.0 } else { 1.0 };
        let relaxable = derivs[i].dir == out_sign;
        let status = if relaxable {
            PriceStatus::Priced
        } else {
            PriceStatus::RelaxationInfeasible
        };
        let Some(l) = &lambda else {
            out.push(not_determined(
                Kind::Bound,
                Priced::Bound(bound.item.clone()),
                bound.source.clone(),
                &axis.unit,
                axis.natural_step,
                unit,
            ));
            continue;
        };
        // μ_i per unit of x_i, then per unit of relaxation.
        let mu = derivs[i].d[0]
            + active
                .iter()
                .zip(l)
                .map(|((c, _), li)| li * derivs[i].d[*c])
                .sum::<f64>();
        let per_unit = out_sign * mu;
        // Check: move the bound by CHECK_STEP_REL of the range (outward when relaxable, else inward),
        // the free variables along the linearised active limits.
        let delta = CHECK_STEP_REL * span[i];
        let step_x = derivs[i].dir * delta;
        let rhs: Vec<f64> = active
            .iter()
            .map(|(c, _)| -grad(*c, i) * step_x / span[i])
            .collect();
        let mut point = x0.clone();
        point[i] += step_x;
        along_limits(&mut point, &jac, &rhs, &free, &span);
        let relaxation = if relaxable { delta } else { -delta };
        let axes_used: Vec<usize> = free.iter().copied().chain([i]).collect();
        pending.push(Pending {
            item: Sensitivity {
                kind: Kind::Bound,
                item: Priced::Bound(bound.item.clone()),
                source: bound.source.clone(),
                per_unit: Some(per_unit),
                unit: axis.unit.clone(),
                step: axis.natural_step,
                change: Some(per_unit * axis.natural_step),
                objective_unit: unit.clone(),
                status,
                check: None,
                discrete: None,
            },
            point,
            relaxation,
            predicted: per_unit * relaxation,
            agreement: agreement_of(&derivs, &qs, &axes_used),
        });
    }
    for (a, (_, spec)) in active.iter().enumerate() {
        let scale = spec.limit.abs().max(f64::MIN_POSITIVE);
        let Some(l) = &lambda else {
            out.push(not_determined(
                Kind::Limit,
                Priced::Limit(spec.id),
                limit_source(spec),
                &spec.unit,
                CHECK_STEP_REL * scale,
                unit,
            ));
            continue;
        };
        // Relaxing by ε of the limit: Δf* = -λ ε, i.e. -λ/|limit| per unit of the limit.
        let per_unit = -l[a] / scale;
        let eps = CHECK_STEP_REL;
        let mut rhs = vec![0.0; active.len()];
        rhs[a] = eps;
        let mut point = x0.clone();
        along_limits(&mut point, &jac, &rhs, &free, &span);
        pending.push(Pending {
            item: limit_item(spec, per_unit, eps, scale, unit),
            point,
            relaxation: eps * scale,
            predicted: -l[a] * eps,
            agreement: agreement_of(&derivs, &qs, &free),
        });
    }
    let checks: Vec<Outcome> = pending.par_iter().map(|p| eval(&p.point)).collect();
    for (p, o) in pending.into_iter().zip(checks) {
        out.push(checked(p, &o, f0, zero, stationarity_rel));
    }
    out
}

/// What sets a priced limit: its value and unit.
fn limit_source(spec: &LimitSpec) -> Source {
    Source::Limit {
        limit: spec.limit,
        unit: spec.unit.clone(),
    }
}

/// The price of relaxing the limit `spec` by `eps` of its magnitude `scale`, at `per_unit` of
/// the objective (unit `unit`) per unit of the limit; not yet checked.
fn limit_item(spec: &LimitSpec, per_unit: f64, eps: f64, scale: f64, unit: &str) -> Sensitivity {
    Sensitivity {
        kind: Kind::Limit,
        item: Priced::Limit(spec.id),
        source: limit_source(spec),
        per_unit: Some(per_unit),
        unit: spec.unit.clone(),
        step: eps * scale,
        change: Some(per_unit * eps * scale),
        objective_unit: unit.to_string(),
        status: PriceStatus::Priced,
        check: None,
        discrete: None,
    }
}

/// The binding limits: priced constraints within the binding margin of their limit, each with its
/// index into the value vector `v0` of the outcome `base` (0 is the objective).
fn active_limits<'a>(local: &'a Local, base: &Outcome, v0: &[f64]) -> Vec<(usize, &'a LimitSpec)> {
    local
        .limits
        .iter()
        .filter_map(|l| lookup(base, l.id.as_str()).map(|c| (c + 1, l)))
        .filter(|(c, _)| v0[*c] >= -super::space::BINDING_MARGIN_REL)
        .collect()
}

/// The largest step disagreement of the quantities `qs` along the axes `axes`.
fn agreement_of(derivs: &[AxisDerivative], qs: &[usize], axes: &[usize]) -> f64 {
    axes.iter()
        .flat_map(|&i| qs.iter().map(move |&q| derivs[i].agreement[q]))
        .fold(0.0, f64::max)
}

/// `point` moved on the free axes `free` by the minimum-norm step (in scaled coordinates) that
/// changes the active limits (rows of `jac`) by `rhs` to first order.
fn along_limits(point: &mut [f64], jac: &[Vec<f64>], rhs: &[f64], free: &[usize], span: &[f64]) {
    if let Some(d) = min_norm(jac, rhs, free.len()) {
        for (k, &j) in free.iter().enumerate() {
            point[j] += d[k] * span[j];
        }
    }
}

/// Direction of each axis' differences: central (0) when free, outward (±1) where the bound may be
/// relaxed by at least the larger step, inward otherwise.
fn fd_directions(local: &Local, span: &[f64], sides: &[Option<Side>]) -> Vec<f64> {
    let b = &local.bounds;
    (0..sides.len())
        .map(|i| match sides[i] {
            None => 0.0,
            Some(side) => {
                let bound = local_bound(local, i, side);
                let value = match side {
                    Side::Lower => b.lo[i],
                    Side::Upper => b.hi[i],
                };
                let out = if side == Side::Lower { -1.0 } else { 1.0 };
                if outward_room(bound.room, side, value) >= FD_STEP_REL * span[i] {
                    out
                } else {
                    -out
                }
            }
        })
        .collect()
}

/// The points of the finite differences: `x0`, then per axis and step ([`FD_STEP_REL`] and
/// [`FD_STEP_RATIO`] of it) one point along `dirs`, or two (`+h`, `-h`) on a central axis.
fn fd_points(x0: &[f64], span: &[f64], dirs: &[f64]) -> Vec<Vec<f64>> {
    let mut points: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..x0.len() {
        for h in [FD_STEP_REL, FD_STEP_REL * FD_STEP_RATIO] {
            let h = h * span[i];
            if dirs[i] == 0.0 {
                for s in [1.0, -1.0] {
                    let mut p = x0.to_vec();
                    p[i] += s * h;
                    points.push(p);
                }
            } else {
                let mut p = x0.to_vec();
                p[i] += dirs[i] * h;
                points.push(p);
            }
        }
    }
    points
}

/// The derivatives along every axis from the outcomes at [`fd_points`] (in their order); `zero` is
/// the objective change treated as none.
fn fd_derivatives(
    outcomes: &[Outcome],
    span: &[f64],
    dirs: &[f64],
    zero: f64,
) -> Vec<AxisDerivative> {
    let n = dirs.len();
    let v0 = values(&outcomes[0]);
    let mut k = 1;
    let mut derivs: Vec<AxisDerivative> = Vec::with_capacity(n);
    for i in 0..n {
        let h1 = FD_STEP_REL * span[i];
        let h2 = h1 * FD_STEP_RATIO;
        let (d1, d2): (Vec<f64>, Vec<f64>) = if dirs[i] == 0.0 {
            let (a, bm, c, dm) = (
                values(&outcomes[k]),
                values(&outcomes[k + 1]),
                values(&outcomes[k + 2]),
                values(&outcomes[k + 3]),
            );
            k += 4;
            (
                a.iter()
                    .zip(&bm)
                    .map(|(p, m)| (p - m) / (2.0 * h1))
                    .collect(),
                c.iter()
                    .zip(&dm)
                    .map(|(p, m)| (p - m) / (2.0 * h2))
                    .collect(),
            )
        } else {
            let (a, c) = (values(&outcomes[k]), values(&outcomes[k + 1]));
            k += 2;
            (
                a.iter()
                    .zip(&v0)
                    .map(|(p, q)| (p - q) / (dirs[i] * h1))
                    .collect(),
                c.iter()
                    .zip(&v0)
                    .map(|(p, q)| (p - q) / (dirs[i] * h2))
                    .collect(),
            )
        };
        // Richardson: central differences err by O(h²), one-sided by O(h).
        let r = FD_STEP_RATIO;
        let d: Vec<f64> = d1
            .iter()
            .zip(&d2)
            .map(|(a, c)| {
                if dirs[i] == 0.0 {
                    (c - r * r * a) / (1.0 - r * r)
                } else {
                    (c - r * a) / (1.0 - r)
                }
            })
            .collect();
        let agreement = d1
            .iter()
            .zip(&d2)
            .map(|(a, c)| rel_diff(*a, *c, zero / h1))
            .collect();
        derivs.push(AxisDerivative {
            dir: dirs[i],
            d,
            agreement,
        });
    }
    derivs
}

/// Least-squares multipliers `λ` of the active limits (rows of `jac`, gradients over the free
/// axes) against the objective gradient `gf`: `(J Jᵀ) λ = -J ∇f`. `None` when there are more
/// active limits than free variables (a degenerate vertex) or the system is singular.
fn multipliers(gf: &[f64], jac: &[Vec<f64>], n_free: usize) -> Option<Vec<f64>> {
    if jac.len() > n_free {
        None
    } else if jac.is_empty() {
        Some(Vec::new())
    } else {
        let m: Vec<Vec<f64>> = jac
            .iter()
            .map(|a| jac.iter().map(|c| dot(a, c)).collect())
            .collect();
        let r: Vec<f64> = jac.iter().map(|a| -dot(a, gf)).collect();
        solve_dense(m, r)
    }
}

/// Relative stationarity residual `|∇_F f + Σ λ_a ∇_F g_a| / |∇f|` of the multipliers `l` (NaN
/// without them), against
/// the whole objective gradient `full` (bound axes included: a bound-set optimum has a large
/// gradient along its bound and none along the free axes).
fn stationarity(l: Option<&[f64]>, gf: &[f64], jac: &[Vec<f64>], full: &[f64], zero: f64) -> f64 {
    let Some(l) = l else {
        return f64::NAN;
    };
    let res: Vec<f64> = (0..gf.len())
        .map(|k| gf[k] + jac.iter().zip(l).map(|(row, li)| row[k] * li).sum::<f64>())
        .collect();
    let gnorm = dot(full, full).sqrt();
    let rnorm = dot(&res, &res).sqrt();
    if rnorm <= zero {
        0.0
    } else {
        rnorm / gnorm.max(zero)
    }
}

/// A priced item waiting for its check point's evaluation.
struct Pending {
    item: Sensitivity,
    point: Vec<f64>,
    relaxation: f64,
    predicted: f64,
    agreement: f64,
}

/// The item of `p` with its check from the outcome `o` at its check point (`f0` the objective at
/// the optimum).
fn checked(p: Pending, o: &Outcome, f0: f64, zero: f64, stationarity_rel: f64) -> Sensitivity {
    let evaluated = o.objective - f0;
    let rel_error = rel_diff(evaluated, p.predicted, zero);
    let mut item = p.item;
    item.check = Some(Check {
        step_agreement_rel: p.agreement,
        stationarity_rel,
        relaxation: p.relaxation,
        predicted_change: p.predicted,
        evaluated_change: evaluated,
        rel_error,
        passed: rel_error <= CHECK_REL_TOL
            && p.agreement <= STEP_AGREEMENT_TOL
            && stationarity_rel <= STATIONARITY_TOL,
    });
    item
}

/// An item whose price is not determined: more binding items than free variables, so the prices
/// at this vertex are not unique.
fn not_determined(
    kind: Kind,
    item: Priced,
    source: Source,
    unit: &str,
    step: f64,
    objective_unit: &str,
) -> Sensitivity {
    Sensitivity {
        kind,
        item,
        source,
        per_unit: None,
        unit: unit.to_string(),
        step,
        change: None,
        objective_unit: objective_unit.to_string(),
        status: PriceStatus::NotDetermined,
        check: None,
        discrete: None,
    }
}

fn local_bound(local: &Local, i: usize, side: Side) -> &AxisBound {
    match side {
        Side::Lower => &local.axes[i].lower,
        Side::Upper => &local.axes[i].upper,
    }
}

/// Which evaluator settings a design is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity<'a> {
    /// The search's over the listed runs only (a working set, indices of
    /// [`crate::assess::run_count`]): a lower bound of [`Fidelity::Search`], each item being the
    /// worst over fewer runs.
    Runs(&'a [usize]),
    /// The search's (comfort analysed at the simulator's own rate), every run.
    Search,
    /// The final runs' (the report's numbers).
    Final,
    /// The final runs' with the emergency stops and their constraints
    /// ([`crate::stop::evaluate`]): asked for instead of [`Fidelity::Final`] when a stop constraint
    /// priced as a limit binds, so that its price is taken like a trip constraint's.
    FinalWithStops,
}

/// The recommended design and where it sits.
#[derive(Debug, Clone, PartialEq)]
pub struct Recommended<'a> {
    /// Its design.
    pub design: &'a Design,
    /// The layout of its variables (the search's uniform one, or the corners').
    pub layout: Layout,
    /// Its variables (`[frame, jerk]` or `[frame, j1..j4]`, as `layout` says).
    pub x: &'a [f64],
    /// The box its combination was searched in.
    pub bounds: &'a Bounds,
    /// The combination's frame window.
    pub window: &'a FrameWindow,
}

/// Limits that are priced as limits (the rope rules and the static traction conditions are exact
/// frame-mass bounds and priced there; the flight-time limit is priced through the jerk bound it
/// sets when the search made it one; `no_slack` has a zero limit, so no relative relaxation).
fn priced_limits(ev: &Evaluation, flight_time_is_bound: bool) -> Vec<LimitSpec> {
    ev.constraints
        .iter()
        .filter(|c| c.evaluated)
        .filter(|c| c.name.priced_as_limit())
        .filter(|c| !(c.name == ConstraintId::FlightTime && flight_time_is_bound))
        .map(|c| LimitSpec {
            id: c.name,
            limit: c.limit,
            unit: c.unit.to_string(),
        })
        .collect()
}

/// Every sensitivity of the recommended design (module docs). `eval` evaluates one design at the
/// given fidelity (`None`: the simulation failed); `settings` are the solve's search settings, used to
/// re-optimise a neighbouring rope count.
pub fn sensitivities<E>(
    problem: &Problem,
    rec: &Recommended<'_>,
    best: &Evaluation,
    settings: &SearchSettings,
    eval: E,
) -> Vec<Sensitivity>
where
    E: Fn(&Design, Fidelity<'_>) -> Option<Evaluation> + Sync,
{
    let d = &problem.design;
    let design = rec.design;
    let unit = crate::assess::objective_unit(problem.objective).to_string();
    let balance_axis = match (d.balance, design.balance) {
        (Some([lo, hi]), Some(q)) if lo < hi && (q == lo || q == hi) => Some([lo, hi]),
        _ => None,
    };
    // The frame sits on the traction minimum, which moves with the balance ratio: along the balance
    // axis the frame follows it.
    let frame_on_traction_min = rec.bounds.lo[FRAME] > d.frame_mass[0] + 1e-9
        && on_bound(rec.bounds, rec.x, FRAME) == Some(Side::Lower);
    // The priced axes: the search's, and the balance ratio when it sits on an end of its range.
    let layout = rec.layout;
    let mut priced: Vec<DesignAxis> = layout.axes().to_vec();
    let mut x = rec.x.to_vec();
    let mut bounds = rec.bounds.clone();
    if let (Some([lo, hi]), Some(q)) = (balance_axis, design.balance) {
        priced.push(DesignAxis::Balance);
        x.push(q);
        bounds.lo.push(lo);
        bounds.hi.push(hi);
    }
    let nx = layout.len();
    let balance_at = priced.iter().position(|&a| a == DesignAxis::Balance);
    let rope = problem.rope(&design.rope);
    let design_of = |v: &[f64]| -> Design {
        let q = balance_at.map_or(design.balance, |k| Some(v[k]));
        let mut dz = design_at(layout, &design.rope, design.rope_count, q, &v[..nx]);
        if let (true, Some(q0), Some(q), Some(r)) = (
            frame_on_traction_min && balance_axis.is_some(),
            design.balance,
            q,
            rope,
        ) {
            if q != q0 {
                let tmin = |q: f64| {
                    frame_window(problem, r, design.rope_count, Some(q))
                        .traction_min_kg
                        .unwrap_or(0.0)
                };
                dz.frame_mass += tmin(q) - tmin(q0);
            }
        }
        dz
    };
    // A binding stop constraint is priced from evaluations with the stops (each about ten trips'
    // cost); otherwise the trips alone, whose constraints are the same.
    let stops_bind = best.constraints.iter().any(|c| {
        c.name.is_stop()
            && c.name.priced_as_limit()
            && c.evaluated
            && c.scaled() >= -super::space::BINDING_MARGIN_REL
    });
    let fidelity = if stops_bind {
        Fidelity::FinalWithStops
    } else {
        Fidelity::Final
    };
    let outcome = |v: &[f64]| -> Outcome {
        match eval(&design_of(v), fidelity) {
            Some(ev) => Outcome {
                objective: ev.objective,
                constraints: ev
                    .constraints
                    .iter()
                    .map(|c| (c.name.to_string(), c.scaled()))
                    .collect(),
            },
            None => Outcome {
                objective: f64::NAN,
                constraints: vec![("simulation".into(), f64::INFINITY)],
            },
        }
    };
    let flight_time_is_bound = layout
        .axes()
        .iter()
        .enumerate()
        .any(|(i, a)| a.is_jerk() && rec.bounds.lo[i] > d.jerk[0] + 1e-9);
    let axes: Vec<Axis> = priced
        .iter()
        .enumerate()
        .map(|(i, &axis)| {
            let (lower, upper) = axis.bounds_set(problem, rec.window, [bounds.lo[i], bounds.hi[i]]);
            Axis {
                axis,
                unit: axis.unit().into(),
                natural_step: axis.natural_step(),
                lower,
                upper,
            }
        })
        .collect();
    let local = Local {
        x,
        bounds,
        axes,
        limits: priced_limits(best, flight_time_is_bound),
        objective_unit: unit.clone(),
    };
    let mut out = continuous(&local, outcome);
    // The flight-time limit behind a jerk bound: its price per 1 % of the limit is the bound's price
    // times the drop of the smallest admissible jerk, dj_min/dT = 1/(dT/dj) at the bound.
    if let (true, Some(limit)) = (flight_time_is_bound, problem.limits.flight_time) {
        let extra: Vec<Sensitivity> = out
            .iter()
            .filter(|s| matches!(s.item, Priced::Bound(BoundItem::FlightTimeJerk { .. })))
            .filter_map(|s| flight_time_price(problem, design, s, limit, &unit))
            .collect();
        out.extend(extra);
    }
    out.extend(discrete(problem, rec, best, settings, &eval, &unit));
    out
}

/// The flight-time limit priced through the jerk bound it sets (see [`sensitivities`]).
fn flight_time_price(
    problem: &Problem,
    design: &Design,
    bound: &Sensitivity,
    limit: f64,
    unit: &str,
) -> Option<Sensitivity> {
    let per_jerk = bound.per_unit?;
    let j0 = design.jerks.0[0];
    let t = |j: f64| {
        crate::assess::flight_time(
            problem,
            &Design {
                jerks: crate::motion::Jerks::uniform(j),
                ..design.clone()
            },
        )
    };
    let span = (problem.design.jerk[1] - problem.design.jerk[0]).abs();
    let dt = |h: f64| Some((t(j0 + h)? - t(j0 - h)?) / (2.0 * h));
    let h1 = FD_STEP_REL * span;
    let (a, c) = (dt(h1)?, dt(h1 * FD_STEP_RATIO)?);
    let r = FD_STEP_RATIO;
    let dtdj = (c - r * r * a) / (1.0 - r * r);
    if dtdj >= 0.0 {
        return None;
    }
    // Relaxing the limit by ΔT lowers the jerk bound by ΔT/|dT/dj|.
    let per_second = per_jerk / dtdj.abs();
    let step = CHECK_STEP_REL * limit;
    let mut check = bound.check.clone();
    if let Some(k) = check.as_mut() {
        k.step_agreement_rel = k.step_agreement_rel.max(rel_diff(a, c, 0.0));
    }
    Some(Sensitivity {
        kind: Kind::Limit,
        item: Priced::Limit(ConstraintId::FlightTime),
        source: Source::FlightTimeLimit { limit, dtdj },
        per_unit: Some(per_second),
        unit: "s".into(),
        step,
        change: Some(per_second * step),
        objective_unit: unit.into(),
        status: bound.status,
        check,
        discrete: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The axes standing for the variables `x0, x1` of the closed forms (their meaning is not used).
    const X: [DesignAxis; 2] = [DesignAxis::FrameMass, DesignAxis::Jerk];

    /// Axes `x0, x1, …` with relaxable (typed) bounds `lo..hi` at `x`, and one limit `id` of value
    /// `limit` (dimensionless objective and limit).
    fn open_box(x: &[f64], lo: &[f64], hi: &[f64], id: ConstraintId, limit: f64) -> Local {
        Local {
            x: x.to_vec(),
            bounds: Bounds {
                lo: lo.to_vec(),
                hi: hi.to_vec(),
            },
            axes: (0..x.len())
                .map(|i| axis(X[i], Room::Open, Room::Open))
                .collect(),
            limits: vec![LimitSpec {
                id,
                limit,
                unit: "-".into(),
            }],
            objective_unit: "-".into(),
        }
    }

    /// The typed bound on `side` of `axis`.
    fn typed(axis: DesignAxis, side: Side) -> BoundItem {
        BoundItem::Typed {
            key: axis.key(),
            corner: axis.corner(),
            side,
        }
    }

    /// The typed bound on `side` of `axis` as a priced item.
    fn bound(axis: DesignAxis, side: Side) -> Priced {
        Priced::Bound(typed(axis, side))
    }

    fn axis(axis: DesignAxis, room_lo: Room, room_hi: Room) -> Axis {
        Axis {
            axis,
            unit: "-".into(),
            natural_step: 0.1,
            lower: AxisBound {
                item: typed(axis, Side::Lower),
                source: Source::BalanceTyped { value: 0.0 },
                room: room_lo,
            },
            upper: AxisBound {
                item: typed(axis, Side::Upper),
                source: Source::BalanceTyped { value: 0.0 },
                room: room_hi,
            },
        }
    }

    fn find(s: &[Sensitivity], item: Priced) -> &Sensitivity {
        s.iter()
            .find(|x| x.item == item)
            .unwrap_or_else(|| panic!("{item:?} in {s:?}"))
    }

    /// The outcome's entry of the constraint `id` at the scaled value `g`.
    fn g(id: ConstraintId, g: f64) -> (String, f64) {
        (id.to_string(), g)
    }

    /// min x0 + x1² s.t. g = (1 - x0 - x1)/1 <= 0 (i.e. x0 + x1 >= 1), 0 <= x <= 2.
    /// Closed form: x1 = 1/2, x0 = 1/2, λ = 1 (∇f = (1, 1) = λ (1, 1)); f* = 3/4. Relaxing the limit
    /// (x0 + x1 >= 1 - ε) changes f* by -ε: -1 per unit of the limit, -0.01 per 1 %.
    #[test]
    fn multiplier_of_a_linear_constraint_matches_the_closed_form() {
        let local = open_box(
            &[0.5, 0.5],
            &[0.0, 0.0],
            &[2.0, 2.0],
            ConstraintId::VibrationPp,
            1.0,
        );
        let s = continuous(&local, |x| Outcome {
            objective: x[0] + x[1] * x[1],
            constraints: vec![g(ConstraintId::VibrationPp, 1.0 - x[0] - x[1])],
        });
        assert_eq!(s.len(), 1);
        let l = find(&s, Priced::Limit(ConstraintId::VibrationPp));
        assert!((l.per_unit.unwrap() + 1.0).abs() < 1e-4, "{l:?}");
        assert!((l.change.unwrap() + 0.01).abs() < 1e-6, "{l:?}");
        let c = l.check.as_ref().unwrap();
        // Exact optimum of the relaxed problem: x0 = 1/2 - ε, x1 = 1/2, f = 3/4 - ε; the check point
        // (min-norm move along the limit) is x = (0.495, 0.495), f = 0.740025: -0.009975 against the
        // predicted -0.01, 0.25 % off.
        assert!(c.passed && c.rel_error < 0.01, "{c:?}");
        assert!(c.stationarity_rel < 1e-6, "{c:?}");
    }

    /// min x0 + x1² with x0 >= 1 (lower bound, active, μ = 1) and x1 >= 0.5 (active, μ = 2 x1 = 1);
    /// an inactive constraint x0 + x1 <= 10. Relaxing x0's bound by δ changes f* by -δ; x1's by -δ
    /// to first order (d(x1²)/dx1 = 1 at 0.5).
    #[test]
    fn bound_prices_match_the_closed_form() {
        let local = open_box(
            &[1.0, 0.5],
            &[1.0, 0.5],
            &[3.0, 2.0],
            ConstraintId::Acceleration,
            10.0,
        );
        let s = continuous(&local, |x| Outcome {
            objective: x[0] + x[1] * x[1],
            constraints: vec![g(ConstraintId::Acceleration, (x[0] + x[1] - 10.0) / 10.0)],
        });
        // The inactive cap is not priced.
        assert_eq!(s.len(), 2, "{s:?}");
        let b0 = find(&s, bound(X[0], Side::Lower));
        assert!((b0.per_unit.unwrap() + 1.0).abs() < 1e-4, "{b0:?}");
        let b1 = find(&s, bound(X[1], Side::Lower));
        assert!((b1.per_unit.unwrap() + 1.0).abs() < 1e-4, "{b1:?}");
        // x1's check over 1 % of its range (0.015): f changes by -0.015 + 0.015² = -0.014775.
        let c = b1.check.as_ref().unwrap();
        assert!((c.evaluated_change + 0.014775).abs() < 1e-9, "{c:?}");
        assert!(c.passed, "{c:?}");
        assert_eq!(b0.status, PriceStatus::Priced);
    }

    /// A variable within 1 % of its range from a bound is on it, and priced: the jerk 0.801 m/s³ on its
    /// 0.8 bound of a 0.8 to 1.5 range (0.14 % of the range away). min x0 with x0 >= 0.8: μ = ∂f/∂x0 = 1,
    /// so lowering the bound by δ changes f* by -δ (closed form); 2 % of the range away it is free.
    #[test]
    fn a_variable_within_one_percent_of_its_range_is_on_its_bound_and_priced() {
        let local = open_box(&[0.801], &[0.8], &[1.5], ConstraintId::Acceleration, 10.0);
        let s = continuous(&local, |x| Outcome {
            objective: x[0],
            constraints: vec![g(ConstraintId::Acceleration, (x[0] - 10.0) / 10.0)],
        });
        let b = find(&s, bound(X[0], Side::Lower));
        assert!((b.per_unit.unwrap() + 1.0).abs() < 1e-4, "{b:?}");
        let b = Bounds {
            lo: vec![0.8],
            hi: vec![1.5],
        };
        assert_eq!(on_bound(&b, &[0.801], 0), Some(Side::Lower));
        assert_eq!(on_bound(&b, &[1.5 - 0.0069], 0), Some(Side::Upper));
        assert_eq!(on_bound(&b, &[0.8 + 0.014], 0), None);
    }

    /// A bound with an active limit: min -x0 - x1 s.t. x0 <= 1 (upper bound), x0² + x1² <= 2 (limit).
    /// Optimum x = (1, 1); stationarity in x1: -1 + λ (2 x1 / 2) = 0 -> λ = 1 (scaled g = (x0²+x1²-2)/2);
    /// bound multiplier μ = ∂f/∂x0 + λ ∂g/∂x0 = -1 + 1·(2·1/2) = 0: raising x0's bound moves along the
    /// circle, where -x0 - x1 is stationary; the limit: Δf* = -λ ε = -ε per 1 of scaled relaxation.
    #[test]
    fn bound_and_limit_together_match_the_closed_form() {
        let local = open_box(
            &[1.0, 1.0],
            &[0.0, 0.0],
            &[1.0, 3.0],
            ConstraintId::VibrationA95,
            2.0,
        );
        let s = continuous(&local, |x| Outcome {
            objective: -x[0] - x[1],
            constraints: vec![g(
                ConstraintId::VibrationA95,
                (x[0] * x[0] + x[1] * x[1] - 2.0) / 2.0,
            )],
        });
        let b = find(&s, bound(X[0], Side::Upper));
        assert!(b.per_unit.unwrap().abs() < 1e-4, "{b:?}");
        let l = find(&s, Priced::Limit(ConstraintId::VibrationA95));
        // per unit of the limit: -λ/|limit| = -1/2.
        assert!((l.per_unit.unwrap() + 0.5).abs() < 1e-4, "{l:?}");
    }

    /// A physical bound (Room::Closed) is differenced inward and reported as not relaxable, with the
    /// price of tightening: f = 3 x0 at x0 = lo costs 3 per unit of raising the bound.
    #[test]
    fn a_physical_bound_is_priced_inward_and_marked() {
        let local = Local {
            x: vec![2.0],
            bounds: Bounds {
                lo: vec![2.0],
                hi: vec![4.0],
            },
            axes: vec![axis(X[0], Room::Closed, Room::Open)],
            limits: Vec::new(),
            objective_unit: "-".into(),
        };
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let s = continuous(&local, |x| {
            calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            assert!(x[0] >= 2.0, "evaluated below the physical bound: {x:?}");
            Outcome {
                objective: 3.0 * x[0],
                constraints: Vec::new(),
            }
        });
        let b = find(&s, bound(X[0], Side::Lower));
        assert_eq!(b.status, PriceStatus::RelaxationInfeasible);
        assert!((b.per_unit.unwrap() + 3.0).abs() < 1e-9, "{b:?}");
    }

    /// A kink minimum: f = x0 + max(2 (x1 - 1/2), -(x1 - 1/2)) on [0, 1]², x0 on its lower bound, x1 at
    /// the kink. The bound's price is still -1 per unit (∂f/∂x0 = 1), but the free variable has no
    /// zero gradient (central differences give 1/2 against a full gradient of (1, 1/2), residual
    /// 0.45), so the price is not confirmed.
    #[test]
    fn a_kink_minimum_is_not_confirmed() {
        let local = Local {
            x: vec![0.0, 0.5],
            bounds: Bounds {
                lo: vec![0.0, 0.0],
                hi: vec![1.0, 1.0],
            },
            axes: vec![
                axis(X[0], Room::Open, Room::Open),
                axis(X[1], Room::Open, Room::Open),
            ],
            limits: Vec::new(),
            objective_unit: "-".into(),
        };
        let s = continuous(&local, |x| Outcome {
            objective: x[0] + (2.0 * (x[1] - 0.5)).max(-(x[1] - 0.5)),
            constraints: Vec::new(),
        });
        let b = find(&s, bound(X[0], Side::Lower));
        assert!((b.per_unit.unwrap() + 1.0).abs() < 1e-9, "{b:?}");
        let c = b.check.as_ref().unwrap();
        assert!(
            (c.stationarity_rel - 0.5 / 1.25_f64.sqrt()).abs() < 1e-6,
            "{c:?}"
        );
        assert!(!c.passed, "{c:?}");
    }

    /// More binding items than free variables: not determined, not a made-up number.
    #[test]
    fn a_degenerate_vertex_is_not_determined() {
        let local = Local {
            x: vec![1.0],
            bounds: Bounds {
                lo: vec![1.0],
                hi: vec![2.0],
            },
            axes: vec![axis(X[0], Room::Open, Room::Open)],
            limits: vec![LimitSpec {
                id: ConstraintId::VibrationPp,
                limit: 1.0,
                unit: "-".into(),
            }],
            objective_unit: "-".into(),
        };
        let s = continuous(&local, |x| Outcome {
            objective: x[0],
            constraints: vec![g(ConstraintId::VibrationPp, 1.0 - x[0])],
        });
        assert!(
            s.iter().all(|i| i.status == PriceStatus::NotDetermined),
            "{s:?}"
        );
    }
}
