//! Generalised-α time integration (Chung & Hulbert 1993) of `M(t) q̈ + C(t) q̇ + K(t) q = f(t)`.
//!
//! # α convention
//!
//! Chung–Hulbert's convention: a quantity "at `n+1−α`" is `x_{n+1−α} = (1 − α) x_{n+1} + α x_n`, i.e.
//! `α` weights the *old* step. From the spectral radius at infinite frequency `rho_inf ∈ [0, 1]`:
//!
//! ```text
//! alpha_m = (2 rho_inf − 1) / (rho_inf + 1),   alpha_f = rho_inf / (rho_inf + 1),
//! gamma   = 1/2 − alpha_m + alpha_f,           beta    = (1 − alpha_m + alpha_f)² / 4.
//! ```
//!
//! `rho_inf = 1` gives `alpha_m = alpha_f = 1/2`, the trapezoidal rule (no numerical damping);
//! Newmark's average-acceleration rule is `alpha_m = alpha_f = 0, gamma = 1/2, beta = 1/4` and HHT-α is
//! `alpha_m = 0, alpha_f = α ∈ [0, 1/3], gamma = 1/2 + α, beta = (1 + α)²/4` ([`GenAlpha::newmark`],
//! [`GenAlpha::hht`]).
//!
//! # Time-varying matrices
//!
//! Because `M, C, K, f` change every step, the scheme is used in the form of Arnold & Brüls (2007,
//! "Convergence of the generalized-α scheme for constrained mechanical systems", Multibody Syst. Dyn.
//! 18): the equation of motion holds exactly at every `t_{n+1}` with the true acceleration `q̈_{n+1}`,
//! and an auxiliary acceleration-like vector `α_acc` carries the α-weighting:
//!
//! ```text
//! M_{n+1} q̈_{n+1} + C_{n+1} q̇_{n+1} + K_{n+1} q_{n+1} = f_{n+1}
//! (1 − alpha_m) α_acc_{n+1} + alpha_m α_acc_n = (1 − alpha_f) q̈_{n+1} + alpha_f q̈_n
//! q_{n+1} = q_n + h q̇_n + h² [ (1/2 − beta) α_acc_n + beta α_acc_{n+1} ]
//! q̇_{n+1} = q̇_n + h [ (1 − gamma) α_acc_n + gamma α_acc_{n+1} ]
//! ```
//!
//! For constant matrices this produces exactly the Chung–Hulbert sequence `q_n, q̇_n` (multiply the
//! equations at `n` and `n+1` by `alpha_f`, `1 − alpha_f` and add); it stays second-order accurate for
//! time-varying coefficients and gives the car acceleration `q̈_1` consistent with the equation at every
//! output time. Each step solves one dense non-symmetric system
//! `(M + h gamma c C + h² beta c K) q̈_{n+1} = f − C q̇* − K q*`, `c = (1 − alpha_f)/(1 − alpha_m)`, by
//! Gaussian elimination with partial pivoting on preallocated buffers; the effective matrix is a
//! scalar-weighted sum of the constant Galerkin arrays (no allocation, no quadrature in the loop).

// Index loops mirror the matrix formulas (j: row / weighting function, i: column / trial function).
#![allow(clippy::needless_range_loop)]

use super::assembly::{solve_in_place, Galerkin, SpanState};
use super::RopeSystem;
use crate::problem::G;

/// Generalised-α parameters (Chung–Hulbert convention, see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenAlpha {
    /// `alpha_m` (weight of the old step in the inertia term) [-].
    pub alpha_m: f64,
    /// `alpha_f` (weight of the old step in the internal and external forces) [-].
    pub alpha_f: f64,
    /// Newmark `gamma` [-].
    pub gamma: f64,
    /// Newmark `beta` [-].
    pub beta: f64,
}

impl GenAlpha {
    /// Chung–Hulbert's optimal parameters for spectral radius `rho_inf ∈ [0, 1]` at infinite frequency
    /// (second order, unconditionally stable, maximal high-frequency damping for the given low-frequency
    /// damping). `None` outside `[0, 1]`.
    pub fn chung_hulbert(rho_inf: f64) -> Option<GenAlpha> {
        if !(0.0..=1.0).contains(&rho_inf) {
            return None;
        }
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        Some(GenAlpha {
            alpha_m,
            alpha_f,
            gamma,
            beta,
        })
    }

    /// Newmark's average-acceleration (trapezoidal) rule: `alpha_m = alpha_f = 0, gamma = 1/2, beta = 1/4`.
    pub fn newmark() -> GenAlpha {
        GenAlpha {
            alpha_m: 0.0,
            alpha_f: 0.0,
            gamma: 0.5,
            beta: 0.25,
        }
    }

