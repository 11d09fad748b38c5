//! Local stage: Sℓ1QP trust-region SQP with clarabel QP subproblems.
//!
//! In normalised coordinates `u`, with scaled objective `f̃ = f/f_s`, at the iterate `u` solve
//!
//! ```text
//! min_{d,s}  ½ dᵀ B d + ∇f̃ᵀ d + rho Σ s_j
//! s.t.       g_j + ∇g_jᵀ d - s_j <= -margin,   s_j >= 0,
//!            max(-Δ, -u_i) <= d_i <= min(Δ, 1 - u_i)
//! ```
//!
//! (Fletcher's Sℓ1QP; the elastic slacks keep the QP feasible when the linearisation is not).
//! `B` is a Powell-damped BFGS approximation of the Hessian of the Lagrangian
//! `f̃ + Σ λ_j g_j` (λ = the QP's multipliers); gradients are forward differences (one evaluation
//! per axis gives ∇f̃ and every ∇g_j), stepping into the box so that every evaluated point is
//! inside the bounds. A step is accepted when the actual decrease of the ℓ1 merit
//! `φ = f̃ + rho Σ max(0, g_j + margin)` is at least [`ETA`] of the model's predicted decrease;
//! the trust region grows on very good steps and shrinks on rejected ones (Nocedal & Wright,
//! *Numerical Optimization*, 2nd ed., Alg. 4.1 and §18.5 (ℓ1 merit), Powell damping §18.3).
//!
//! Why this stage is not an argmin `Solver` run by argmin's `Executor` (the global stage's
//! Nelder–Mead is): argmin 0.11's problem traits are `CostFunction`, `Gradient`, `Hessian`,
//! `Jacobian`, `Operator` and `LinearProgram`, with no constraint functions, and it has no SQP or
//! other constrained solver, so the constraints `g_j`, their forward-difference gradients and the
//! QP multipliers would pass beside the `State` rather than through it; one simulation gives the
//! objective and every constraint together, where `CostFunction::cost` returns one number; and
//! the working-set loop around this stage (`solve/stages.rs`) changes the evaluated runs between
//! restarts, which an `Executor` over one fixed problem does not model. The termination reason is
//! still a value ([`StageStatus`]), as argmin's is.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

use super::tracker::{Record, Scale, Tracker};
use super::{Evaluator, SearchSettings, Space, StageStatus};

/// Minimum ratio of actual to predicted merit decrease for accepting a step [-].
const ETA: f64 = 0.1;
/// Trust-region growth after a good step that reached the boundary of the region [-].
const GROW: f64 = 2.0;
/// Growth when the model predicted the decrease to within 10 % (the model is trustworthy
/// further out: walking along a long curved valley) [-].
const GROW_EXACT: f64 = 4.0;
/// Largest trust-region half-width, fraction of each axis' range [-].
const MAX_RADIUS: f64 = 0.5;
/// A QP step component this close to a box bound is put exactly on it (normalised units; the
/// interior-point QP solution stops ~1e-9 inside its bounds) [-].
const SNAP_TOL: f64 = 1e-7;
/// Predicted merit decrease below this fraction of (1 + |φ|) is "no progress possible" [-].
const PRED_REL_TOL: f64 = 1e-12;
/// Smallest diagonal of the initial Hessian (scaled merit per normalised unit²) [-].
const B_MIN: f64 = 1e-8;
/// Powell damping threshold [-].
const DAMPING: f64 = 0.2;
/// Merit penalty = max over iterations of RHO_FACTOR·max λ + RHO_MIN (capped at the QP's
/// elastic weight): above the multipliers, as exactness of the ℓ1 merit requires, but not so far
/// above that curvature of the constraints rejects good steps [-].
const RHO_FACTOR: f64 = 2.0;
const RHO_MIN: f64 = 0.1;
/// Nearest cached points used per unknown Hessian entry in the regression model [-].
const FIT_POINTS_PER_UNKNOWN: usize = 2;
/// Points nearer than this many finite-difference steps are left out of the regression [-].
const FIT_MIN_OFFSET: f64 = 5.0;
/// Points farther than this (normalised ∞-norm) are left out of the regression [-].
const FIT_MAX_DISTANCE: f64 = 0.25;
/// Relative singular-value cut-off of the regression [-].
const FIT_RCOND: f64 = 1e-8;
/// Smallest eigenvalue of the model Hessian relative to the largest [-].
const PD_FLOOR: f64 = 1e-4;

