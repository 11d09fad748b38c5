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
//! `J q̈_{n+1} = f − C q̇* − K q*`, `J = M + h gamma c C + h² beta c K`, `c = (1 − alpha_f)/(1 − alpha_m)`,
//! by Gaussian elimination with partial pivoting; the effective matrix is a scalar-weighted sum of
//! the constant Galerkin arrays (no allocation, no quadrature in the loop).
//!
//! # How a run of steps is computed
//!
//! `J` depends on the span state `(l, v, a)` of its step only, never on `q`. [`Integrator::advance`]
//! therefore takes the steps in groups of eight: while one group is applied step after step (the
//! state-dependent part: predictors, right-hand side, forward substitution with `L`, backward with
//! `U' = D⁻¹ U`), the next group's eight matrices are assembled and factorised in eight phases
//! interleaved with those steps, so the processor overlaps the independent work with the serial
//! chain. With AVX2 + FMA or AVX-512 the eight factorisations run together, one per vector lane,
//! without row exchanges; a step whose matrix would need one (partial pivoting choosing another row)
//! or is singular is factorised again by the scalar kernel, so the factors are bit for bit those of
//! the scalar fused kernel in every case (checked in the tests). The kernels differ only in the
//! rounding of `a b + c` ([`Kernel`]).

// Index loops mirror the matrix formulas (j: row / weighting function, i: column / trial function).
#![allow(clippy::needless_range_loop)]

use super::assembly::{solve_in_place, Galerkin, SpanState};
use super::{RopeSystem, MAX_MODES};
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
    /// As [`Kernel::Avx2Fma`] with the factorisations vectorised over eight steps in AVX-512
    /// registers instead of two AVX2 registers; bit for bit the same results. Chosen at run time
    /// when the CPU reports AVX-512F as well.
    Avx512,
}

impl Kernel {
    /// The fastest kernel the running CPU supports.
    pub fn detect() -> Kernel {
        if Kernel::Avx512.is_supported() {
            Kernel::Avx512
        } else if Kernel::Avx2Fma.is_supported() {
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
            Kernel::Avx512 => cpu_has_fma() && cpu_has_avx512(),
        }
    }
}

/// True when the running CPU has AVX-512F.
fn cpu_has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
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
    /// Factorised effective matrices of the steps being advanced.
    plan: Plan,
    /// The kernel variant in use.
    kernel: Kernel,
}

/// Why [`Integrator::advance`] stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdvanceError<E> {
    /// Step `k` (index into the span states) failed; the state is the one after step `k − 1`.
    Step(usize, StepFailure),
    /// The observer returned an error after step `k`.
    Observer(usize, E),
}