    /// HHT-α with `alpha ∈ [0, 1/3]` in this (Chung–Hulbert) sign convention: `alpha_m = 0,
    /// alpha_f = alpha, gamma = 1/2 + alpha, beta = (1 + alpha)²/4`. `None` outside the range.
    pub fn hht(alpha: f64) -> Option<GenAlpha> {
        if !(0.0..=1.0 / 3.0).contains(&alpha) {
            return None;
        }
        Some(GenAlpha {
            alpha_m: 0.0,
            alpha_f: alpha,
            gamma: 0.5 + alpha,
            beta: 0.25 * (1.0 + alpha).powi(2),
        })
    }
}

/// True when the running CPU has AVX2 and FMA.
fn cpu_has_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Why a step failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepFailure {
    /// The effective matrix had a vanishing or non-finite pivot.
    Singular,
    /// The solution contained NaN or infinity.
    NonFinite,
}

/// The integrator state and its preallocated work buffers for one rope system and `N` modes.
#[derive(Debug, Clone)]
pub struct Integrator {
    /// The per-rope system.
    sys: RopeSystem,
    /// Constant Galerkin arrays.
    g: Galerkin,
    /// Scheme parameters.
    p: GenAlpha,
    /// Time step `h` \[s\].
    h: f64,
    /// Generalised coordinates `q` \[m\].
    q: Vec<f64>,
    /// `q̇` [m/s].
    qd: Vec<f64>,
    /// `q̈` [m/s²].
    qdd: Vec<f64>,
    /// Auxiliary α-acceleration [m/s²].
    acc: Vec<f64>,
    /// Effective matrix buffer (`N × N`).
    jeff: Vec<f64>,
    /// Right-hand side / solution buffer.
    rhs: Vec<f64>,
    /// Predicted displacement `q*` \[m\].
    dpred: Vec<f64>,
    /// Predicted velocity `q̇*` [m/s].
    vpred: Vec<f64>,
    /// The CPU supports AVX2 and FMA (use the vectorised kernel).
    fma: bool,
}

impl Integrator {
    /// A new integrator at `q = q̇ = q̈ = 0` (call [`Integrator::set_static`] or
    /// [`Integrator::set_state`] next). `n ≥ 1` modes, step `h > 0` \[s\].
    pub fn new(sys: &RopeSystem, n: usize, h: f64, p: GenAlpha) -> Integrator {
        let z = vec![0.0; n];
        Integrator {
            sys: sys.clone(),
            g: Galerkin::new(n),
            p,
            h,
            q: z.clone(),
            qd: z.clone(),
            qdd: z.clone(),
            acc: z.clone(),
            jeff: vec![0.0; n * n],
            rhs: z.clone(),
            dpred: z.clone(),
            vpred: z,
            fma: cpu_has_fma(),
        }
    }

    /// Number of modes `N`.
    pub fn modes(&self) -> usize {
        self.g.n
    }

    /// The constant Galerkin arrays.
    pub fn galerkin(&self) -> &Galerkin {
        &self.g
    }

    /// Generalised coordinates `q` \[m\] (`q_1` is the car's elastic displacement, x down).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// `q̇` [m/s].
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// `q̈` [m/s²] (satisfies the equation of motion at the current time).
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// Static equilibrium at span state `st`: `K q = f`, `q̇ = 0`, then `q̈` from the equation of motion
    /// (zero when `v = a = 0`). model.md §4 initial state.
    pub fn set_static(&mut self, st: SpanState) -> Result<(), StepFailure> {
        let asm = self.g.assemble(&self.sys, st);
        let mut k = asm.k;
        let mut q = asm.f;
        if !solve_in_place(self.g.n, &mut k, &mut q) {
            return Err(StepFailure::Singular);
        }
        let qd = vec![0.0; self.g.n];
        self.set_state(st, &q, &qd)
    }

    /// Set `q`, `q̇` at span state `st` and compute the consistent `q̈ = M⁻¹ (f − C q̇ − K q)`; the
    /// auxiliary acceleration starts equal to `q̈`.
    pub fn set_state(&mut self, st: SpanState, q: &[f64], qd: &[f64]) -> Result<(), StepFailure> {
        let n = self.g.n;
        let asm = self.g.assemble(&self.sys, st);
        self.q.copy_from_slice(&q[..n]);
        self.qd.copy_from_slice(&qd[..n]);
        let mut r = asm.f.clone();
        for j in 0..n {
            for i in 0..n {
                r[j] -= asm.c[j * n + i] * qd[i] + asm.k[j * n + i] * q[i];
            }
        }
        let mut m = asm.m;
        if !solve_in_place(n, &mut m, &mut r) {
            return Err(StepFailure::Singular);
        }
        if r.iter().any(|x| !x.is_finite()) {
            return Err(StepFailure::NonFinite);
        }
        self.qdd.copy_from_slice(&r);
        self.acc.copy_from_slice(&r);
        Ok(())
    }