/// Values and forward-difference gradients at one iterate.
struct Model {
    /// Constraint values.
    g: Vec<f64>,
    /// ∇f̃ (normalised coordinates).
    df: Vec<f64>,
    /// ∇g_j (normalised coordinates), one row per constraint.
    dg: Vec<Vec<f64>>,
}

impl Model {
    /// Gradient of the Lagrangian f̃ + Σ λ_j g_j.
    fn grad_lagrangian(&self, lambda: &[f64]) -> DVector<f64> {
        let mut gl = DVector::from_column_slice(&self.df);
        for (row, &l) in self.dg.iter().zip(lambda) {
            for (k, v) in row.iter().enumerate() {
                gl[k] += l * v;
            }
        }
        gl
    }
}

/// Forward differences at `u` (record `cur`); `None` when a value is not finite or the
/// constraint list changes (the model cannot be built).
fn build_model<E: Evaluator + ?Sized>(
    tr: &Tracker<'_, E>,
    space: &Space,
    u: &[f64],
    cur: &Record,
    h: f64,
    scale: Scale,
) -> Option<Model> {
    let m = u.len();
    let f0 = cur.outcome.objective / scale.f_scale;
    let g0: Vec<f64> = cur.outcome.constraints.iter().map(|(_, g)| *g).collect();
    if !f0.is_finite() || g0.iter().any(|g| !g.is_finite()) {
        return None;
    }
    let mut xs = Vec::with_capacity(m);
    for i in 0..m {
        let mut v = u.to_vec();
        v[i] += if u[i] + h <= 1.0 { h } else { -h };
        xs.push(space.to_x(&v));
    }
    let ids = tr.eval_batch(&xs);
    let mut df = vec![0.0; m];
    let mut dg = vec![vec![0.0; m]; g0.len()];
    for (i, (x, id)) in xs.iter().zip(ids).enumerate() {
        let r = tr.get(id?);
        // The step actually taken after mapping and clamping (exact in the box).
        let step = space.to_u(x)[i] - u[i];
        if step == 0.0 || r.outcome.constraints.len() != g0.len() {
            return None;
        }
        let f1 = r.outcome.objective / scale.f_scale;
        df[i] = (f1 - f0) / step;
        for (j, ((name, g1), (name0, _))) in r
            .outcome
            .constraints
            .iter()
            .zip(&cur.outcome.constraints)
            .enumerate()
        {
            if name != name0 {
                return None;
            }
            dg[j][i] = (g1 - g0[j]) / step;
        }
    }
    let finite = df.iter().chain(dg.iter().flatten()).all(|v| v.is_finite());
    finite.then_some(Model { g: g0, df, dg })
}

/// ℓ1 merit `f/f_scale + rho Σ max(0, g + margin)` of a record, +inf when not finite.
fn merit(r: &Record, f_scale: f64, rho: f64, margin: f64) -> f64 {
    let f = r.outcome.objective / f_scale;
    let v: f64 = r
        .outcome
        .constraints
        .iter()
        .map(|(_, g)| (g + margin).max(0.0))
        .sum();
    let phi = f + rho * v;
    if phi.is_finite() {
        phi
    } else {
        f64::INFINITY
    }
}

/// Solution of one QP subproblem.
struct QpStep {
    d: Vec<f64>,
    lambda: Vec<f64>,
}