impl Integrator {
    /// A new integrator at `q = q̇ = q̈ = 0` (call [`Integrator::set_static`] or
    /// [`Integrator::set_state`] next). `n` modes, step `h > 0` \[s\]. Uses [`Kernel::detect`].
    ///
    /// # Panics
    /// If `n` is not in `1 ..= MAX_MODES` (callers validate `model.modes` first).
    pub fn new(sys: &RopeSystem, n: usize, h: f64, p: GenAlpha) -> Integrator {
        assert!(
            (1..=MAX_MODES).contains(&n),
            "modes = {n}: the integrator supports 1 to {MAX_MODES}"
        );
        let z = vec![0.0; n];
        let g = Galerkin::cached(n);
        Integrator {
            sys: sys.clone(),
            tab: Tables::new(&g),
            g,
            c: Coeffs::new(&p, h),
            q: z.clone(),
            qd: z.clone(),
            qdd: z.clone(),
            acc: z,
            plan: Plan::new(n),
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
    /// For a run of steps [`Integrator::advance`] is faster and gives bit-for-bit the same states.
    pub fn step(&mut self, st: SpanState) -> Result<(), StepFailure> {
        self.advance(&[st], |_, _| Ok::<(), ()>(()))
            .map_err(|e| match e {
                AdvanceError::Step(_, f) => f,
                AdvanceError::Observer(..) => unreachable!("the observer never fails"),
            })
    }

    /// Advance one step per span state of `sts` (kinematics at `t_{n+1}, t_{n+2}, …`), calling
    /// `after(k, self)` after step `k`. No allocation.
    ///
    /// The effective matrix of a step depends only on its span state, not on `q`. The steps go in
    /// groups of eight: while the steps of one group are applied one after another (the
    /// state-dependent chain: right-hand side and two triangular solves), the next group's matrices
    /// are assembled and factorised, one of eight slices after each step — independent work the
    /// processor overlaps with the chain. With AVX2 + FMA or AVX-512 the eight factorisations of a
    /// group run together, one per vector lane (see the module doc). The arithmetic is exactly that
    /// of one [`Integrator::step`] after another.
    pub fn advance<E>(
        &mut self,
        sts: &[SpanState],
        mut after: impl FnMut(usize, &Integrator) -> Result<(), E>,
    ) -> Result<(), AdvanceError<E>> {
        let mut groups = sts.chunks(LANES);
        let Some(mut cur) = groups.next() else {
            return Ok(());
        };
        for phase in 0..PHASES {
            let next = Next {
                sts: cur,
                phase,
                grp: 0,
            };
            // Factorisation only: cannot fail (a singular matrix is recorded in the group).
            let _ = self.step_slot(None, Some(next));
        }
        let (mut g, mut base) = (0, 0);
        loop {
            let upcoming = groups.next();
            for s in 0..cur.len() {
                if self.plan.groups[g].failed == Some(s) {
                    return Err(AdvanceError::Step(base + s, StepFailure::Singular));
                }
                let next = upcoming.map(|sts| Next {
                    sts,
                    phase: s,
                    grp: 1 - g,
                });
                self.step_slot(Some((g, s)), next)
                    .map_err(|e| AdvanceError::Step(base + s, e))?;
                after(base + s, self).map_err(|e| AdvanceError::Observer(base + s, e))?;
            }
            let Some(nx) = upcoming else {
                return Ok(());
            };
            // A short group (the last) leaves phases of the next one to run.
            for phase in cur.len()..PHASES {
                let next = Next {
                    sts: nx,
                    phase,
                    grp: 1 - g,
                };
                let _ = self.step_slot(None, Some(next));
            }
            base += cur.len();
            cur = nx;
            g = 1 - g;
        }
    }

    /// Apply step `s` of plan group `g` (if any) to the state, then run factorisation phase `next`
    /// (if any).
    #[inline]
    fn step_slot(
        &mut self,
        k: Option<(usize, usize)>,
        next: Option<Next<'_>>,
    ) -> Result<(), StepFailure> {
        let ctx = Ctx {
            g: &self.g,
            tab: &self.tab,
            sys: &self.sys,
            c: &self.c,
        };
        let k = k.map(|k| {
            let state = State {
                q: &mut self.q,
                qd: &mut self.qd,
                qdd: &mut self.qdd,
                acc: &mut self.acc,
            };
            (k, state)
        });
        // SAFETY (both): a kernel is only ever selected after `Kernel::is_supported` confirmed
        // the running CPU has its target features (`Kernel::detect`, `Integrator::set_kernel`).
        #[cfg(target_arch = "x86_64")]
        match self.kernel {
            Kernel::Avx512 => {
                return unsafe { step_and_factor_avx512(ctx, &mut self.plan, k, next) }
            }
            Kernel::Avx2Fma => return unsafe { step_and_factor_fma(ctx, &mut self.plan, k, next) },
            Kernel::Portable => {}
        }
        step_and_factor::<Plain>(ctx, &mut self.plan, k, next)
    }

    /// Rope tension at the sheave `N(0, t)` \[N\] for the current state at span state `st`:
    /// `(EA / l) [ p·q + eta (p·q̇ − (v / l) p·q) ]` with `p_i = φ_i'(0)` (see the module doc of
    /// [`crate::sim`] for the derivation).
    #[inline]
    pub fn sheave_tension(&self, st: SpanState) -> f64 {
        let (pq, pqd) = sheave_products(&self.g.dphi0, &self.q, &self.qd);
        self.sys.ea / st.l * (pq + self.sys.eta * (pqd - st.v / st.l * pq))
    }

    /// Rope tension at the car `N(l, t)` \[N\] from the car condition of model.md §3:
    /// `m_e (g − a − q̈_1) + F − c_car q̇_1`.
    #[inline]
    pub fn car_tension(&self, st: SpanState) -> f64 {
        car_tension(&self.sys, st, &self.qd, &self.qdd)
    }
}

/// `(p·q, p·q̇)` with `p_i = φ_i'(0)`: the slope of the displacement and velocity fields at the
/// sheave (times `l`), for [`Integrator::sheave_tension`].
#[inline(always)]
fn sheave_products(p: &[f64], q: &[f64], qd: &[f64]) -> (f64, f64) {
    let mut pq = 0.0;
    let mut pqd = 0.0;
    for ((&p, &q), &qd) in p.iter().zip(q).zip(qd) {
        pq += p * q;
        pqd += p * qd;
    }
    (pq, pqd)
}

/// Car-end tension from the car condition (see [`Integrator::car_tension`]).
#[inline(always)]
pub(crate) fn car_tension(sys: &RopeSystem, st: SpanState, qd: &[f64], qdd: &[f64]) -> f64 {
    sys.m_e(st.l) * (G - st.a - qdd[0]) + sys.f - sys.c_car * qd[0]
}

/// Multiply-add `a b + c` as the kernel variant computes it: rounded twice ([`Plain`]) or fused
/// ([`Fused`], [`Fused512`]: one rounding; only used inside functions compiled with the `fma` target
/// feature, where `f64::mul_add` is one instruction).
trait MulAdd {
    fn mul_add(a: f64, b: f64, c: f64) -> f64;

    /// Phase `phase` (of [`PHASES`]) of factorising the group `sts` (one to [`LANES`] steps) into
    /// `grp`. By default phase `s` factorises step `s` alone with the scalar kernel.
    #[inline(always)]
    fn factor_phase<const CAP: usize>(
        n: usize,
        ctx: Ctx<'_>,
        sts: &[SpanState],
        phase: usize,
        grp: &mut Group,
    ) where
        Self: Sized,
    {
        if phase == 0 {
            grp.failed = None;
        }
        if let Some(&st) = sts.get(phase) {
            grp.factor_scalar::<Self, CAP>(n, ctx, st, phase);
        }
    }
}

/// `a b + c` with two roundings (portable).
struct Plain;

impl MulAdd for Plain {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// A fused-multiply-add kernel variant (one rounding in `a b + c`) whose factorisations run in the
/// lane kernel `lanes::$phase`.
macro_rules! fused_variant {
    ($(#[$doc:meta])* $name:ident, $phase:ident) => {
        $(#[$doc])*
        #[cfg(target_arch = "x86_64")]
        struct $name;

        #[cfg(target_arch = "x86_64")]
        impl MulAdd for $name {
            #[inline(always)]
            fn mul_add(a: f64, b: f64, c: f64) -> f64 {
                a.mul_add(b, c)
            }

            #[inline(always)]
            fn factor_phase<const CAP: usize>(
                n: usize,
                ctx: Ctx<'_>,
                sts: &[SpanState],
                phase: usize,
                grp: &mut Group,
            ) {
                // SAFETY: the variant is only used inside functions compiled with the target
                // features of its lane kernel, which run only after `Kernel::is_supported`
                // confirmed the CPU has them.
                unsafe { lanes::$phase::<CAP>(n, ctx, sts, phase, grp) }
            }
        }
    };
}

fused_variant!(
    /// Fused `a b + c`, factorisations vectorised with AVX2 (two registers per eight lanes).
    Fused,
    phase_avx2
);
fused_variant!(
    /// Fused `a b + c`, factorisations vectorised with AVX-512.
    Fused512,
    phase_avx512
);

/// Read-only inputs of one step.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    g: &'a Galerkin,
    tab: &'a Tables,
    sys: &'a RopeSystem,
    c: &'a Coeffs,
}

/// The scalar weights of model.md §4 at one step's span state, as the right-hand side uses them.
#[derive(Debug, Clone, Copy, Default)]
struct Weights {
    /// `2 rho v` (B in C) [kg/s].
    c_b: f64,
    /// `rho (a − 2 v²/l)` (B in K) [kg/s²].
    k_b: f64,
    /// `rho v²/l` (D in K) [kg/s²].
    k_d: f64,
    /// `EA eta v / l²` (E in K) [N/m].
    k_e: f64,
    /// `EA eta / l` (S in C) [N·s/m].
    c_s: f64,
    /// `EA / l` (S in K) [N/m].
    k_s: f64,
    /// `rho l (g − a)` (weight of `b` in f) \[N\].
    wg: f64,
    /// `m_e (g − a) + F` (car-end load in f) \[N\].
    f_car: f64,
}

/// Steps per group: factorised together, one per vector lane (eight f64: one AVX-512 register or
/// two AVX2 registers), while the previous group is applied.
const LANES: usize = 8;

/// Phases of factorising one group, one after each step of the previous group is applied (so the
/// processor can overlap the independent factorisation with the state-dependent chain): assembly,
/// then the elimination in column ranges of about equal work, the last one with the final checks.
const PHASES: usize = LANES;

/// Eight f64 (one per step of a group), aligned for vector loads.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
struct Lane8([f64; LANES]);

/// The factorised effective matrices and right-hand-side weights of one group of up to [`LANES`]
/// steps (state-independent, see [`Integrator::advance`]), lane `s` for step `s`.
#[derive(Debug, Clone)]
struct Group {
    /// `N × N` row-major: `P J = L U` with the multipliers of the unit lower triangle `L` below the
    /// diagonal, `U` on it and, once the group is complete, `U' = D⁻¹ U` (rows divided by their
    /// pivots) above it — what `lu_solve_factored` takes.
    lu: Vec<Lane8>,
    /// `1 / U_kk` (`N`).
    invd: Vec<Lane8>,
    /// `|U_kk|` (`N`), kept between the phases of the vectorised kernel.
    pivot: Vec<Lane8>,
    /// Singular-pivot threshold per step (vectorised kernel).
    tiny: Lane8,
    /// Steps whose pivots have all passed the no-exchange test so far (bit `s`).
    ok: u8,
    /// Per step (`N` each): row order of `P J` (row `j` is row `perm[j]` of `J`), when exchanged.
    perm: Vec<usize>,
    /// Per step: rows were exchanged.
    pivoted: [bool; LANES],
    /// Per step: the right-hand-side weights.
    w: [Weights; LANES],
    /// Per step: the effective-matrix coefficients (vectorised kernel).
    co: [StepCoeffs; LANES],
    /// Column boundaries of the elimination phases `1 ..`: phase `p` eliminates columns
    /// `bounds[p − 1] .. bounds[p]`, the last phase up to `N`.
    bounds: [usize; PHASES],
    /// The first step (index in the group) whose effective matrix could not be factorised.
    failed: Option<usize>,
}

impl Group {
    fn new(n: usize) -> Group {
        // Work of eliminating column `col`: (n − col − 1) rows × (n − col) entries.
        let work = |col: usize| ((n - col - 1) * (n - col)) as f64;
        let total: f64 = (0..n).map(work).sum();
        let mut bounds = [0usize; PHASES];
        let (mut col, mut done) = (0, 0.0);
        for (p, b) in bounds.iter_mut().enumerate().skip(1) {
            let target = total * p as f64 / (PHASES - 1) as f64;
            while col < n && done + 0.5 * work(col) < target {
                done += work(col);
                col += 1;
            }
            *b = col;
        }
        Group {
            lu: vec![Lane8::default(); n * n],
            invd: vec![Lane8::default(); n],
            pivot: vec![Lane8::default(); n],
            tiny: Lane8::default(),
            ok: 0,
            perm: vec![0; LANES * n],
            pivoted: [false; LANES],
            w: [Weights::default(); LANES],
            co: [StepCoeffs::default(); LANES],
            bounds,
            failed: None,
        }
    }

    /// Factorise step `s` (span state `st`) with the scalar kernel ([`factor_step`]) into lane `s`;
    /// records a singular matrix.
    #[inline(always)]
    fn factor_scalar<F: MulAdd, const CAP: usize>(
        &mut self,
        n: usize,
        ctx: Ctx<'_>,
        st: SpanState,
        s: usize,
    ) {
        match factor_step::<F, CAP>(n, ctx, st) {
            Ok(f) => {
                // U's rows divided by their pivots (`U' = D⁻¹ U`, see `lu_solve_factored`).
                for r in 0..n {
                    for k in 0..n {
                        self.lu[r * n + k].0[s] = if k > r {
                            f.lu[r][k] * f.invd[r]
                        } else {
                            f.lu[r][k]
                        };
                    }
                }
                for k in 0..n {
                    self.invd[k].0[s] = f.invd[k];
                }
                self.perm[s * n..(s + 1) * n].copy_from_slice(&f.perm[..n]);
                self.pivoted[s] = f.pivoted;
                self.w[s] = f.w;
            }
            Err(_) => {
                self.failed = Some(self.failed.map_or(s, |x| x.min(s)));
            }
        }
    }
}

/// The two groups of an [`Integrator`]: one being applied, the next being factorised.
#[derive(Debug, Clone)]
struct Plan {
    groups: [Group; 2],
}

impl Plan {
    fn new(n: usize) -> Plan {
        Plan {
            groups: [Group::new(n), Group::new(n)],
        }
    }
}

/// The coefficients of one step's effective matrix `J = w_a A + j_b B + j_d D + j_s S + j_e E +
/// j_00 e eᵀ` and its right-hand-side weights.
#[derive(Debug, Clone, Copy, Default)]
struct StepCoeffs {
    /// Right-hand-side weights.
    w: Weights,
    /// `rho l` (A) \[kg\].
    w_a: f64,
    /// `gp c_b + bp k_b` (B) \[kg\].
    j_b: f64,
    /// `bp k_d` (D) \[kg\].
    j_d: f64,
    /// `gp c_s + bp k_s` (S) \[kg\].
    j_s: f64,
    /// `bp k_e` (E) \[kg\].
    j_e: f64,
    /// `m_e + gp c_car` (car entry) \[kg\].
    j_00: f64,
}

/// The scalar weights of model.md §4 at span state `st` (one division).
#[inline(always)]
fn step_coeffs(sys: &RopeSystem, c: &Coeffs, st: SpanState) -> StepCoeffs {
    let SpanState { l, v, a } = st;
    let m_e = sys.m_e(l);
    let (rho, ea, eta) = (sys.rho, sys.ea, sys.eta);
    let inv_l = 1.0 / l;
    let v_l = v * inv_l;
    let w_a = rho * l;
    let k_s = ea * inv_l;
    let c_s = k_s * eta;
    let w = Weights {
        c_b: 2.0 * rho * v,
        k_b: rho * (a - 2.0 * v * v_l),
        k_d: rho * v * v_l,
        k_e: c_s * v_l,
        c_s,
        k_s,
        wg: w_a * (G - a),
        f_car: m_e * (G - a) + sys.f,
    };
    let (gp, bp) = (c.gp, c.bp);
    StepCoeffs {
        w,
        w_a,
        j_b: gp * w.c_b + bp * w.k_b,
        j_d: bp * w.k_d,
        j_s: gp * c_s + bp * k_s,
        j_e: bp * w.k_e,
        j_00: m_e + gp * sys.c_car,
    }
}

/// One step's factorised effective matrix from the scalar kernel.
struct Factors<const CAP: usize> {
    /// Row-major: `L` multipliers below the diagonal, `U` on and above it.
    lu: [[f64; CAP]; CAP],
    /// `1 / U_kk`.
    invd: [f64; CAP],
    /// Row order of `P J`.
    perm: [usize; CAP],
    /// Rows were exchanged.
    pivoted: bool,
    /// Right-hand-side weights.
    w: Weights,
}

/// Assemble the effective matrix `J = M + gp C + bp K` at span state `st` and factorise it
/// ([`lu_factor`]). State-independent. `CAP ≥ n` is the size of the stack matrix (`CAP = n` for the
/// compile-time mode counts).
#[inline(always)]
fn factor_step<F: MulAdd, const CAP: usize>(
    n: usize,
    ctx: Ctx<'_>,
    st: SpanState,
) -> Result<Factors<CAP>, StepFailure> {
    let Ctx { g, tab, sys, c } = ctx;
    let (gb, gd, ge) = (&g.b[..n * n], &g.d[..n * n], &g.e_mat[..n * n]);
    let (a_diag, a_row, a_col) = (&tab.a_diag[..n], &tab.a_row[..n], &tab.a_col[..n]);
    let s_diag = &tab.s_diag[..n];
    let co = step_coeffs(sys, c, st);
    let StepCoeffs {
        w_a,
        j_b,
        j_d,
        j_s,
        j_e,
        ..
    } = co;

    // Effective matrix. A is an arrow matrix (diagonal plus first row and column) and S is diagonal
    // (closed forms, checked in `assembly`), so only B, D, E are summed densely.
    let mut jm = [[0.0; CAP]; CAP];
    for j in 0..n {
        for i in 0..n {
            let idx = j * n + i;
            jm[j][i] = F::mul_add(j_e, ge[idx], F::mul_add(j_d, gd[idx], j_b * gb[idx]));
        }
    }
    for i in 0..n {
        jm[i][i] += F::mul_add(w_a, a_diag[i], j_s * s_diag[i]);
    }
    for i in 1..n {
        jm[0][i] = F::mul_add(w_a, a_row[i], jm[0][i]);
        jm[i][0] = F::mul_add(w_a, a_col[i], jm[i][0]);
    }
    jm[0][0] += co.j_00;

    let mut perm = [0usize; CAP];
    let mut invd = [0.0; CAP];
    let pivoted = lu_factor::<F, CAP>(n, &mut jm, &mut invd, &mut perm)?;
    Ok(Factors {
        lu: jm,
        invd,
        perm,
        pivoted,
        w: co.w,
    })
}

/// Factorise the leading `n × n` block of `lu` in place: Gaussian elimination with partial
/// pivoting, `P J = L U`, the multipliers of the unit lower triangle `L` below the diagonal and `U`
/// on and above it; `invd = 1 / diag(U)`, `perm` the row order of `P J` (row `j` is row `perm[j]` of
/// `J`). Returns whether rows were swapped; `Err` for a vanishing or NaN pivot (relative to the
/// largest entry, [`SINGULAR_PIVOT_REL`]).
///
/// Row updates start at the vector-aligned column `col & !3` instead of `col + 1`: entries left of the
/// pivot column are never read again, and whole 4-wide chunks vectorise cleanly; the multipliers are
/// kept apart in `lower` (rows swapped along) and merged at the end.
#[inline(always)]
fn lu_factor<F: MulAdd, const CAP: usize>(
    n: usize,
    lu: &mut [[f64; CAP]; CAP],
    invd: &mut [f64; CAP],
    perm: &mut [usize; CAP],
) -> Result<bool, StepFailure> {
    // Largest |entry| in independent lanes, one per column (a single running maximum would be one
    // long compare chain); NaN entries are skipped, as by `f64::max`.
    let mut lanes = [0.0f64; CAP];
    for row in &lu[..n] {
        for k in 0..n {
            let x = row[k].abs();
            if x > lanes[k] {
                lanes[k] = x;
            }
        }
    }
    let scale = lanes[..n].iter().fold(0.0f64, |m, &x| m.max(x));
    let tiny = scale * SINGULAR_PIVOT_REL;
    for (j, p) in perm[..n].iter_mut().enumerate() {
        *p = j;
    }
    let mut lower = [[0.0f64; CAP]; CAP];
    let mut pivoted = false;
    for col in 0..n {
        // Partial pivoting: largest |entry| in this column at or below the diagonal.
        let mut piv = col;
        let mut best = lu[col][col].abs();
        for r in col + 1..n {
            let x = lu[r][col].abs();
            if x > best {
                best = x;
                piv = r;
            }
        }
        if best.is_nan() || best <= tiny {
            return Err(StepFailure::Singular);
        }
        if piv != col {
            lu.swap(col, piv);
            lower.swap(col, piv);
            perm.swap(col, piv);
            pivoted = true;
        }
        let inv = 1.0 / lu[col][col];
        invd[col] = inv;
        let c0 = col & !3;
        let prow = lu[col];
        for r in col + 1..n {
            let factor = lu[r][col] * inv;
            for k in c0..n {
                lu[r][k] = F::mul_add(-factor, prow[k], lu[r][k]);
            }
            lower[r][col] = factor;
        }
    }
    for r in 1..n {
        lu[r][..r].copy_from_slice(&lower[r][..r]);
    }
    Ok(pivoted)
}

/// Solve `J x = rhs` in place with the factors of [`lu_factor`]: `lu(r, k)` the multipliers of `L`
/// below the diagonal and `U' = D⁻¹ U` (`U`'s rows divided by their pivots, unit diagonal) above it,
/// `invd(k) = 1 / U_kk`, `perm` the row order when rows were exchanged. With `U'` the backward
/// substitution is one multiply-add per column on the dependency chain.
#[inline(always)]
fn lu_solve_factored<F: MulAdd, const CAP: usize>(
    n: usize,
    lu: impl Fn(usize, usize) -> f64,
    invd: impl Fn(usize) -> f64,
    perm: Option<&[usize]>,
    rhs: &mut [f64; CAP],
) {
    if let Some(perm) = perm {
        let orig = *rhs;
        for (x, &p) in rhs.iter_mut().zip(&perm[..n]) {
            *x = orig[p];
        }
    }
    for col in 0..n {
        let rc = rhs[col];
        for r in col + 1..n {
            rhs[r] = F::mul_add(-lu(r, col), rc, rhs[r]);
        }
    }
    for (k, x) in rhs[..n].iter_mut().enumerate() {
        *x *= invd(k);
    }
    for col in (1..n).rev() {
        let x = rhs[col];
        for r in 0..col {
            rhs[r] = F::mul_add(-lu(r, col), x, rhs[r]);
        }
    }
}

/// [`factor_step`] for up to [`LANES`] steps at once, every operation vectorised across the steps,
/// *without* row exchanges, in [`PHASES`] phases; one body, compiled for AVX2 (two registers per
/// lane vector) and for AVX-512 (one). x86-64 only.
///
/// For each step the kernel checks that partial pivoting would have exchanged no rows (every
/// diagonal pivot at least as large in magnitude as the entries below it, and above the singular
/// threshold): then the arithmetic — the same operations in the same order, fused multiply-adds as in
/// the scalar `Fused` kernel — and so the factors are bit for bit those of [`factor_step`]. The other
/// steps (a matrix that needs pivoting, or a singular one) go to [`factor_step`].
#[cfg(target_arch = "x86_64")]
mod lanes {
    use super::{
        step_coeffs, Ctx, Fused, Group, Lane8, SpanState, StepCoeffs, LANES, MAX_MODES, PHASES,
        SINGULAR_PIVOT_REL,
    };
    use std::arch::x86_64::*;

    /// Eight f64 lanes and the operations the kernel needs (IEEE, lane by lane).
    trait Simd: Copy {
        fn ld(x: &Lane8) -> Self;
        fn st(self, x: &mut Lane8);
        fn splat(x: f64) -> Self;
        fn add(self, b: Self) -> Self;
        fn mul(self, b: Self) -> Self;
        fn div(self, b: Self) -> Self;
        /// `self b + c`, one rounding.
        fn fmadd(self, b: Self, c: Self) -> Self;
        /// `c − self b`, one rounding (= `fma(−self, b, c)`).
        fn fnmadd(self, b: Self, c: Self) -> Self;
        /// `self` if `self > b`, else `b` (so a NaN `self` gives `b`).
        fn max(self, b: Self) -> Self;
        fn abs(self) -> Self;
        /// Bit `s` set where `self <= b` (false for NaN).
        fn le(self, b: Self) -> u8;
        /// Bit `s` set where `self > b` (false for NaN).
        fn gt(self, b: Self) -> u8;
    }

    /// Two AVX2 registers.
    #[derive(Clone, Copy)]
    struct Avx2([__m256d; 2]);

    /// An AVX2 intrinsic applied to both halves of its `Avx2` operands.
    macro_rules! halves {
        ($f:ident($($x:expr),*)) => {
            // SAFETY: see the `impl` below.
            unsafe { Avx2([$f($($x.0[0]),*), $f($($x.0[1]),*)]) }
        };
    }

    // SAFETY (all methods): only inlined into functions compiled with AVX2 + FMA (`phase_avx2`);
    // `Lane8` is eight f64 aligned to 64 bytes, so both halves are 32-byte aligned.
    impl Simd for Avx2 {
        #[inline(always)]
        fn ld(x: &Lane8) -> Self {
            let p = x.0.as_ptr();
            unsafe { Avx2([_mm256_load_pd(p), _mm256_load_pd(p.add(4))]) }
        }
        #[inline(always)]
        fn st(self, x: &mut Lane8) {
            let p = x.0.as_mut_ptr();
            unsafe {
                _mm256_store_pd(p, self.0[0]);
                _mm256_store_pd(p.add(4), self.0[1]);
            }
        }
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx2([_mm256_set1_pd(x); 2]) }
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            halves!(_mm256_add_pd(self, b))
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            halves!(_mm256_mul_pd(self, b))
        }
        #[inline(always)]
        fn div(self, b: Self) -> Self {
            halves!(_mm256_div_pd(self, b))
        }
        #[inline(always)]
        fn fmadd(self, b: Self, c: Self) -> Self {
            halves!(_mm256_fmadd_pd(self, b, c))
        }
        #[inline(always)]
        fn fnmadd(self, b: Self, c: Self) -> Self {
            halves!(_mm256_fnmadd_pd(self, b, c))
        }
        #[inline(always)]
        fn max(self, b: Self) -> Self {
            halves!(_mm256_max_pd(self, b))
        }
        #[inline(always)]
        fn abs(self) -> Self {
            let m = Avx2::splat(-0.0);
            halves!(_mm256_andnot_pd(m, self))
        }
        #[inline(always)]
        fn le(self, b: Self) -> u8 {
            unsafe {
                let lo = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0[0], b.0[0]));
                let hi = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0[1], b.0[1]));
                (lo | hi << 4) as u8
            }
        }
        #[inline(always)]
        fn gt(self, b: Self) -> u8 {
            unsafe {
                let lo = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0[0], b.0[0]));
                let hi = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0[1], b.0[1]));
                (lo | hi << 4) as u8
            }
        }
    }

    /// One AVX-512 register.
    #[derive(Clone, Copy)]
    struct Avx512(__m512d);

    // SAFETY (all methods): only inlined into functions compiled with AVX-512F (`phase_avx512`);
    // `Lane8` is eight f64 aligned to 64 bytes.
    impl Simd for Avx512 {
        #[inline(always)]
        fn ld(x: &Lane8) -> Self {
            unsafe { Avx512(_mm512_load_pd(x.0.as_ptr())) }
        }
        #[inline(always)]
        fn st(self, x: &mut Lane8) {
            unsafe { _mm512_store_pd(x.0.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx512(_mm512_set1_pd(x)) }
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            unsafe { Avx512(_mm512_add_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            unsafe { Avx512(_mm512_mul_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn div(self, b: Self) -> Self {
            unsafe { Avx512(_mm512_div_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn fmadd(self, b: Self, c: Self) -> Self {
            unsafe { Avx512(_mm512_fmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn fnmadd(self, b: Self, c: Self) -> Self {
            unsafe { Avx512(_mm512_fnmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn max(self, b: Self) -> Self {
            unsafe { Avx512(_mm512_max_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx512(_mm512_abs_pd(self.0)) }
        }
        #[inline(always)]
        fn le(self, b: Self) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, b.0) }
        }
        #[inline(always)]
        fn gt(self, b: Self) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, b.0) }
        }
    }

    /// The mode count as a compile-time constant where the kernel was instantiated for it
    /// (`CAP = n`, see `with_const_modes`), else the runtime `n ≤ MAX_MODES`.
    #[inline(always)]
    fn modes<const CAP: usize>(n: usize) -> usize {
        if CAP == MAX_MODES {
            n
        } else {
            CAP
        }
    }

    /// Phase `phase` with AVX2 + FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn phase_avx2<const CAP: usize>(
        n: usize,
        ctx: Ctx<'_>,
        sts: &[SpanState],
        phase: usize,
        grp: &mut Group,
    ) {
        phase_body::<Avx2, CAP>(modes::<CAP>(n), ctx, sts, phase, grp)
    }

    /// Phase `phase` with AVX-512F.
    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn phase_avx512<const CAP: usize>(
        n: usize,
        ctx: Ctx<'_>,
        sts: &[SpanState],
        phase: usize,
        grp: &mut Group,
    ) {
        phase_body::<Avx512, CAP>(modes::<CAP>(n), ctx, sts, phase, grp)
    }

    /// Phase 0 assembles, phases `1 .. PHASES` eliminate their column ranges, the last one also
    /// finishes.
    #[inline(always)]
    fn phase_body<V: Simd, const CAP: usize>(
        n: usize,
        ctx: Ctx<'_>,
        sts: &[SpanState],
        phase: usize,
        grp: &mut Group,
    ) {
        if phase == 0 {
            assemble::<V>(n, ctx, sts, grp);
        } else if phase < PHASES - 1 {
            let (lo, hi) = (grp.bounds[phase - 1], grp.bounds[phase]);
            eliminate::<V>(n, grp, lo, hi);
        } else {
            eliminate::<V>(n, grp, grp.bounds[PHASES - 2], n);
            finish::<V, CAP>(n, ctx, sts, grp);
        }
    }

    /// Phase 0: step coefficients, the effective matrices, the singular thresholds; resets the
    /// group's checks.
    #[inline(always)]
    fn assemble<V: Simd>(n: usize, ctx: Ctx<'_>, sts: &[SpanState], grp: &mut Group) {
        let Ctx { g, tab, sys, c } = ctx;
        let nn = n * n;
        let (gb, gd, ge) = (&g.b[..nn], &g.d[..nn], &g.e_mat[..nn]);
        let (a_diag, a_row, a_col) = (&tab.a_diag[..n], &tab.a_row[..n], &tab.a_col[..n]);
        let s_diag = &tab.s_diag[..n];
        grp.failed = None;
        grp.ok = u8::MAX;
        let m = sts.len().clamp(1, LANES);
        // Unused lanes repeat the last step (computed, never used).
        let mut co = [StepCoeffs::default(); LANES];
        for (s, x) in co.iter_mut().enumerate() {
            *x = step_coeffs(sys, c, sts[s.min(m - 1)]);
        }
        grp.co = co;
        // (No closures around intrinsics: a closure does not inherit the caller's target features,
        // so they would not be inlined.)
        let mut lanes = [Lane8::default(); 6];
        for (s, x) in co.iter().enumerate() {
            for (l, v) in lanes
                .iter_mut()
                .zip([x.w_a, x.j_b, x.j_d, x.j_s, x.j_e, x.j_00])
            {
                l.0[s] = v;
            }
        }
        let [w_a, j_b, j_d, j_s, j_e, j_00] = [
            V::ld(&lanes[0]),
            V::ld(&lanes[1]),
            V::ld(&lanes[2]),
            V::ld(&lanes[3]),
            V::ld(&lanes[4]),
            V::ld(&lanes[5]),
        ];

        let lu = &mut grp.lu[..nn];
        for (idx, x) in lu.iter_mut().enumerate() {
            let bd = j_b.mul(V::splat(gb[idx]));
            let dd = j_d.fmadd(V::splat(gd[idx]), bd);
            j_e.fmadd(V::splat(ge[idx]), dd).st(x);
        }
        for i in 0..n {
            let d = w_a.fmadd(V::splat(a_diag[i]), j_s.mul(V::splat(s_diag[i])));
            V::ld(&lu[i * n + i]).add(d).st(&mut lu[i * n + i]);
        }
        for i in 1..n {
            w_a.fmadd(V::splat(a_row[i]), V::ld(&lu[i])).st(&mut lu[i]);
            w_a.fmadd(V::splat(a_col[i]), V::ld(&lu[i * n]))
                .st(&mut lu[i * n]);
        }
        V::ld(&lu[0]).add(j_00).st(&mut lu[0]);

        // Largest |entry| per step, in four interleaved running maxima (NaN skipped, as in
        // `lu_factor`).
        // (Four named accumulators: an array indexed at run time would live in memory.)
        let (mut m0, mut m1, mut m2, mut m3) =
            (V::splat(0.0), V::splat(0.0), V::splat(0.0), V::splat(0.0));
        let mut quads = lu.chunks_exact(4);
        for q in &mut quads {
            m0 = V::ld(&q[0]).abs().max(m0);
            m1 = V::ld(&q[1]).abs().max(m1);
            m2 = V::ld(&q[2]).abs().max(m2);
            m3 = V::ld(&q[3]).abs().max(m3);
        }
        for x in quads.remainder() {
            m0 = V::ld(x).abs().max(m0);
        }
        let scale = m0.max(m1).max(m2.max(m3));
        scale.mul(V::splat(SINGULAR_PIVOT_REL)).st(&mut grp.tiny);
    }

    /// Elimination of columns `lo .. hi` (no row exchanges), with the check that partial pivoting
    /// would have kept every diagonal pivot.
    #[inline(always)]
    fn eliminate<V: Simd>(n: usize, grp: &mut Group, lo: usize, hi: usize) {
        let Group {
            lu,
            invd,
            pivot,
            ok,
            ..
        } = grp;
        let lu = &mut lu[..n * n];
        for col in lo..hi {
            let p = V::ld(&lu[col * n + col]);
            let d = p.abs();
            d.st(&mut pivot[col]);
            for r in col + 1..n {
                // False for NaN as well: such a step goes to the pivoting path.
                *ok &= V::ld(&lu[r * n + col]).abs().le(d);
            }
            let inv = V::splat(1.0).div(p);
            inv.st(&mut invd[col]);
            let (top, bottom) = lu.split_at_mut((col + 1) * n);
            let prow = &top[col * n..col * n + n];
            for row in bottom.chunks_exact_mut(n) {
                let factor = V::ld(&row[col]).mul(inv);
                for k in col + 1..n {
                    // fma(−factor, u, x), one rounding, as `F::mul_add(-factor, u, x)`.
                    factor
                        .fnmadd(V::ld(&prow[k]), V::ld(&row[k]))
                        .st(&mut row[k]);
                }
                factor.st(&mut row[col]);
            }
        }
    }

    /// Last phase: the singular-pivot check; the steps that failed a check are factorised again by
    /// the scalar kernel (into their lanes).
    #[inline(always)]
    fn finish<V: Simd, const CAP: usize>(
        n: usize,
        ctx: Ctx<'_>,
        sts: &[SpanState],
        grp: &mut Group,
    ) {
        let tiny = V::ld(&grp.tiny);
        let mut ok = grp.ok;
        for p in &grp.pivot[..n] {
            ok &= V::ld(p).gt(tiny);
        }
        // U's rows divided by their pivots (`U' = D⁻¹ U`, as `Group::factor_scalar`).
        for r in 0..n {
            let inv = V::ld(&grp.invd[r]);
            for x in &mut grp.lu[r * n + r + 1..r * n + n] {
                V::ld(x).mul(inv).st(x);
            }
        }
        for (s, &st) in sts.iter().take(LANES).enumerate() {
            if ok & (1 << s) != 0 {
                grp.pivoted[s] = false;
                grp.w[s] = grp.co[s].w;
            } else {
                grp.factor_scalar::<Fused, CAP>(n, ctx, st, s);
            }
        }
    }
}

/// The state `q, q̇, q̈, α_acc` of the integrator.
struct State<'a> {
    q: &'a mut [f64],
    qd: &'a mut [f64],
    qdd: &'a mut [f64],
    acc: &'a mut [f64],
}

/// Advance the state by one prepared step (step `s` of group `grp`): predictors, right-hand side
/// `f − C q̇* − K q*`, the two triangular solves with the stored factors, and the update. This is the
/// only state-dependent part of a step. Works on stack copies of the state (`CAP ≥ n`), so that the
/// compiler sees no aliasing between the state and the plan.
#[inline(always)]
fn apply_step<F: MulAdd, const CAP: usize>(
    n: usize,
    ctx: Ctx<'_>,
    grp: &Group,
    s: usize,
    state: State<'_>,
) -> Result<(), StepFailure> {
    let Ctx { g, tab, sys, c } = ctx;
    let nn = n * n;
    let (lu, invd) = (&grp.lu[..nn], &grp.invd[..n]);
    let w = grp.w[s];
    let load = |x: &[f64]| {
        let mut y = [0.0; CAP];
        y[..n].copy_from_slice(&x[..n]);
        y
    };
    let (q, qd, qdd, acc) = (
        load(state.q),
        load(state.qd),
        load(state.qdd),
        load(state.acc),
    );
    let (bt, dt, et) = (&tab.bt[..nn], &tab.dt[..nn], &tab.et[..nn]);
    let s_diag = &tab.s_diag[..n];
    let b_vec = &g.b_vec[..n];

    // Predictors (everything known at t_n): α_acc_{n+1} = cfac q̈_{n+1} + r_a.
    let mut dpred = [0.0; CAP];
    let mut vpred = [0.0; CAP];
    let mut r_a = [0.0; CAP];
    for i in 0..n {
        r_a[i] = F::mul_add(c.af, qdd[i], -c.am * acc[i]);
        let d = F::mul_add(c.h, qd[i], q[i]);
        dpred[i] = F::mul_add(c.hhb, r_a[i], F::mul_add(c.hh_half_mb, acc[i], d));
        vpred[i] = F::mul_add(c.hg, r_a[i], F::mul_add(c.h_1mg, acc[i], qd[i]));
    }

    // rhs = f − C q̇* − K q*: C q̇* + K q* = B (c_b q̇* + k_b q*) + D (k_d q*) + S (c_s q̇* + k_s q*)
    //       + E (k_e q*) + e c_car q̇*_1. The three dense products are accumulated column by column
    //       (contiguous columns of Bᵀ, Dᵀ, Eᵀ), even and odd columns apart: six independent sums
    //       of half the length (a shorter dependency chain).
    let mut wb = [[0.0; CAP]; 2];
    let mut wd = [[0.0; CAP]; 2];
    let mut we = [[0.0; CAP]; 2];
    for i in 0..n {
        let (dq, vq) = (dpred[i], vpred[i]);
        let (xb, xd, xe) = (F::mul_add(w.c_b, vq, w.k_b * dq), w.k_d * dq, w.k_e * dq);
        let (cb, cd, ce) = (
            &bt[i * n..i * n + n],
            &dt[i * n..i * n + n],
            &et[i * n..i * n + n],
        );
        let h = i % 2;
        for j in 0..n {
            wb[h][j] = F::mul_add(cb[j], xb, wb[h][j]);
            wd[h][j] = F::mul_add(cd[j], xd, wd[h][j]);
            we[h][j] = F::mul_add(ce[j], xe, we[h][j]);
        }
    }
    let mut rhs = [0.0; CAP];
    for j in 0..n {
        let sj = F::mul_add(w.c_s, vpred[j], w.k_s * dpred[j]);
        let dense = (wb[0][j] + wb[1][j]) + (wd[0][j] + wd[1][j]) + (we[0][j] + we[1][j]);
        rhs[j] = F::mul_add(-s_diag[j], sj, w.wg * b_vec[j]) - dense;
    }
    rhs[0] += w.f_car - sys.c_car * vpred[0];

    // Solve P J x = P rhs: row order, then L (unit lower) forward and U' backward.
    let perm = grp.pivoted[s].then(|| &grp.perm[s * n..(s + 1) * n]);
    lu_solve_factored::<F, CAP>(
        n,
        |r, k| lu[r * n + k].0[s],
        |k| invd[k].0[s],
        perm,
        &mut rhs,
    );

    let (gp, bp) = (c.gp, c.bp);
    let mut finite = true;
    for i in 0..n {
        let x = rhs[i];
        finite &= x.is_finite();
        state.qdd[i] = x;
        state.acc[i] = F::mul_add(c.cfac, x, r_a[i]);
        state.q[i] = F::mul_add(bp, x, dpred[i]);
        state.qd[i] = F::mul_add(gp, x, vpred[i]);
    }
    if finite {
        Ok(())
    } else {
        Err(StepFailure::NonFinite)
    }
}

/// Call the generic kernel `$f::<F, CAP>(n, args…)` with `CAP = n` a compile-time constant for the
/// common mode counts (after inlining every loop has a fixed trip count: fully unrolled, no bounds
/// checks), and `CAP = MAX_MODES` with the runtime `n` otherwise.
macro_rules! with_const_modes {
    ($f:ident::<$F:ty>($n:expr $(, $arg:expr)*)) => {
        match $n {
            1 => $f::<$F, 1>(1 $(, $arg)*),
            2 => $f::<$F, 2>(2 $(, $arg)*),
            4 => $f::<$F, 4>(4 $(, $arg)*),
            6 => $f::<$F, 6>(6 $(, $arg)*),
            8 => $f::<$F, 8>(8 $(, $arg)*),
            10 => $f::<$F, 10>(10 $(, $arg)*),
            12 => $f::<$F, 12>(12 $(, $arg)*),
            16 => $f::<$F, 16>(16 $(, $arg)*),
            24 => $f::<$F, 24>(24 $(, $arg)*),
            32 => $f::<$F, 32>(32 $(, $arg)*),
            n => $f::<$F, MAX_MODES>(n $(, $arg)*),
        }
    };
}

/// [`MulAdd::factor_phase`] for a mode count (see [`with_const_modes`]).
#[inline(always)]
fn factor_phase_n<F: MulAdd, const CAP: usize>(
    n: usize,
    ctx: Ctx<'_>,
    next: Next<'_>,
    grp: &mut Group,
) {
    F::factor_phase::<CAP>(n, ctx, next.sts, next.phase, grp)
}

/// A phase of factorising the next group: its span states, the phase and the plan group.
#[derive(Clone, Copy)]
struct Next<'a> {
    sts: &'a [SpanState],
    phase: usize,
    grp: usize,
}

/// Apply step `s` of plan group `g` to the state ([`apply_step`]), then run one phase of
/// factorising the next group, if any — independent work placed right after the state-dependent
/// chain so the processor can overlap the two.
#[inline(always)]
fn step_and_factor<F: MulAdd>(
    ctx: Ctx<'_>,
    plan: &mut Plan,
    k: Option<((usize, usize), State<'_>)>,
    next: Option<Next<'_>>,
) -> Result<(), StepFailure> {
    let n = ctx.g.n;
    let r = match k {
        Some(((g, s), state)) => {
            let grp = &plan.groups[g];
            with_const_modes!(apply_step::<F>(n, ctx, grp, s, state))
        }
        None => Ok(()),
    };
    if let Some(next) = next {
        let grp = &mut plan.groups[next.grp];
        with_const_modes!(factor_phase_n::<F>(n, ctx, next, grp));
    }
    r
}

/// [`step_and_factor`] compiled with AVX2 + FMA (selected at run time; same formulas, fused
/// multiply-adds, the factorisation vectorised across steps).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_and_factor_fma(
    ctx: Ctx<'_>,
    plan: &mut Plan,
    k: Option<((usize, usize), State<'_>)>,
    next: Option<Next<'_>>,
) -> Result<(), StepFailure> {
    step_and_factor::<Fused>(ctx, plan, k, next)
}

/// [`step_and_factor`] compiled with AVX-512F (bit for bit the AVX2 + FMA kernel's arithmetic).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn step_and_factor_avx512(
    ctx: Ctx<'_>,
    plan: &mut Plan,
    k: Option<((usize, usize), State<'_>)>,
    next: Option<Next<'_>>,
) -> Result<(), StepFailure> {
    step_and_factor::<Fused512>(ctx, plan, k, next)
}

/// Pivot magnitude below which the effective matrix is treated as singular (relative to its largest
/// entry), as in [`super::assembly::solve_in_place`].
const SINGULAR_PIVOT_REL: f64 = 1e-14;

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
        // The portable fallback is what CPUs without AVX2 run; check the vectorised kernels against
        // it on a damped moving span (dense non-symmetric effective matrix) for several mode
        // counts, including ones without a compile-time specialisation (3, 7, 20). The AVX2 and
        // AVX-512 kernels do the same fused operations, so they must agree bit for bit.
        let s = RopeSystem {
            eta: 0.003,
            rho_c: 0.58,
            f: 500.0,
            c_car: 100.0,
            ..sys()
        };
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let sts: Vec<SpanState> = (0..2000)
            .map(|k| SpanState {
                l: 100.0 - 6.0 * 0.002 * (k + 1) as f64,
                v: -6.0,
                a: if k < 500 { -1.0 } else { 0.0 },
            })
            .collect();
        for &n in &[1usize, 3, 4, 7, 8, 16, 20, 32] {
            let run = |kernel: Kernel| {
                let mut it = Integrator::new(&s, n, 0.002, p);
                if !it.set_kernel(kernel) {
                    return None;
                }
                it.set_static(SpanState::at_rest(100.0)).unwrap();
                it.advance(&sts, |_, _| Ok::<(), ()>(())).unwrap();
                Some((it.q().to_vec(), it.qdd().to_vec()))
            };
            let (q0, qdd0) = run(Kernel::Portable).unwrap();
            let scale = q0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let qdd_scale = qdd0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let avx2 = run(Kernel::Avx2Fma);
            for (kernel, r) in [
                (Kernel::Avx2Fma, &avx2),
                (Kernel::Avx512, &run(Kernel::Avx512)),
            ] {
                let Some((q, qdd)) = r else { continue };
                for (a, b) in q.iter().zip(&q0) {
                    assert!(
                        (a - b).abs() <= KERNEL_AGREEMENT_REL * scale,
                        "{kernel:?} n={n}: {a} vs {b}"
                    );
                }
                for (a, b) in qdd.iter().zip(&qdd0) {
                    assert!((a - b).abs() <= KERNEL_AGREEMENT_REL * qdd_scale, "n={n}");
                }
                if let Some(avx2) = &avx2 {
                    assert_eq!(&avx2.0, q, "{kernel:?} n={n}: not bitwise the AVX2 kernel");
                    assert_eq!(&avx2.1, qdd);
                }
            }
        }
        // The default is the fastest kernel the CPU supports.
        let best = [Kernel::Avx512, Kernel::Avx2Fma, Kernel::Portable]
            .into_iter()
            .find(|k| k.is_supported())
            .unwrap();
        assert_eq!(Integrator::new(&s, 8, 0.002, p).kernel(), best);
    }

    #[test]
    fn lu_factors_solve_manufactured_systems_and_pivot() {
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
            let mut m1 = [[0.0; 8]; 8];
            for r in 0..n {
                m1[r][..n].copy_from_slice(&m0[r * n..r * n + n]);
            }
            let (mut invd, mut perm, mut r1) = ([0.0; 8], [0; 8], [0.0; 8]);
            r1[..n].copy_from_slice(&b);
            let pivoted = lu_factor::<Plain, 8>(n, &mut m1, &mut invd, &mut perm).unwrap();
            assert!(pivoted, "a zero leading entry needs a row swap");
            // The solver takes U with its rows divided by the pivots.
            let lu = |r: usize, k: usize| {
                if k > r {
                    m1[r][k] * invd[r]
                } else {
                    m1[r][k]
                }
            };
            lu_solve_factored::<Plain, 8>(n, lu, |k| invd[k], Some(&perm), &mut r1);
            for i in 0..n {
                assert!((r1[i] - x[i]).abs() < 1e-12 * x[i].abs(), "n={n} i={i}");
            }
        }
        let (mut invd, mut perm) = ([0.0; 2], [0; 2]);
        let mut sing = [[1.0, 2.0], [2.0, 4.0]];
        assert!(lu_factor::<Plain, 2>(2, &mut sing, &mut invd, &mut perm).is_err());
        let mut nan = [[f64::NAN, 1.0], [1.0, 1.0]];
        assert!(lu_factor::<Plain, 2>(2, &mut nan, &mut invd, &mut perm).is_err());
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

    /// Residual of the equation of motion `M q̈ + C q̇ + K q − f` at span state `st`, relative to the
    /// largest term (the Arnold–Brüls form satisfies it at every step, to rounding).
    fn motion_residual(it: &Integrator, st: SpanState) -> f64 {
        let n = it.modes();
        let asm = it.galerkin().assemble(&it.sys, st);
        let (q, qd, qdd) = (it.q(), it.qd(), it.qdd());
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for j in 0..n {
            let mut r = -asm.f[j];
            scale = scale.max(asm.f[j].abs());
            for i in 0..n {
                let terms = [
                    asm.m[j * n + i] * qdd[i],
                    asm.c[j * n + i] * qd[i],
                    asm.k[j * n + i] * q[i],
                ];
                for t in terms {
                    r += t;
                    scale = scale.max(t.abs());
                }
            }
            worst = worst.max(r.abs());
        }
        worst / scale
    }

    #[test]
    fn every_step_satisfies_the_equation_of_motion_with_and_without_row_exchanges() {
        // A system whose effective matrix needs row exchanges when the span moves fast: light car,
        // soft rope and a long step make the transport term 2 rho v B dominate, and B_10 = 1/π
        // exceeds B_00 = 1/6 (closed forms in `assembly`). Steps alternate between such a state and
        // a span at rest (no exchange), so every group of four mixes both. Each step's q̈ must
        // satisfy M q̈ + C q̇ + K q = f at its span state (the scheme's defining equation) to 1e-12
        // of the largest term, on both kernels.
        const RESIDUAL_REL: f64 = 1e-12;
        let s = RopeSystem {
            m: 1e-3,
            rho: 1.0,
            ea: 1.0,
            eta: 0.0,
            rho_c: 0.0,
            travel: 10.0,
            l_top: 1.0,
            l_pit: 1.0,
            f: 0.0,
            c_car: 0.0,
        };
        let h = 0.1;
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let fast = SpanState {
            l: 1.0,
            v: -100.0,
            a: 0.0,
        };
        // Check the premise: partial pivoting exchanges rows for the fast state, not at rest.
        let it = Integrator::new(&s, 8, h, p);
        let c = Coeffs::new(&p, h);
        let exchanges = |st: SpanState| {
            let asm = it.galerkin().assemble(&s, st);
            let mut jm = [[0.0; 8]; 8];
            for j in 0..8 {
                for i in 0..8 {
                    let k = j * 8 + i;
                    jm[j][i] = asm.m[k] + c.gp * asm.c[k] + c.bp * asm.k[k];
                }
            }
            let (mut invd, mut perm) = ([0.0; 8], [0; 8]);
            lu_factor::<Plain, 8>(8, &mut jm, &mut invd, &mut perm).unwrap()
        };
        assert!(exchanges(fast));
        assert!(!exchanges(SpanState::at_rest(1.0)));

        let sts: Vec<SpanState> = (0..13)
            .map(|k| {
                if k % 2 == 0 {
                    fast
                } else {
                    SpanState::at_rest(1.0)
                }
            })
            .collect();
        for kernel in [Kernel::Portable, Kernel::Avx2Fma] {
            let mut it = Integrator::new(&s, 8, h, p);
            if !it.set_kernel(kernel) {
                continue;
            }
            it.set_static(SpanState::at_rest(1.0)).unwrap();
            let mut steps = 0;
            it.advance(&sts, |k, it| {
                let r = motion_residual(it, sts[k]);
                assert!(r < RESIDUAL_REL, "{kernel:?} step {k}: residual {r:e}");
                steps += 1;
                Ok::<(), ()>(())
            })
            .unwrap();
            assert_eq!(steps, sts.len());
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vectorised_factors_are_bitwise_the_scalar_fused_factors() {
        // The lane kernels claim the exact operations of the scalar fused kernel (`factor_step`)
        // for steps that need no row exchange, and hand the others to it: compare every step's
        // factors, pivots and weights bit for bit, on a group mixing exchange and no-exchange steps
        // and on a short group, for a compile-time and a runtime mode count. (`f64::mul_add` is
        // correctly rounded with or without FMA hardware, so the scalar reference needs no target
        // feature.)
        let s = RopeSystem {
            m: 1e-3,
            rho: 1.0,
            ea: 1.0,
            eta: 0.01,
            rho_c: 0.5,
            travel: 10.0,
            l_top: 1.0,
            l_pit: 1.0,
            f: 3.0,
            c_car: 0.5,
        };
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let fast = |l: f64| SpanState {
            l,
            v: -100.0,
            a: 0.3,
        };
        let slow = |l: f64| SpanState { l, v: 1.0, a: -0.2 };
        for kernel in [Kernel::Avx2Fma, Kernel::Avx512] {
            if !kernel.is_supported() {
                continue;
            }
            for &n in &[8usize, 7] {
                let it = Integrator::new(&s, n, 0.1, p);
                let ctx = Ctx {
                    g: &it.g,
                    tab: &it.tab,
                    sys: &it.sys,
                    c: &it.c,
                };
                let mixed: Vec<SpanState> = (0..LANES)
                    .map(|k| {
                        let l = 1.0 + k as f64;
                        if k % 3 == 0 {
                            fast(l)
                        } else {
                            slow(l)
                        }
                    })
                    .collect();
                for sts in [mixed, vec![slow(5.0), fast(1.5), slow(3.0)]] {
                    let mut plan = Plan::new(n);
                    for phase in 0..PHASES {
                        let next = Next {
                            sts: &sts,
                            phase,
                            grp: 1,
                        };
                        // SAFETY: the kernel's CPU support was checked above.
                        let r = unsafe {
                            match kernel {
                                Kernel::Avx512 => {
                                    step_and_factor_avx512(ctx, &mut plan, None, Some(next))
                                }
                                _ => step_and_factor_fma(ctx, &mut plan, None, Some(next)),
                            }
                        };
                        r.unwrap();
                    }
                    let grp = &plan.groups[1];
                    assert_eq!(grp.failed, None);
                    // Both paths are exercised: the fast spans need row exchanges, the others not.
                    let exchanged = &grp.pivoted[..sts.len()];
                    assert!(exchanged.contains(&true) && exchanged.contains(&false));
                    let mut reference = Group::new(n);
                    for (k, &st) in sts.iter().enumerate() {
                        reference.factor_scalar::<Fused, MAX_MODES>(n, ctx, st, k);
                        let lane = |g: &Group| {
                            let lu: Vec<u64> = g.lu.iter().map(|x| x.0[k].to_bits()).collect();
                            let inv: Vec<u64> = g.invd.iter().map(|x| x.0[k].to_bits()).collect();
                            (
                                lu,
                                inv,
                                g.pivoted[k],
                                g.w[k].k_s.to_bits(),
                                g.w[k].f_car.to_bits(),
                            )
                        };
                        assert_eq!(lane(grp), lane(&reference), "{kernel:?} n={n} step {k}");
                        if grp.pivoted[k] {
                            assert_eq!(
                                &grp.perm[k * n..(k + 1) * n],
                                &reference.perm[k * n..(k + 1) * n]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn advance_is_bitwise_step_by_step() {
        // `advance` factorises groups ahead (vectorised across steps on AVX2) while it applies the
        // previous group; the arithmetic is defined to be that of single steps, so the states must
        // agree bit for bit, for any number of steps (short last groups included).
        let s = RopeSystem {
            eta: 0.003,
            rho_c: 0.58,
            f: 500.0,
            c_car: 100.0,
            ..sys()
        };
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        for &n in &[3usize, 8, 20] {
            let sts: Vec<SpanState> = (0..23)
                .map(|k| SpanState {
                    l: 100.0 - 0.012 * k as f64,
                    v: -6.0,
                    a: -1.0,
                })
                .collect();
            let mut one = Integrator::new(&s, n, 0.002, p);
            one.set_static(SpanState::at_rest(100.0)).unwrap();
            let mut many = one.clone();
            let mut states = Vec::new();
            many.advance(&sts, |_, it| {
                states.push((it.q().to_vec(), it.qdd().to_vec()));
                Ok::<(), ()>(())
            })
            .unwrap();
            for (k, &st) in sts.iter().enumerate() {
                one.step(st).unwrap();
                assert_eq!(one.q(), &states[k].0[..], "n={n} step {k}");
                assert_eq!(one.qdd(), &states[k].1[..], "n={n} step {k}");
            }
        }
    }

    #[test]
    fn singular_step_is_reported_at_its_index_after_the_earlier_steps() {
        // A NaN span in the middle of a run: the steps before it are applied and observed, the
        // failure names its index, and the state is the one after the last good step.
        let s = sys();
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let mut it = Integrator::new(&s, 8, 0.002, p);
        it.set_static(SpanState::at_rest(50.0)).unwrap();
        let mut sts = vec![SpanState::at_rest(50.0); 10];
        sts[6].l = f64::NAN;
        let mut seen = 0;
        let r = it.advance(&sts, |_, _| {
            seen += 1;
            Ok::<(), ()>(())
        });
        assert_eq!(r, Err(AdvanceError::Step(6, StepFailure::Singular)));
        assert_eq!(seen, 6);
        assert!(it.q().iter().all(|x| x.is_finite()));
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
