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

/// Which compiled variant of the step kernel an [`Integrator`] runs. Both evaluate the same formulas in
/// the same order; the vectorised one fuses multiply-adds, so the two agree to rounding, not bitwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// Plain Rust for any CPU (the compiler's baseline target features, SSE2 on x86-64).
    Portable,
    /// Compiled with AVX2 and FMA; chosen at run time when the CPU reports both.
    Avx2Fma,
}

impl Kernel {
    /// The fastest kernel the running CPU supports.
    pub fn detect() -> Kernel {
        if Kernel::Avx2Fma.is_supported() {
            Kernel::Avx2Fma
        } else {
            Kernel::Portable
        }
    }

    /// True when the running CPU can execute this kernel.
    pub fn is_supported(self) -> bool {
        match self {
            Kernel::Portable => true,
            Kernel::Avx2Fma => cpu_has_fma(),
        }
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

/// Scheme coefficients that are constant for a given step `h` and [`GenAlpha`] (computed once).
#[derive(Debug, Clone, Copy)]
struct Coeffs {
    /// `alpha_f / (1 − alpha_m)`.
    af: f64,
    /// `alpha_m / (1 − alpha_m)`.
    am: f64,
    /// `c = (1 − alpha_f) / (1 − alpha_m)`.
    cfac: f64,
    /// `h gamma c` \[s\].
    gp: f64,
    /// `h² beta c` \[s²\].
    bp: f64,
    /// `h` \[s\].
    h: f64,
    /// `h² (1/2 − beta)` \[s²\].
    hh_half_mb: f64,
    /// `h (1 − gamma)` \[s\].
    h_1mg: f64,
    /// `h² beta` \[s²\].
    hhb: f64,
    /// `h gamma` \[s\].
    hg: f64,
}

impl Coeffs {
    fn new(p: &GenAlpha, h: f64) -> Coeffs {
        let inv_1m = 1.0 / (1.0 - p.alpha_m);
        let cfac = (1.0 - p.alpha_f) * inv_1m;
        Coeffs {
            af: p.alpha_f * inv_1m,
            am: p.alpha_m * inv_1m,
            cfac,
            gp: h * p.gamma * cfac,
            bp: h * h * p.beta * cfac,
            h,
            hh_half_mb: h * h * (0.5 - p.beta),
            h_1mg: h * (1.0 - p.gamma),
            hhb: h * h * p.beta,
            hg: h * p.gamma,
        }
    }
}

/// Layouts of the constant Galerkin arrays tuned for the step kernel (built once per integrator).
#[derive(Debug, Clone)]
struct Tables {
    /// `Bᵀ`, `Dᵀ`, `Eᵀ` row-major (row `i` = column `i` of the original), so that the right-hand side
    /// `Σ_i B_ji x_i` is a sum of contiguous columns scaled by `x_i` (vectorises over `j`).
    bt: Vec<f64>,
    /// `Dᵀ`.
    dt: Vec<f64>,
    /// `Eᵀ`.
    et: Vec<f64>,
    /// Diagonal of `A`.
    a_diag: Vec<f64>,
    /// First row of `A` (`A_1i`).
    a_row: Vec<f64>,
    /// First column of `A` (`A_j1`).
    a_col: Vec<f64>,
    /// Diagonal of `S` (`S` is diagonal: closed form checked in `assembly`).
    s_diag: Vec<f64>,
}

impl Tables {
    fn new(g: &Galerkin) -> Tables {
        let n = g.n;
        let tr = |m: &[f64]| {
            let mut t = vec![0.0; n * n];
            for j in 0..n {
                for i in 0..n {
                    t[i * n + j] = m[j * n + i];
                }
            }
            t
        };
        Tables {
            bt: tr(&g.b),
            dt: tr(&g.d),
            et: tr(&g.e_mat),
            a_diag: (0..n).map(|i| g.a[i * n + i]).collect(),
            a_row: g.a[..n].to_vec(),
            a_col: (0..n).map(|j| g.a[j * n]).collect(),
            s_diag: (0..n).map(|i| g.s[i * n + i]).collect(),
        }
    }
}

/// The integrator state and its preallocated work buffers for one rope system and `N` modes.
#[derive(Debug, Clone)]
pub struct Integrator {
    /// The per-rope system.
    sys: RopeSystem,
    /// Constant Galerkin arrays.
    g: Galerkin,
    /// Kernel layouts of the Galerkin arrays.
    tab: Tables,
    /// Scheme coefficients for `h` and the parameters.
    c: Coeffs,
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
    /// Scratch: three partial sums of the right-hand side and the inverse pivots (`4 N`).
    work: Vec<f64>,
    /// The kernel variant in use.
    kernel: Kernel,
}

impl Integrator {
    /// A new integrator at `q = q̇ = q̈ = 0` (call [`Integrator::set_static`] or
    /// [`Integrator::set_state`] next). `n ≥ 1` modes, step `h > 0` \[s\]. Uses [`Kernel::detect`].
    pub fn new(sys: &RopeSystem, n: usize, h: f64, p: GenAlpha) -> Integrator {
        let z = vec![0.0; n];
        let g = Galerkin::new(n);
        Integrator {
            sys: sys.clone(),
            tab: Tables::new(&g),
            g,
            c: Coeffs::new(&p, h),
            q: z.clone(),
            qd: z.clone(),
            qdd: z.clone(),
            acc: z.clone(),
            jeff: vec![0.0; n * n],
            rhs: z.clone(),
            dpred: z.clone(),
            vpred: z,
            work: vec![0.0; 4 * n],
            kernel: Kernel::detect(),
        }
    }

    /// The kernel variant in use.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Select the kernel variant (for tests and benchmarks). Returns `false`, and keeps the current
    /// one, if the running CPU does not support `k`.
    pub fn set_kernel(&mut self, k: Kernel) -> bool {
        if k.is_supported() {
            self.kernel = k;
            true
        } else {
            false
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
    #[inline]
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// `q̇` [m/s].
    #[inline]
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// `q̈` [m/s²] (satisfies the equation of motion at the current time).
    #[inline]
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
        let ctx = Ctx {
            g: &self.g,
            tab: &self.tab,
            sys: &self.sys,
            c: &self.c,
        };
        let buf = Buffers {
            q: &mut self.q,
            qd: &mut self.qd,
            qdd: &mut self.qdd,
            acc: &mut self.acc,
            jeff: &mut self.jeff,
            rhs: &mut self.rhs,
            dpred: &mut self.dpred,
            vpred: &mut self.vpred,
            work: &mut self.work,
        };
        #[cfg(target_arch = "x86_64")]
        match self.kernel {
            // SAFETY: a kernel is only ever selected after `Kernel::is_supported` confirmed the running
            // CPU has its target features (`Kernel::detect`, `Integrator::set_kernel`).
            Kernel::Avx2Fma => return unsafe { step_fma(ctx, st, buf) },
            Kernel::Portable => {}
        }
        step_dispatch::<Plain>(ctx, st, buf)
    }

    /// Rope tension at the sheave `N(0, t)` \[N\] for the current state at span state `st`:
    /// `(EA / l) [ p·q + eta (p·q̇ − (v / l) p·q) ]` with `p_i = φ_i'(0)` (see the module doc of
    /// [`crate::sim`] for the derivation).
    #[inline]
    pub fn sheave_tension(&self, st: SpanState) -> f64 {
        sheave_tension(&self.g, &self.sys, st, &self.q, &self.qd)
    }

    /// Rope tension at the car `N(l, t)` \[N\] from the car condition of model.md §3:
    /// `m_e (g − a − q̈_1) + F − c_car q̇_1`.
    #[inline]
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
    let n = g.n;
    let (p, q, qd) = (&g.dphi0[..n], &q[..n], &qd[..n]);
    let mut pq = 0.0;
    let mut pqd = 0.0;
    for i in 0..n {
        pq += p[i] * q[i];
        pqd += p[i] * qd[i];
    }
    sys.ea / st.l * (pq + sys.eta * (pqd - st.v / st.l * pq))
}

/// Car-end tension from the car condition (see [`Integrator::car_tension`]).
#[inline(always)]
pub(crate) fn car_tension(sys: &RopeSystem, st: SpanState, qd: &[f64], qdd: &[f64]) -> f64 {
    sys.m_e(st.l) * (G - st.a - qdd[0]) + sys.f - sys.c_car * qd[0]
}

/// Multiply-add `a b + c` as the kernel variant computes it: rounded twice ([`Plain`]) or fused
/// ([`Fused`], one rounding; only used inside functions compiled with the `fma` target feature, where
/// `f64::mul_add` is one instruction).
trait MulAdd {
    fn mul_add(a: f64, b: f64, c: f64) -> f64;
}

/// `a b + c` with two roundings (portable).
struct Plain;

impl MulAdd for Plain {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// Fused `a b + c` (one rounding).
#[cfg(target_arch = "x86_64")]
struct Fused;

#[cfg(target_arch = "x86_64")]
impl MulAdd for Fused {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Read-only inputs of one step.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    g: &'a Galerkin,
    tab: &'a Tables,
    sys: &'a RopeSystem,
    c: &'a Coeffs,
}

/// Dispatch to a compile-time mode count for the common sizes (unrolled loops, no bounds checks).
#[inline(always)]
fn step_dispatch<F: MulAdd>(
    ctx: Ctx<'_>,
    st: SpanState,
    buf: Buffers<'_>,
) -> Result<(), StepFailure> {
    match ctx.g.n {
        1 => step_const::<F, 1>(ctx, st, buf),
        2 => step_const::<F, 2>(ctx, st, buf),
        4 => step_const::<F, 4>(ctx, st, buf),
        6 => step_const::<F, 6>(ctx, st, buf),
        8 => step_const::<F, 8>(ctx, st, buf),
        10 => step_const::<F, 10>(ctx, st, buf),
        12 => step_const::<F, 12>(ctx, st, buf),
        16 => step_const::<F, 16>(ctx, st, buf),
        24 => step_const::<F, 24>(ctx, st, buf),
        32 => step_const::<F, 32>(ctx, st, buf),
        n => step_kernel::<F>(n, ctx, st, buf),
    }
}

/// [`step_dispatch`] compiled with AVX2 + FMA (selected at run time; same formulas, fused
/// multiply-adds).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_fma(ctx: Ctx<'_>, st: SpanState, buf: Buffers<'_>) -> Result<(), StepFailure> {
    step_dispatch::<Fused>(ctx, st, buf)
}

/// Mutable state and work buffers of one step.
struct Buffers<'a> {
    q: &'a mut [f64],
    qd: &'a mut [f64],
    qdd: &'a mut [f64],
    acc: &'a mut [f64],
    jeff: &'a mut [f64],
    rhs: &'a mut [f64],
    dpred: &'a mut [f64],
    vpred: &'a mut [f64],
    work: &'a mut [f64],
}

/// One generalised-α step (Arnold–Brüls form, see the module doc). `n` is passed separately so that
/// callers with a compile-time `n` get fully unrolled loops after inlining.
#[inline(always)]
fn step_kernel<F: MulAdd>(
    n: usize,
    ctx: Ctx<'_>,
    st: SpanState,
    buf: Buffers<'_>,
) -> Result<(), StepFailure> {
    let Ctx { g, tab, sys, c } = ctx;
    let Buffers {
        q,
        qd,
        qdd,
        acc,
        jeff,
        rhs,
        dpred,
        vpred,
        work,
    } = buf;
    let (q, qd, qdd, acc) = (&mut q[..n], &mut qd[..n], &mut qdd[..n], &mut acc[..n]);
    let (rhs, dpred, vpred) = (&mut rhs[..n], &mut dpred[..n], &mut vpred[..n]);
    let jeff = &mut jeff[..n * n];
    let (work_b, rest) = work[..4 * n].split_at_mut(n);
    let (work_d, rest) = rest.split_at_mut(n);
    let (work_e, invd) = rest.split_at_mut(n);
    let (gb, gd, ge) = (&g.b[..n * n], &g.d[..n * n], &g.e_mat[..n * n]);
    let (bt, dt, et) = (&tab.bt[..n * n], &tab.dt[..n * n], &tab.et[..n * n]);
    let (a_diag, a_row, a_col) = (&tab.a_diag[..n], &tab.a_row[..n], &tab.a_col[..n]);
    let s_diag = &tab.s_diag[..n];
    let b_vec = &g.b_vec[..n];

    let SpanState { l, v, a } = st;
    let m_e = sys.m_e(l);
    let (rho, ea, eta) = (sys.rho, sys.ea, sys.eta);

    // Predictors (everything known at t_n): α_acc_{n+1} = cfac q̈_{n+1} + r_a.
    for i in 0..n {
        let r_a = F::mul_add(c.af, qdd[i], -c.am * acc[i]);
        let d = F::mul_add(c.h, qd[i], q[i]);
        dpred[i] = F::mul_add(c.hhb, r_a, F::mul_add(c.hh_half_mb, acc[i], d));
        vpred[i] = F::mul_add(c.hg, r_a, F::mul_add(c.h_1mg, acc[i], qd[i]));
        acc[i] = r_a; // temporarily holds r_a
    }

    // Scalar weights of model.md §4 (one division per step).
    let inv_l = 1.0 / l;
    let v_l = v * inv_l;
    let w_a = rho * l;
    let c_b = 2.0 * rho * v;
    let k_s = ea * inv_l;
    let c_s = k_s * eta;
    let k_b = rho * (a - 2.0 * v * v_l);
    let k_d = rho * v * v_l;
    let k_e = c_s * v_l;

    // Effective matrix J = M + gp C + bp K. A is an arrow matrix (diagonal plus first row and column)
    // and S is diagonal (closed forms, checked in `assembly`), so only B, D, E are summed densely.
    let (gp, bp) = (c.gp, c.bp);
    let (j_b, j_d, j_s, j_e) = (gp * c_b + bp * k_b, bp * k_d, gp * c_s + bp * k_s, bp * k_e);
    for idx in 0..n * n {
        jeff[idx] = F::mul_add(j_e, ge[idx], F::mul_add(j_d, gd[idx], j_b * gb[idx]));
    }
    for i in 0..n {
        jeff[i * n + i] += F::mul_add(w_a, a_diag[i], j_s * s_diag[i]);
    }
    for i in 1..n {
        jeff[i] = F::mul_add(w_a, a_row[i], jeff[i]);
        jeff[i * n] = F::mul_add(w_a, a_col[i], jeff[i * n]);
    }
    jeff[0] += m_e + gp * sys.c_car;

    // rhs = f − C q̇* − K q*: C q̇* + K q* = B (c_b q̇* + k_b q*) + D (k_d q*) + S (c_s q̇* + k_s q*)
    //       + E (k_e q*) + e c_car q̇*_1. The three dense products are accumulated column by column
    //       (contiguous columns of Bᵀ, Dᵀ, Eᵀ) in three independent sums.
    work_b.fill(0.0);
    work_d.fill(0.0);
    work_e.fill(0.0);
    for i in 0..n {
        let (dq, vq) = (dpred[i], vpred[i]);
        let (xb, xd, xe) = (F::mul_add(c_b, vq, k_b * dq), k_d * dq, k_e * dq);
        let (cb, cd, ce) = (
            &bt[i * n..i * n + n],
            &dt[i * n..i * n + n],
            &et[i * n..i * n + n],
        );
        for j in 0..n {
            work_b[j] = F::mul_add(cb[j], xb, work_b[j]);
            work_d[j] = F::mul_add(cd[j], xd, work_d[j]);
            work_e[j] = F::mul_add(ce[j], xe, work_e[j]);
        }
    }
    let wg = w_a * (G - a);
    for j in 0..n {
        let sj = F::mul_add(c_s, vpred[j], k_s * dpred[j]);
        rhs[j] = F::mul_add(-s_diag[j], sj, wg * b_vec[j]) - (work_b[j] + work_d[j] + work_e[j]);
    }
    rhs[0] += m_e * (G - a) + sys.f - sys.c_car * vpred[0];

    if !lu_solve::<F>(n, jeff, rhs, invd) {
        return Err(StepFailure::Singular);
    }
    let mut finite = true;
    for i in 0..n {
        let x = rhs[i];
        finite &= x.is_finite();
        qdd[i] = x;
        acc[i] = F::mul_add(c.cfac, x, acc[i]);
        q[i] = F::mul_add(bp, x, dpred[i]);
        qd[i] = F::mul_add(gp, x, vpred[i]);
    }
    if finite {
        Ok(())
    } else {
        Err(StepFailure::NonFinite)
    }
}

/// The first `N` entries of `s` as an array (panics only on a buffer shorter than `N`, which the
/// integrator never builds).
#[inline(always)]
fn arr<const N: usize>(s: &[f64]) -> [f64; N] {
    s[..N].try_into().expect("buffer of N entries")
}

/// The first `N × N` entries of the row-major `s` as a matrix of rows.
#[inline(always)]
fn mat<const N: usize>(s: &[f64]) -> &[[f64; N]; N] {
    let (rows, _) = s[..N * N].as_chunks::<N>();
    rows.try_into().expect("buffer of N rows")
}

/// [`step_kernel`] for a compile-time mode count `N`: the same formulas and operation order, on
/// stack arrays (state copied in and out), so the compiler sees fixed trip counts and no possible
/// aliasing between buffers and vectorises every loop.
#[inline(always)]
fn step_const<F: MulAdd, const N: usize>(
    ctx: Ctx<'_>,
    st: SpanState,
    buf: Buffers<'_>,
) -> Result<(), StepFailure> {
    let Ctx { g, tab, sys, c } = ctx;
    let (q0, qd0, qdd0, acc0) = (
        arr::<N>(buf.q),
        arr::<N>(buf.qd),
        arr::<N>(buf.qdd),
        arr::<N>(buf.acc),
    );
    let (gb, gd, ge) = (mat::<N>(&g.b), mat::<N>(&g.d), mat::<N>(&g.e_mat));
    let (bt, dt, et) = (mat::<N>(&tab.bt), mat::<N>(&tab.dt), mat::<N>(&tab.et));
    let (a_diag, a_row, a_col) = (
        arr::<N>(&tab.a_diag),
        arr::<N>(&tab.a_row),
        arr::<N>(&tab.a_col),
    );
    let (s_diag, b_vec) = (arr::<N>(&tab.s_diag), arr::<N>(&g.b_vec));

    let SpanState { l, v, a } = st;
    let m_e = sys.m_e(l);
    let (rho, ea, eta) = (sys.rho, sys.ea, sys.eta);

    // Predictors (everything known at t_n): α_acc_{n+1} = cfac q̈_{n+1} + r_a.
    let mut dpred = [0.0; N];
    let mut vpred = [0.0; N];
    let mut r_a = [0.0; N];
    for i in 0..N {
        r_a[i] = F::mul_add(c.af, qdd0[i], -c.am * acc0[i]);
        let d = F::mul_add(c.h, qd0[i], q0[i]);
        dpred[i] = F::mul_add(c.hhb, r_a[i], F::mul_add(c.hh_half_mb, acc0[i], d));
        vpred[i] = F::mul_add(c.hg, r_a[i], F::mul_add(c.h_1mg, acc0[i], qd0[i]));
    }

    // Scalar weights of model.md §4 (one division per step).
    let inv_l = 1.0 / l;
    let v_l = v * inv_l;
    let w_a = rho * l;
    let c_b = 2.0 * rho * v;
    let k_s = ea * inv_l;
    let c_s = k_s * eta;
    let k_b = rho * (a - 2.0 * v * v_l);
    let k_d = rho * v * v_l;
    let k_e = c_s * v_l;

    // Effective matrix J = M + gp C + bp K (B, D, E dense; A arrow; S diagonal).
    let (gp, bp) = (c.gp, c.bp);
    let (j_b, j_d, j_s, j_e) = (gp * c_b + bp * k_b, bp * k_d, gp * c_s + bp * k_s, bp * k_e);
    let mut jeff = [[0.0; N]; N];
    for j in 0..N {
        for i in 0..N {
            jeff[j][i] = F::mul_add(j_e, ge[j][i], F::mul_add(j_d, gd[j][i], j_b * gb[j][i]));
        }
    }
    for i in 0..N {
        jeff[i][i] += F::mul_add(w_a, a_diag[i], j_s * s_diag[i]);
    }
    for i in 1..N {
        jeff[0][i] = F::mul_add(w_a, a_row[i], jeff[0][i]);
        jeff[i][0] = F::mul_add(w_a, a_col[i], jeff[i][0]);
    }
    jeff[0][0] += m_e + gp * sys.c_car;

    // rhs = f − C q̇* − K q* (see `step_kernel`), dense parts column by column in three sums.
    let mut wb = [0.0; N];
    let mut wd = [0.0; N];
    let mut we = [0.0; N];
    for i in 0..N {
        let (dq, vq) = (dpred[i], vpred[i]);
        let (xb, xd, xe) = (F::mul_add(c_b, vq, k_b * dq), k_d * dq, k_e * dq);
        for j in 0..N {
            wb[j] = F::mul_add(bt[i][j], xb, wb[j]);
            wd[j] = F::mul_add(dt[i][j], xd, wd[j]);
            we[j] = F::mul_add(et[i][j], xe, we[j]);
        }
    }
    let wg = w_a * (G - a);
    let mut rhs = [0.0; N];
    for j in 0..N {
        let sj = F::mul_add(c_s, vpred[j], k_s * dpred[j]);
        rhs[j] = F::mul_add(-s_diag[j], sj, wg * b_vec[j]) - (wb[j] + wd[j] + we[j]);
    }
    rhs[0] += m_e * (G - a) + sys.f - sys.c_car * vpred[0];

    if !lu_solve_const::<F, N>(&mut jeff, &mut rhs) {
        return Err(StepFailure::Singular);
    }
    let mut finite = true;
    for i in 0..N {
        let x = rhs[i];
        finite &= x.is_finite();
        buf.qdd[i] = x;
        buf.acc[i] = F::mul_add(c.cfac, x, r_a[i]);
        buf.q[i] = F::mul_add(bp, x, dpred[i]);
        buf.qd[i] = F::mul_add(gp, x, vpred[i]);
    }
    if finite {
        Ok(())
    } else {
        Err(StepFailure::NonFinite)
    }
}

/// [`lu_solve`] for a compile-time size `N` on a stack matrix (same algorithm and operation order).
#[inline(always)]
fn lu_solve_const<F: MulAdd, const N: usize>(mat: &mut [[f64; N]; N], rhs: &mut [f64; N]) -> bool {
    let mut lanes = [0.0f64; N];
    for row in mat.iter() {
        for k in 0..N {
            let x = row[k].abs();
            if x > lanes[k] {
                lanes[k] = x;
            }
        }
    }
    let scale = lanes.iter().fold(0.0f64, |m, &x| m.max(x));
    let tiny = scale * SINGULAR_PIVOT_REL;
    let mut invd = [0.0; N];
    for col in 0..N {
        let mut piv = col;
        let mut best = mat[col][col].abs();
        for r in col + 1..N {
            let v = mat[r][col].abs();
            if v > best {
                best = v;
                piv = r;
            }
        }
        if best.is_nan() || best <= tiny {
            return false;
        }
        if piv != col {
            mat.swap(col, piv);
            rhs.swap(col, piv);
        }
        let inv = 1.0 / mat[col][col];
        invd[col] = inv;
        let c0 = col & !3;
        let prow = mat[col];
        let rc = rhs[col];
        for r in col + 1..N {
            let factor = mat[r][col] * inv;
            for k in c0..N {
                mat[r][k] = F::mul_add(-factor, prow[k], mat[r][k]);
            }
            rhs[r] = F::mul_add(-factor, rc, rhs[r]);
        }
    }
    for col in (0..N).rev() {
        let x = rhs[col] * invd[col];
        rhs[col] = x;
        for r in 0..col {
            rhs[r] = F::mul_add(-mat[r][col], x, rhs[r]);
        }
    }
    true
}

/// Pivot magnitude below which the effective matrix is treated as singular (relative to its largest
/// entry), as in [`super::assembly::solve_in_place`].
const SINGULAR_PIVOT_REL: f64 = 1e-14;

/// Solve `mat x = rhs` in place: Gaussian elimination with partial pivoting (row-major `n × n`,
/// destroyed), then column-oriented back substitution with the stored inverse pivots (`invd`, length
/// `n`, scratch). `rhs` becomes the solution. Returns `false` for a vanishing or NaN pivot.
///
/// Row updates start at the vector-aligned column `col & !3` instead of `col`: entries left of the
/// pivot column are never read again, and whole 4-wide chunks vectorise cleanly.
#[inline(always)]
fn lu_solve<F: MulAdd>(n: usize, mat: &mut [f64], rhs: &mut [f64], invd: &mut [f64]) -> bool {
    let mat = &mut mat[..n * n];
    let rhs = &mut rhs[..n];
    let invd = &mut invd[..n];
    // Largest |entry| in 8 independent lanes (a single running maximum is a 4-cycle dependency chain
    // per entry); NaN entries are skipped as by `f64::max`.
    let mut lanes = [0.0f64; 8];
    let mut chunks = mat.chunks_exact(8);
    for ch in &mut chunks {
        for k in 0..8 {
            let x = ch[k].abs();
            if x > lanes[k] {
                lanes[k] = x;
            }
        }
    }
    for (k, &x) in chunks.remainder().iter().enumerate() {
        if x.abs() > lanes[k] {
            lanes[k] = x.abs();
        }
    }
    let scale = lanes.iter().fold(0.0f64, |m, &x| m.max(x));
    let tiny = scale * SINGULAR_PIVOT_REL;
    for col in 0..n {
        // Partial pivoting: largest |entry| in this column at or below the diagonal.
        let mut piv = col;
        let mut best = mat[col * n + col].abs();
        for r in col + 1..n {
            let v = mat[r * n + col].abs();
            if v > best {
                best = v;
                piv = r;
            }
        }
        if best.is_nan() || best <= tiny {
            return false;
        }
        let c0 = col & !3;
        if piv != col {
            for c in c0..n {
                mat.swap(col * n + c, piv * n + c);
            }
            rhs.swap(col, piv);
        }
        let inv = 1.0 / mat[col * n + col];
        invd[col] = inv;
        let (top, bottom) = mat.split_at_mut((col + 1) * n);
        let prow = &top[col * n + c0..col * n + n];
        let rc = rhs[col];
        for (row, r) in bottom.chunks_exact_mut(n).zip(rhs[col + 1..].iter_mut()) {
            let factor = row[col] * inv;
            for (x, &pv) in row[c0..].iter_mut().zip(prow) {
                *x = F::mul_add(-factor, pv, *x);
            }
            *r = F::mul_add(-factor, rc, *r);
        }
    }
    for col in (0..n).rev() {
        let x = rhs[col] * invd[col];
        rhs[col] = x;
        for r in 0..col {
            rhs[r] = F::mul_add(-mat[r * n + col], x, rhs[r]);
        }
    }
    true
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

    /// Portable and AVX2/FMA kernels differ only by fused-multiply-add rounding: after 2000 steps of
    /// a moving span the states agree to this relative tolerance (rounding grows slowly through a
    /// stable recursion; observed ~1e-13).
    const KERNEL_AGREEMENT_REL: f64 = 1e-9;

    #[test]
    fn portable_and_vectorised_kernels_agree() {
        // The portable fallback is what non-AVX2 CPUs run; check it against the default kernel on a
        // damped moving span (dense non-symmetric effective matrix) for several mode counts,
        // including ones without a compile-time specialisation (3, 7, 20).
        let s = RopeSystem {
            eta: 0.003,
            rho_c: 0.58,
            f: 500.0,
            c_car: 100.0,
            ..sys()
        };
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        for &n in &[1usize, 3, 4, 7, 8, 16, 20, 32] {
            let mut fast = Integrator::new(&s, n, 0.002, p);
            let mut slow = fast.clone();
            assert!(slow.set_kernel(Kernel::Portable));
            assert_eq!(slow.kernel(), Kernel::Portable);
            let st0 = SpanState::at_rest(100.0);
            fast.set_static(st0).unwrap();
            slow.set_static(st0).unwrap();
            let mut l = 100.0;
            for k in 0..2000 {
                l -= 6.0 * 0.002;
                let st = SpanState {
                    l,
                    v: -6.0,
                    a: if k < 500 { -1.0 } else { 0.0 },
                };
                fast.step(st).unwrap();
                slow.step(st).unwrap();
            }
            let scale = fast.q().iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (a, b) in fast.q().iter().zip(slow.q()) {
                assert!(
                    (a - b).abs() <= KERNEL_AGREEMENT_REL * scale,
                    "n={n}: {a} vs {b}"
                );
            }
            let qdd_scale = fast.qdd().iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (a, b) in fast.qdd().iter().zip(slow.qdd()) {
                assert!((a - b).abs() <= KERNEL_AGREEMENT_REL * qdd_scale, "n={n}");
            }
        }
        // On x86-64 with AVX2 + FMA the vectorised kernel must be the default.
        assert_eq!(
            Integrator::new(&s, 8, 0.002, p).kernel() == Kernel::Avx2Fma,
            Kernel::Avx2Fma.is_supported()
        );
    }

    #[test]
    fn lu_solve_matches_reference_solver_and_needs_pivoting() {
        // Manufactured solution: b = M x for a known x, on a non-symmetric 8×8 with a zero leading entry
        // (forces a row swap) and a 5×5 (partial last vector chunk); x recovered to rounding, 1e-12
        // relative (condition numbers here are O(10)).
        for &n in &[5usize, 8] {
            let m0: Vec<f64> = (0..n * n)
                .map(|k| {
                    let (r, c) = (k / n, k % n);
                    if r == 0 && c == 0 {
                        0.0
                    } else {
                        ((r * 7 + c * 3) % 11) as f64 - 5.0 + if r == c { 9.0 } else { 0.0 }
                    }
                })
                .collect();
            let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.5).collect();
            let b: Vec<f64> = (0..n)
                .map(|r| (0..n).map(|c| m0[r * n + c] * x[c]).sum())
                .collect();
            let (mut m1, mut r1) = (m0.clone(), b.clone());
            let mut invd = vec![0.0; n];
            assert!(lu_solve::<Plain>(n, &mut m1, &mut r1, &mut invd));
            for i in 0..n {
                assert!((r1[i] - x[i]).abs() < 1e-12 * x[i].abs(), "n={n} i={i}");
            }
        }
        let mut sing = [1.0, 2.0, 2.0, 4.0];
        let mut r = [1.0, 1.0];
        let mut invd = [0.0; 2];
        assert!(!lu_solve::<Plain>(2, &mut sing, &mut r, &mut invd));
        let mut nan = [f64::NAN, 1.0, 1.0, 1.0];
        assert!(!lu_solve::<Plain>(2, &mut nan, &mut r, &mut invd));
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