    /// Advance one step `h` to the new span state `st` (kinematics at `t_{n+1}`). No allocation.
    #[inline]
    pub fn step(&mut self, st: SpanState) -> Result<(), StepFailure> {
        let buf = Buffers {
            q: &mut self.q,
            qd: &mut self.qd,
            qdd: &mut self.qdd,
            acc: &mut self.acc,
            jeff: &mut self.jeff,
            rhs: &mut self.rhs,
            dpred: &mut self.dpred,
            vpred: &mut self.vpred,
        };
        #[cfg(target_arch = "x86_64")]
        if self.fma {
            // SAFETY: `self.fma` is set only when the running CPU reports AVX2 and FMA.
            return unsafe { step_fma(&self.g, &self.sys, &self.p, self.h, st, buf) };
        }
        step_dispatch(&self.g, &self.sys, &self.p, self.h, st, buf)
    }

    /// Rope tension at the sheave `N(0, t)` \[N\] for the current state at span state `st`:
    /// `(EA / l) [ p·q + eta (p·q̇ − (v / l) p·q) ]` with `p_i = φ_i'(0)` (see the module doc of
    /// [`crate::sim`] for the derivation).
    pub fn sheave_tension(&self, st: SpanState) -> f64 {
        sheave_tension(&self.g, &self.sys, st, &self.q, &self.qd)
    }

    /// Rope tension at the car `N(l, t)` \[N\] from the car condition of model.md §3:
    /// `m_e (g − a − q̈_1) + F − c_car q̇_1`.
    pub fn car_tension(&self, st: SpanState) -> f64 {
        car_tension(&self.sys, st, &self.qd, &self.qdd)
    }
}

/// Sheave tension from the series (see [`Integrator::sheave_tension`]).
#[inline(always)]
pub(crate) fn sheave_tension(
    g: &Galerkin,
    sys: &RopeSystem,
    st: SpanState,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    let mut pq = 0.0;
    let mut pqd = 0.0;
    for i in 0..g.n {
        pq += g.dphi0[i] * q[i];
        pqd += g.dphi0[i] * qd[i];
    }
    sys.ea / st.l * (pq + sys.eta * (pqd - st.v / st.l * pq))
}

/// Car-end tension from the car condition (see [`Integrator::car_tension`]).
#[inline(always)]
pub(crate) fn car_tension(sys: &RopeSystem, st: SpanState, qd: &[f64], qdd: &[f64]) -> f64 {
    sys.m_e(st.l) * (G - st.a - qdd[0]) + sys.f - sys.c_car * qd[0]
}

/// Dispatch to a compile-time mode count for the common sizes (unrolled loops, no bounds checks).
#[inline(always)]
fn step_dispatch(
    g: &Galerkin,
    sys: &RopeSystem,
    p: &GenAlpha,
    h: f64,
    st: SpanState,
    buf: Buffers<'_>,
) -> Result<(), StepFailure> {
    match g.n {
        4 => step_kernel(4, g, sys, p, h, st, buf),
        6 => step_kernel(6, g, sys, p, h, st, buf),
        8 => step_kernel(8, g, sys, p, h, st, buf),
        10 => step_kernel(10, g, sys, p, h, st, buf),
        12 => step_kernel(12, g, sys, p, h, st, buf),
        16 => step_kernel(16, g, sys, p, h, st, buf),
        n => step_kernel(n, g, sys, p, h, st, buf),
    }
}

/// [`step_dispatch`] compiled with AVX2 + FMA (selected at run time; same arithmetic, fused
/// multiply-adds).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_fma(
    g: &Galerkin,
    sys: &RopeSystem,
    p: &GenAlpha,
    h: f64,
    st: SpanState,
    buf: Buffers<'_>,
) -> Result<(), StepFailure> {
    step_dispatch(g, sys, p, h, st, buf)
}

/// Mutable state and work buffers of one step.
pub(crate) struct Buffers<'a> {
    pub q: &'a mut [f64],
    pub qd: &'a mut [f64],
    pub qdd: &'a mut [f64],
    pub acc: &'a mut [f64],
    pub jeff: &'a mut [f64],
    pub rhs: &'a mut [f64],
    pub dpred: &'a mut [f64],
    pub vpred: &'a mut [f64],
}