/// Solve the Sℓ1QP subproblem with clarabel; `None` if clarabel does not report a solution.
fn solve_qp(
    b: &DMatrix<f64>,
    model: &Model,
    u: &[f64],
    delta: f64,
    rho: f64,
    margin: f64,
) -> Option<QpStep> {
    let m = u.len();
    let p = model.g.len();
    let nv = m + p;
    // P: upper triangle of B, zero for the slacks.
    let mut pd = vec![vec![0.0; nv]; nv];
    for i in 0..m {
        for j in i..m {
            pd[i][j] = b[(i, j)];
        }
    }
    let mut q = model.df.clone();
    q.extend(std::iter::repeat_n(rho, p));
    // Rows of A z <= rhs.
    let mut a: Vec<Vec<f64>> = Vec::with_capacity(2 * p + 2 * m);
    let mut rhs = Vec::with_capacity(2 * p + 2 * m);
    for j in 0..p {
        let mut row = model.dg[j].clone();
        row.extend((0..p).map(|k| if k == j { -1.0 } else { 0.0 }));
        a.push(row);
        rhs.push(-model.g[j] - margin);
    }
    for j in 0..p {
        let mut row = vec![0.0; nv];
        row[m + j] = -1.0;
        a.push(row);
        rhs.push(0.0);
    }
    let ub: Vec<f64> = u.iter().map(|&ui| delta.min(1.0 - ui)).collect();
    let lb: Vec<f64> = u.iter().map(|&ui| delta.min(ui)).collect();
    for i in 0..m {
        let mut row = vec![0.0; nv];
        row[i] = 1.0;
        a.push(row);
        rhs.push(ub[i]);
        let mut row = vec![0.0; nv];
        row[i] = -1.0;
        a.push(row);
        rhs.push(lb[i]);
    }
    let p_mat = CscMatrix::from(&pd);
    let a_mat = CscMatrix::from(&a);
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(a.len())];
    let settings = DefaultSettings::<f64> {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let mut d: Vec<f64> = solver.solution.x[..m].to_vec();
    for i in 0..m {
        // Clamp to the box and snap onto exact box bounds.
        d[i] = d[i].clamp(-lb[i], ub[i]);
        if (1.0 - u[i]) <= delta && (ub[i] - d[i]) < SNAP_TOL {
            d[i] = ub[i];
        }
        if u[i] <= delta && (d[i] + lb[i]) < SNAP_TOL {
            d[i] = -lb[i];
        }
    }
    let lambda = solver.solution.z[..p].iter().map(|z| z.max(0.0)).collect();
    d.iter()
        .all(|v| v.is_finite())
        .then_some(QpStep { d, lambda })
}

/// Powell-damped BFGS update of `b` with step `s` and gradient change `y`.
fn bfgs_update(b: &mut DMatrix<f64>, s: &DVector<f64>, y: &DVector<f64>) {
    let bs = &*b * s;
    let sbs = s.dot(&bs);
    if !(sbs > 0.0 && sbs.is_finite()) {
        return;
    }
    let sy = s.dot(y);
    let theta = if sy >= DAMPING * sbs {
        1.0
    } else {
        (1.0 - DAMPING) * sbs / (sbs - sy)
    };
    let r = y * theta + &bs * (1.0 - theta);
    let sr = s.dot(&r);
    if !(sr > 0.0 && sr.is_finite()) {
        return;
    }
    let updated = &*b - (&bs * bs.transpose()) / sbs + (&r * r.transpose()) / sr;
    if updated.iter().all(|v| v.is_finite()) {
        *b = updated;
    }
}

/// Regression Hessians of f̃ and of every g at `u` from cached points near it (model-based
/// trust region): with the forward-difference gradient fixed, solve the least-squares problem
/// `v(u+s) - v(u) - ∇vᵀs ≈ ½ sᵀ H s` for the m(m+1)/2 entries of each symmetric H over the
/// [`FIT_POINTS_PER_UNKNOWN`]·m(m+1)/2 nearest records with ‖s‖∞ >= [`FIT_MIN_OFFSET`]·fd_step
/// (nearer points carry only the gradient's own rounding). `None` when there are too few points
/// or they do not determine H (rank-deficient design).
fn fit_hessians<E: Evaluator + ?Sized>(
    tr: &Tracker<'_, E>,
    space: &Space,
    u: &[f64],
    md: &Model,
    f_scale: f64,
    f0: f64,
    fd_step: f64,
) -> Option<(DMatrix<f64>, Vec<DMatrix<f64>>)> {
    let m = u.len();
    let nq = m * (m + 1) / 2;
    let want = FIT_POINTS_PER_UNKNOWN * nq;
    let p = md.g.len();
    let mut near: Vec<(f64, Vec<f64>, f64, Vec<f64>)> = tr.with_records(|records| {
        records
            .iter()
            .filter_map(|r| {
                let s: Vec<f64> = space.to_u(&r.x).iter().zip(u).map(|(a, b)| a - b).collect();
                let dist = s.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
                let f = r.outcome.objective / f_scale;
                let g: Vec<f64> = r.outcome.constraints.iter().map(|(_, g)| *g).collect();
                (dist >= FIT_MIN_OFFSET * fd_step
                    && dist <= FIT_MAX_DISTANCE
                    && f.is_finite()
                    && g.len() == p
                    && g.iter().all(|v| v.is_finite()))
                .then_some((dist, s, f, g))
            })
            .collect()
    });
    if near.len() < nq + 1 {
        return None;
    }
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    near.truncate(want);
    let rows = near.len();
    let mut a = DMatrix::zeros(rows, nq);
    let mut rhs = DMatrix::zeros(rows, 1 + p);
    for (k, (_, s, f, g)) in near.iter().enumerate() {
        let mut col = 0;
        for i in 0..m {
            for j in i..m {
                a[(k, col)] = if i == j {
                    0.5 * s[i] * s[i]
                } else {
                    s[i] * s[j]
                };
                col += 1;
            }
        }
        let lin = |grad: &[f64]| grad.iter().zip(s).map(|(x, y)| x * y).sum::<f64>();
        rhs[(k, 0)] = f - f0 - lin(&md.df);
        for j in 0..p {
            rhs[(k, 1 + j)] = g[j] - md.g[j] - lin(&md.dg[j]);
        }
    }
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    if smax.is_nan() || smax <= 0.0 || svd.singular_values.min() < FIT_RCOND * smax {
        return None;
    }
    let coef = svd.solve(&rhs, FIT_RCOND * smax).ok()?;
    let unpack = |c: usize| {
        let mut h = DMatrix::zeros(m, m);
        let mut col = 0;
        for i in 0..m {
            for j in i..m {
                h[(i, j)] = coef[(col, c)];
                h[(j, i)] = coef[(col, c)];
                col += 1;
            }
        }
        h
    };
    let hf = unpack(0);
    let hg: Vec<DMatrix<f64>> = (0..p).map(|j| unpack(1 + j)).collect();
    let finite = hf.iter().chain(hg.iter().flatten()).all(|v| v.is_finite());
    finite.then_some((hf, hg))
}