/// One generalised-α step (Arnold–Brüls form, see the module doc). `n` is passed separately so that
/// callers with a compile-time `n` get fully unrolled loops after inlining.
#[inline(always)]
pub(crate) fn step_kernel(
    n: usize,
    g: &Galerkin,
    sys: &RopeSystem,
    p: &GenAlpha,
    h: f64,
    st: SpanState,
    buf: Buffers<'_>,
) -> Result<(), StepFailure> {
    let Buffers {
        q,
        qd,
        qdd,
        acc,
        jeff,
        rhs,
        dpred,
        vpred,
    } = buf;
    let (q, qd, qdd, acc) = (&mut q[..n], &mut qd[..n], &mut qdd[..n], &mut acc[..n]);
    let (rhs, dpred, vpred) = (&mut rhs[..n], &mut dpred[..n], &mut vpred[..n]);
    let jeff = &mut jeff[..n * n];
    let (ga, gb, gd, gs, ge) = (
        &g.a[..n * n],
        &g.b[..n * n],
        &g.d[..n * n],
        &g.s[..n * n],
        &g.e_mat[..n * n],
    );
    let b_vec = &g.b_vec[..n];

    let SpanState { l, v, a } = st;
    let m_e = sys.m_e(l);
    let (rho, ea, eta) = (sys.rho, sys.ea, sys.eta);

    // Scheme coefficients.
    let inv_1m = 1.0 / (1.0 - p.alpha_m);
    let cfac = (1.0 - p.alpha_f) * inv_1m;
    let gp = h * p.gamma * cfac;
    let bp = h * h * p.beta * cfac;
    let hh_half_mb = h * h * (0.5 - p.beta);
    let h_1mg = h * (1.0 - p.gamma);

    // Predictors (everything known at t_n): α_acc_{n+1} = cfac q̈_{n+1} + r_a.
    for i in 0..n {
        let r_a = (p.alpha_f * qdd[i] - p.alpha_m * acc[i]) * inv_1m;
        dpred[i] = q[i] + h * qd[i] + hh_half_mb * acc[i] + h * h * p.beta * r_a;
        vpred[i] = qd[i] + h_1mg * acc[i] + h * p.gamma * r_a;
        acc[i] = r_a; // temporarily holds r_a
    }

    // Scalar weights of model.md §4.
    let w_a = rho * l;
    let c_b = 2.0 * rho * v;
    let c_s = ea * eta / l;
    let k_b = rho * (a - 2.0 * v * v / l);
    let k_d = rho * v * v / l;
    let k_s = ea / l;
    let k_e = ea * eta * v / (l * l);

    // Effective matrix J = M + gp C + bp K. A is an arrow matrix (diagonal plus first row and column)
    // and S is diagonal (closed forms, checked in `assembly`), so only B, D, E are summed densely.
    let (j_b, j_d, j_s, j_e) = (gp * c_b + bp * k_b, bp * k_d, gp * c_s + bp * k_s, bp * k_e);
    for idx in 0..n * n {
        jeff[idx] = j_b * gb[idx] + j_d * gd[idx] + j_e * ge[idx];
    }
    for i in 0..n {
        jeff[i * n + i] += w_a * ga[i * n + i] + j_s * gs[i * n + i];
    }
    for i in 1..n {
        jeff[i] += w_a * ga[i];
        jeff[i * n] += w_a * ga[i * n];
    }
    jeff[0] += m_e + gp * sys.c_car;

    // rhs = f − C q̇* − K q*: C q̇* + K q* = B (c_b q̇* + k_b q*) + D (k_d q*) + S (c_s q̇* + k_s q*)
    //       + E (k_e q*) + e c_car q̇*_1.
    let g_a = G - a;
    for i in 0..n {
        let (dq, vq) = (dpred[i], vpred[i]);
        qdd[i] = c_b * vq + k_b * dq; // scratch: B-weighted vector (qdd is overwritten below)
        rhs[i] = w_a * g_a * b_vec[i] - gs[i * n + i] * (c_s * vq + k_s * dq);
    }
    for j in 0..n {
        let (rb, rd, re) = (
            &gb[j * n..j * n + n],
            &gd[j * n..j * n + n],
            &ge[j * n..j * n + n],
        );
        let mut acc_j = 0.0;
        for i in 0..n {
            acc_j += rb[i] * qdd[i] + (k_d * rd[i] + k_e * re[i]) * dpred[i];
        }
        rhs[j] -= acc_j;
    }
    rhs[0] += m_e * g_a + sys.f - sys.c_car * vpred[0];

    if !solve_in_place(n, jeff, rhs) {
        return Err(StepFailure::Singular);
    }
    let mut finite = true;
    for i in 0..n {
        let x = rhs[i];
        finite &= x.is_finite();
        qdd[i] = x;
        acc[i] += cfac * x;
        q[i] = dpred[i] + bp * x;
        qd[i] = vpred[i] + gp * x;
    }
    if finite {
        Ok(())
    } else {
        Err(StepFailure::NonFinite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sys() -> RopeSystem {
        RopeSystem {
            m: 390.0,
            rho: 0.58,
            ea: 6e6,
            eta: 0.0,
            rho_c: 0.0,
            travel: 108.0,
            l_top: 5.0,
            l_pit: 5.0,
            f: 0.0,
            c_car: 0.0,
        }
    }

    #[test]
    fn chung_hulbert_special_values() {
        // rho_inf = 1: alpha_m = alpha_f = 1/2, gamma = 1/2, beta = 1/4 (trapezoidal, CH 1993 eq. 25).
        let p = GenAlpha::chung_hulbert(1.0).unwrap();
        assert!((p.alpha_m - 0.5).abs() < 1e-15 && (p.alpha_f - 0.5).abs() < 1e-15);
        assert!((p.gamma - 0.5).abs() < 1e-15 && (p.beta - 0.25).abs() < 1e-15);
        // rho_inf = 0.9: alpha_m = 0.8/1.9, alpha_f = 0.9/1.9.
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        assert!((p.alpha_m - 0.8 / 1.9).abs() < 1e-15);
        assert!((p.alpha_f - 0.9 / 1.9).abs() < 1e-15);
        assert!(GenAlpha::chung_hulbert(1.1).is_none());
        assert!(GenAlpha::hht(0.5).is_none());
    }

    #[test]
    fn static_state_is_preserved_at_rest() {
        // At rest, the static solution is an equilibrium: stepping must not move it (to rounding).
        let s = sys();
        let st = SpanState::at_rest(50.0);
        let mut it = Integrator::new(&s, 8, 0.002, GenAlpha::chung_hulbert(0.9).unwrap());
        it.set_static(st).unwrap();
        let q0 = it.q().to_vec();
        for _ in 0..1000 {
            it.step(st).unwrap();
        }
        for (a, b) in q0.iter().zip(it.q()) {
            assert!((a - b).abs() < 1e-12 * q0[0].abs());
        }
        // Static car-end tension = m_e g + F; sheave tension = that + rho g l minus the O(1/N) series
        // truncation of the rope-weight term (1 − (8/π²) Σ_{odd k < N} 1/k²)/2 ≈ 2.5 % of rho g l at N=8.
        let nl = it.car_tension(st);
        assert!((nl - 390.0 * G).abs() < 1e-9 * nl);
        let n0 = it.sheave_tension(st);
        let sum: f64 = [1.0f64, 3.0, 5.0, 7.0].iter().map(|k| 1.0 / (k * k)).sum();
        let series =
            390.0 * G + 0.58 * G * 50.0 * (0.5 + 0.5 * 8.0 / std::f64::consts::PI.powi(2) * sum);
        assert!((n0 - series).abs() < 1e-9 * n0, "{n0} vs {series}");
    }

    #[test]
    fn trapezoidal_single_mode_period_matches_theory() {
        // N = 1, massless rope limit: a spring-mass with ω = √(EA/(l m_e)) (rho → 0 keeps M = m_e).
        // The trapezoidal rule (rho_inf = 1) has the exact discrete frequency Ω = (2/h) atan(ωh/2), so
        // the phase after n steps is n h Ω: check q_1 − q_static = A cos(n h Ω) to 1e-9 relative.
        let s = RopeSystem {
            rho: 1e-12,
            ..sys()
        };
        let l = 20.0;
        let h = 0.005;
        let st = SpanState::at_rest(l);
        let mut it = Integrator::new(&s, 1, h, GenAlpha::chung_hulbert(1.0).unwrap());
        it.set_static(st).unwrap();
        let qs = it.q()[0];
        let amp = 1e-3;
        it.set_state(st, &[qs + amp], &[0.0]).unwrap();
        let omega = (s.ea / (l * s.m_e(l))).sqrt();
        let big = 2.0 / h * (omega * h / 2.0).atan();
        for k in 1..=2000 {
            it.step(st).unwrap();
            let expect = amp * (k as f64 * h * big).cos();
            assert!((it.q()[0] - qs - expect).abs() < 1e-9 * amp * k as f64);
        }
    }
}