/// Symmetric positive-definite version of `h`: eigenvalues replaced by their magnitudes,
/// floored at [`PD_FLOOR`] of the largest (and at [`B_MIN`]).
fn make_pd(h: &DMatrix<f64>) -> DMatrix<f64> {
    let sym = (h + h.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    let top = eig.eigenvalues.amax();
    let floor = (PD_FLOOR * top).max(B_MIN);
    let vals = eig.eigenvalues.map(|l| l.abs().max(floor));
    &eig.eigenvectors * DMatrix::from_diagonal(&vals) * eig.eigenvectors.transpose()
}

/// The decrease of the ℓ1 merit model `f + ½ dᵀ B d + ρ Σ max(0, g + margin + ∇gᵀd)` along the
/// step `d` (scaled units).
fn model_decrease(md: &Model, bm: &DMatrix<f64>, d: &DVector<f64>, rho_m: f64, margin: f64) -> f64 {
    let lin_viol = |g: &[f64], d: &DVector<f64>| -> f64 {
        g.iter()
            .zip(&md.dg)
            .map(|(g, row)| {
                let slope: f64 = row.iter().zip(d.iter()).map(|(a, c)| a * c).sum();
                (g + margin + slope).max(0.0)
            })
            .sum()
    };
    -(DVector::from_column_slice(&md.df).dot(d)) - 0.5 * d.dot(&(bm * d))
        + rho_m * (lin_viol(&md.g, &DVector::zeros(d.len())) - lin_viol(&md.g, d))
}

/// The model of the second-order correction: the constraints at the trial point `u + d`
/// (`g_trial`) less their linear change, `g_j(u + d) - ∇g_jᵀd`, with the step's gradients; `None`
/// when the trial point's constraints are missing or not finite.
fn soc_model(md: &Model, g_trial: &[f64], d: &DVector<f64>) -> Option<Model> {
    (g_trial.len() == md.g.len() && g_trial.iter().all(|g| g.is_finite())).then(|| Model {
        g: g_trial
            .iter()
            .zip(&md.dg)
            .map(|(gt, row)| gt - row.iter().zip(d.iter()).map(|(a, c)| a * c).sum::<f64>())
            .collect(),
        df: md.df.clone(),
        dg: md.dg.clone(),
    })
}

/// Run the local stage from the tracker's best point, under its current limit.
pub(crate) fn run<E: Evaluator + ?Sized>(
    tr: &Tracker<'_, E>,
    space: &Space,
    settings: &SearchSettings,
    scale: Scale,
) -> StageStatus {
    let Some(start) = tr.best() else {
        return StageStatus::Infeasible;
    };
    if settings.local_iterations == 0 {
        return if tr.get(start).feasible {
            StageStatus::Skipped
        } else {
            StageStatus::Infeasible
        };
    }
    let m = space.dims();
    let margin = settings.constraint_margin;
    let mut cur = tr.get(start);
    let mut u = space.to_u(&cur.x);
    let mut model: Option<Model> = None;
    let mut prev: Option<(Vec<f64>, Model)> = None;
    let mut b: Option<DMatrix<f64>> = None;
    let mut lambda: Vec<f64> = Vec::new();
    let mut delta = settings.trust_radius;
    let mut converged = false;
    let mut rho_m = RHO_MIN;

    for _ in 0..settings.local_iterations {
        if model.is_none() {
            if tr.remaining() < m + 1 {
                break;
            }
            let Some(new) = build_model(tr, space, &u, &cur, settings.fd_step, scale) else {
                break;
            };
            if let (Some((u_prev, old)), Some(bm)) = (&prev, b.as_mut()) {
                let s = DVector::from_iterator(m, u.iter().zip(u_prev).map(|(a, c)| a - c));
                let y = new.grad_lagrangian(&lambda) - old.grad_lagrangian(&lambda);
                bfgs_update(bm, &s, &y);
            }
            model = Some(new);
        }
        let Some(md) = model.as_ref() else { break };
        let bfgs = b.get_or_insert_with(|| {
            let norm = md.df.iter().map(|v| v * v).sum::<f64>().sqrt();
            DMatrix::identity(m, m) * (norm / delta).max(B_MIN)
        });
        // Model Hessian: regression on nearby cached points when they determine it, else BFGS.
        let f0 = cur.outcome.objective / scale.f_scale;
        let fitted =
            fit_hessians(tr, space, &u, md, scale.f_scale, f0, settings.fd_step).map(|(hf, hg)| {
                let mut h = hf;
                for (l, hj) in lambda.iter().zip(&hg) {
                    h += hj * *l;
                }
                make_pd(&h)
            });
        let bm = fitted.as_ref().unwrap_or(bfgs);
        let Some(qp) = solve_qp(bm, md, &u, delta, scale.rho, margin) else {
            break;
        };
        lambda = qp.lambda;
        // Merit penalty: above the multipliers (exactness), never above the QP's elastic weight.
        let lam_max = lambda.iter().fold(0.0_f64, |a, &b| a.max(b));
        rho_m = rho_m.max(RHO_FACTOR * lam_max + RHO_MIN).min(scale.rho);
        let d = DVector::from_column_slice(&qp.d);
        let step = d.amax();
        let phi0 = merit(&cur, scale.f_scale, rho_m, margin);
        let model_decrease = model_decrease(md, bm, &d, rho_m, margin);
        // A short step still has to be taken when it restores feasibility.
        if (step < settings.tol && cur.feasible)
            || model_decrease <= PRED_REL_TOL * (1.0 + phi0.abs())
        {
            converged = true;
            break;
        }
        let u_new: Vec<f64> = u.iter().zip(d.iter()).map(|(a, c)| a + c).collect();
        let Some(i) = tr.eval_one(&space.to_x(&u_new)) else {
            break;
        };
        let mut rec = tr.get(i);
        let mut phi1 = merit(&rec, scale.f_scale, rho_m, margin);
        let mut ratio = (phi0 - phi1) / model_decrease;
        let mut taken = step;
        if !(phi1.is_finite() && ratio >= ETA) && tr.remaining() > 0 {
            // Second-order correction (Nocedal & Wright §15.6, Fletcher's Sℓ1QP): re-solve with
            // the constraints' curvature at the trial point folded into the constant term,
            // g_j(u + d) - ∇g_jᵀd, to step onto the curved boundary (avoids the Maratos effect).
            let g_trial: Vec<f64> = rec.outcome.constraints.iter().map(|(_, g)| *g).collect();
            let soc = soc_model(md, &g_trial, &d)
                .and_then(|sm| solve_qp(bm, &sm, &u, delta, scale.rho, margin));
            if let Some(soc) = soc {
                let u_soc: Vec<f64> = u.iter().zip(&soc.d).map(|(a, c)| a + c).collect();
                if let Some(j) = tr.eval_one(&space.to_x(&u_soc)) {
                    let rec2 = tr.get(j);
                    let phi2 = merit(&rec2, scale.f_scale, rho_m, margin);
                    let ratio2 = (phi0 - phi2) / model_decrease;
                    if phi2.is_finite() && ratio2 >= ETA {
                        rec = rec2;
                        phi1 = phi2;
                        ratio = ratio2;
                        taken = soc.d.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
                    }
                }
            }
        }
        if phi1.is_finite() && ratio >= ETA {
            if ratio > 0.75 && step >= 0.9 * delta {
                let grow = if (ratio - 1.0).abs() < 0.1 {
                    GROW_EXACT
                } else {
                    GROW
                };
                delta = (grow * delta).min(MAX_RADIUS);
            }
            prev = model.take().map(|md| (u.clone(), md));
            u = space.to_u(&rec.x);
            cur = rec;
            if taken < settings.tol && cur.feasible {
                converged = true;
                break;
            }
        } else {
            delta = 0.5 * step;
            if delta < settings.tol {
                converged = true;
                break;
            }
        }
    }

    if !tr.best().is_some_and(|i| tr.get(i).feasible) {
        StageStatus::Infeasible
    } else if converged {
        StageStatus::Converged
    } else {
        StageStatus::IterationLimit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qp_step_matches_closed_form_projection() {
        // min ½|d|² + qᵀd with q = (-1, -1), s.t. d1 + d2 <= 0.5 - g... Set g = -0.5, margin 0,
        // ∇g = (1, 1): d1 + d2 <= 0.5. Unconstrained minimiser d = (1, 1) violates it; the KKT
        // solution is d = (0.25, 0.25) with multiplier λ = 0.75 (from d = -q - λ∇g).
        let model = Model {
            g: vec![-0.5],
            df: vec![-1.0, -1.0],
            dg: vec![vec![1.0, 1.0]],
        };
        let b = DMatrix::identity(2, 2);
        let qp = solve_qp(&b, &model, &[0.5, 0.5], 0.4, 100.0, 0.0).unwrap();
        // Clarabel's default tolerances are ~1e-8; 1e-6 leaves room.
        assert!((qp.d[0] - 0.25).abs() < 1e-6 && (qp.d[1] - 0.25).abs() < 1e-6);
        assert!((qp.lambda[0] - 0.75).abs() < 1e-6);
    }

    #[test]
    fn qp_respects_box_and_snaps_onto_it() {
        // Unconstrained minimiser d = (1, 0) but u1 = 0.9, so the box allows d1 <= 0.1 exactly.
        let model = Model {
            g: vec![],
            df: vec![-1.0, 0.0],
            dg: vec![],
        };
        let b = DMatrix::identity(2, 2);
        let qp = solve_qp(&b, &model, &[0.9, 0.5], 0.5, 100.0, 0.0).unwrap();
        assert_eq!(qp.d[0], 1.0 - 0.9);
        assert!(qp.d[1].abs() < 1e-7);
    }

    #[test]
    fn damped_bfgs_keeps_the_hessian_positive_definite() {
        // With negative curvature (sᵀy < 0) Powell damping must still give a PD update.
        let mut b = DMatrix::identity(2, 2);
        let s = DVector::from_vec(vec![1.0, 0.0]);
        let y = DVector::from_vec(vec![-1.0, 0.5]);
        bfgs_update(&mut b, &s, &y);
        let eig = b.clone().symmetric_eigen().eigenvalues;
        assert!(eig.iter().all(|&e| e > 0.0), "{eig}");
        // Secant equation holds for the damped y: B s = r with r = θy + (1-θ)Bs, θ = 0.8/2 = 0.4.
        let r = &y * 0.4 + &s * 0.6;
        assert!((&b * &s - r).amax() < 1e-12);
    }
}
