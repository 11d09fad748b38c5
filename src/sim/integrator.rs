//! Generalised-α time integration (Chung & Hulbert 1993) of a linear system with time-varying
//! matrices, `M(t) x'' + C(t) x' + K(t) x = f(t)`, of any size `n ≤ MAX_DIM`.
//!
//! The integrator knows nothing of what the system models. It takes an **affine matrix family**
//! ([`Family`]): constant matrices `P_k` and load vectors `y_r`, built once, and per step a set of
//! scalar [`Coefficients`] such that
//!
//! ```text
//! M = Σ_k μ_k P_k,   C = Σ_k γ_k P_k,   K = Σ_k κ_k P_k,   f = Σ_r φ_r y_r
//! ```
//!
//! (a term may enter any of `M`, `C`, `K`; its slots say which). Each constant matrix is stored by
//! its structure, found once: a dense block, a diagonal or a list of entries.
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
//! 18): the equation of motion holds exactly at every `t_{n+1}` with the true acceleration `x''_{n+1}`,
//! and an auxiliary acceleration-like vector `α_acc` carries the α-weighting:
//!
//! ```text
//! M_{n+1} x''_{n+1} + C_{n+1} x'_{n+1} + K_{n+1} x_{n+1} = f_{n+1}
//! (1 − alpha_m) α_acc_{n+1} + alpha_m α_acc_n = (1 − alpha_f) x''_{n+1} + alpha_f x''_n
//! x_{n+1}  = x_n + h x'_n + h² [ (1/2 − beta) α_acc_n + beta α_acc_{n+1} ]
//! x'_{n+1} = x'_n + h [ (1 − gamma) α_acc_n + gamma α_acc_{n+1} ]
//! ```
//!
//! For constant matrices this produces exactly the Chung–Hulbert sequence `x_n, x'_n`; it stays
//! second-order accurate for time-varying coefficients and gives accelerations consistent with the
//! equation at every output time. Each step solves one non-symmetric system
//! `J x''_{n+1} = f − C x'* − K x*`, `J = M + h gamma c C + h² beta c K`,
//! `c = (1 − alpha_f)/(1 − alpha_m)`, by Gaussian elimination with threshold partial pivoting
//! ([`super::linalg`]), inside the envelope of the family's sparsity pattern (two spans meet only in
//! the sheave row and column: a third of the dense work at 2 × 8 modes); `J` is the family's sum
//! with the weights `μ_k + h gamma c γ_k + h² beta c κ_k`.
//!
//! # How a run of steps is computed
//!
//! `J` depends on the step's coefficients only, never on the state. [`Solver::advance`] therefore
//! takes the steps in groups of eight: while one group is applied step after step (the
//! state-dependent part: predictors, right-hand side, forward substitution with `L`, backward with
//! `U' = D⁻¹ U`), the next group's eight matrices are assembled and factorised in eight phases
//! interleaved with those steps, so the processor overlaps the independent work with the serial
//! chain. Two groups of factors are then in use at once; where they would fill too much of the L1
//! data cache ([`OVERLAP_BUDGET_BYTES`]: two spans and the sheave) each group is factorised first
//! and then applied, from one buffer that stays in the cache. With AVX2 + FMA or AVX-512 the eight
//! factorisations run together, one per vector lane (a batched LU), without row exchanges; a step whose matrix would need one (the threshold rule
//! rejecting a diagonal pivot) or is singular is factorised again by the scalar kernel, so the factors are
//! bit for bit those of the scalar fused kernel in every case (checked in the tests). The kernels
//! differ only in the rounding of `a b + c` ([`Kernel`]). The vector code is reachable only through
//! CPU-feature tokens ([`Avx2FmaToken`], [`Avx512Token`]), which exist only where the running CPU
//! has the features.

// Index loops mirror the matrix formulas (j: row, i: column).
#![allow(clippy::needless_range_loop)]

use super::linalg::{
    lu_factor, lu_solve_factored, Envelope, Layout, MulAdd, Plain, SINGULAR_PIVOT_REL,
};

/// Largest system the kernels take [-]: two spans of the problem file's highest mode count
/// ([`crate::problem::MAX_MODES`]) and the sheave coordinate.
pub const MAX_DIM: usize = 2 * crate::problem::MAX_MODES as usize + 1;

/// Coefficient slots per step [-] (the coupled two-span model uses 26).
pub const MAX_COEFFS: usize = 32;

/// Entries of a constant matrix smaller than this fraction of its largest entry are structural
/// zeros [-]: quadrature rounding (about 1e-16 relative) of entries that vanish in closed form.
const STRUCTURAL_ZERO_REL: f64 = 1e-12;

/// The scalar coefficients of one step: slot values, laid out by whoever builds the [`Family`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients(pub [f64; MAX_COEFFS]);

impl Default for Coefficients {
    fn default() -> Coefficients {
        Coefficients([0.0; MAX_COEFFS])
    }
}

/// How a constant matrix of a [`Family`] is stored (chosen from its non-zero entries).
#[derive(Debug, Clone, PartialEq)]
pub enum Pattern {
    /// A dense block: rows `r0 .. r0 + rows`, columns `c0 .. c0 + cols`; `data` row-major,
    /// `t` its transpose (row-major `cols × rows`).
    Dense {
        /// First row.
        r0: usize,
        /// First column.
        c0: usize,
        /// Rows of the block.
        rows: usize,
        /// Columns of the block.
        cols: usize,
        /// Entries, row-major.
        data: Vec<f64>,
        /// The transpose, row-major.
        t: Vec<f64>,
    },
    /// A diagonal matrix (`n` entries).
    Diagonal(Vec<f64>),
    /// Isolated entries `(row, column, value)`.
    Sparse(Vec<(usize, usize, f64)>),
}

/// One constant matrix of a [`Family`] and the coefficient slots that weight it in `M`, `C`, `K`.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// The matrix.
    pub pattern: Pattern,
    /// Slot of its weight in `M`, if it enters `M`.
    pub mass: Option<usize>,
    /// Slot of its weight in `C`.
    pub damping: Option<usize>,
    /// Slot of its weight in `K`.
    pub stiffness: Option<usize>,
}

/// An affine family of `n × n` systems (see the module doc), built once.
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    n: usize,
    terms: Vec<Term>,
    loads: Vec<(Vec<f64>, usize)>,
    /// Terms stored as a dense block covering the whole matrix, in order (summed first, in one
    /// pass per entry, when the effective matrix is assembled).
    full: Vec<usize>,
    /// The other terms, in order.
    rest: Vec<usize>,
    /// Full dense terms that enter `C` or `K` (at most [`MAX_STACKED`]).
    stacked: Vec<usize>,
    /// Their transposes, one after the other (`n × n` each, row `i` = column `i`).
    stack_t: Vec<f64>,
    /// Diagonal terms that enter `C` or `K`.
    diag_terms: Vec<usize>,
    /// Their diagonals, one after the other (`n` each).
    diag_t: Vec<f64>,
    /// Per diagonal term: the index range of its non-zero entries (the right-hand side skips the
    /// rest: each would add an exact zero).
    diag_range: Vec<(usize, usize)>,
    /// The other terms that enter `C` or `K` (neither stacked nor diagonal).
    others_ck: Vec<usize>,
    /// The load vectors, one after the other (`n` each), and their slots.
    load_t: Vec<f64>,
    load_slots: Vec<usize>,
    /// Per load vector: the index range of its non-zero entries.
    load_range: Vec<(usize, usize)>,
}

/// Full dense terms entering `C` or `K` whose products the right-hand side fuses [-].
const MAX_STACKED: usize = 8;

/// Full dense terms the effective-matrix assembly sums in one pass [-] (more go with the others).
const MAX_FULL: usize = 8;

/// `M, C, K` (row-major `n × n`) and `f` (length `n`) of one step.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembled {
    /// Size `n`.
    pub n: usize,
    /// Mass matrix.
    pub m: Vec<f64>,
    /// Damping matrix.
    pub c: Vec<f64>,
    /// Stiffness matrix.
    pub k: Vec<f64>,
    /// Load vector.
    pub f: Vec<f64>,
}

impl Family {
    /// An empty family of size `n` (`1 ≤ n ≤ MAX_DIM`).
    ///
    /// # Panics
    /// If `n` is outside `1 ..= MAX_DIM` (callers check sizes first).
    pub fn new(n: usize) -> Family {
        assert!(
            (1..=MAX_DIM).contains(&n),
            "system size {n}: 1 to {MAX_DIM}"
        );
        Family {
            n,
            terms: Vec::new(),
            loads: Vec::new(),
            full: Vec::new(),
            rest: Vec::new(),
            stacked: Vec::new(),
            stack_t: Vec::new(),
            diag_terms: Vec::new(),
            diag_t: Vec::new(),
            diag_range: Vec::new(),
            others_ck: Vec::new(),
            load_t: Vec::new(),
            load_slots: Vec::new(),
            load_range: Vec::new(),
        }
    }

    /// Size `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The terms.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// Add the constant matrix `p` (row-major `n × n`) weighted by the coefficients in the given
    /// slots (`None`: it does not enter that matrix). Entries below `STRUCTURAL_ZERO_REL` (1e-12) of the
    /// largest are dropped; the storage follows the rest. A zero matrix adds nothing.
    ///
    /// # Panics
    /// If `p` has fewer than `n²` entries or a slot is `MAX_COEFFS` or more.
    pub fn add(
        &mut self,
        p: &[f64],
        mass: Option<usize>,
        damping: Option<usize>,
        stiffness: Option<usize>,
    ) {
        let n = self.n;
        assert!(
            p.len() >= n * n,
            "matrix of {} entries for n = {n}",
            p.len()
        );
        for s in [mass, damping, stiffness].into_iter().flatten() {
            assert!(s < MAX_COEFFS, "slot {s}");
        }
        let scale = p[..n * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let nz = |r: usize, c: usize| p[r * n + c].abs() > STRUCTURAL_ZERO_REL * scale;
        let entries: Vec<(usize, usize, f64)> = (0..n * n)
            .filter(|&k| nz(k / n, k % n))
            .map(|k| (k / n, k % n, p[k]))
            .collect();
        if entries.is_empty() {
            return;
        }
        let pattern = if entries.iter().all(|&(r, c, _)| r == c) {
            let mut d = vec![0.0; n];
            for &(r, _, v) in &entries {
                d[r] = v;
            }
            Pattern::Diagonal(d)
        } else {
            let r0 = entries.iter().map(|e| e.0).min().unwrap_or(0);
            let r1 = entries.iter().map(|e| e.0).max().unwrap_or(0) + 1;
            let c0 = entries.iter().map(|e| e.1).min().unwrap_or(0);
            let c1 = entries.iter().map(|e| e.1).max().unwrap_or(0) + 1;
            let (rows, cols) = (r1 - r0, c1 - c0);
            // Dense when at least half the block is filled (a dense row of the block costs one
            // vector operation per entry; a sparse entry a scalar one).
            if 2 * entries.len() >= rows * cols {
                let mut data = vec![0.0; rows * cols];
                let mut t = vec![0.0; rows * cols];
                for &(r, c, v) in &entries {
                    data[(r - r0) * cols + (c - c0)] = v;
                    t[(c - c0) * rows + (r - r0)] = v;
                }
                Pattern::Dense {
                    r0,
                    c0,
                    rows,
                    cols,
                    data,
                    t,
                }
            } else {
                Pattern::Sparse(entries)
            }
        };
        let k = self.terms.len();
        let full = self.full.len() < MAX_FULL
            && matches!(pattern, Pattern::Dense { rows, cols, .. } if rows == n && cols == n);
        if full {
            self.full.push(k);
            if (damping.is_some() || stiffness.is_some()) && self.stacked.len() < MAX_STACKED {
                if let Pattern::Dense { t, .. } = &pattern {
                    self.stacked.push(k);
                    self.stack_t.extend_from_slice(t);
                }
            }
        } else {
            self.rest.push(k);
        }
        if damping.is_some() || stiffness.is_some() {
            if let Pattern::Diagonal(d) = &pattern {
                self.diag_terms.push(k);
                self.diag_t.extend_from_slice(d);
                self.diag_range.push(nonzero_range(d));
            } else if !self.stacked.contains(&k) {
                self.others_ck.push(k);
            }
        }
        self.terms.push(Term {
            pattern,
            mass,
            damping,
            stiffness,
        });
    }

    /// Add the load vector `y` (length `n`) weighted by slot `slot`.
    ///
    /// # Panics
    /// If `y` is shorter than `n` or the slot is `MAX_COEFFS` or more.
    pub fn add_load(&mut self, y: &[f64], slot: usize) {
        assert!(y.len() >= self.n && slot < MAX_COEFFS);
        self.loads.push((y[..self.n].to_vec(), slot));
        self.load_t.extend_from_slice(&y[..self.n]);
        self.load_slots.push(slot);
        self.load_range.push(nonzero_range(&y[..self.n]));
    }

    /// The [`Envelope`] of the effective matrices' pattern: the union of the terms' stored entries
    /// (a dense block counts its non-zero entries), eliminated symbolically. Allocates.
    pub fn envelope(&self) -> Envelope {
        let n = self.n;
        let mut nz = vec![false; n * n];
        for t in &self.terms {
            t.pattern.for_each_entry(n, |r, c, v| {
                if v != 0.0 {
                    nz[r * n + c] = true;
                }
            });
        }
        Envelope::from_pattern(n, |r, c| nz[r * n + c])
    }

    /// `M, C, K, f` for the coefficients `c` (allocates; for set-up, tests and diagnostics).
    pub fn assemble(&self, c: &Coefficients) -> Assembled {
        let n = self.n;
        let (mut m, mut cm, mut k) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
        for t in &self.terms {
            for (dst, slot) in [
                (&mut m, t.mass),
                (&mut cm, t.damping),
                (&mut k, t.stiffness),
            ] {
                if let Some(s) = slot {
                    t.pattern.add_scaled(n, c.0[s], dst);
                }
            }
        }
        let mut f = vec![0.0; n];
        for (y, s) in &self.loads {
            for j in 0..n {
                f[j] += c.0[*s] * y[j];
            }
        }
        Assembled { n, m, c: cm, k, f }
    }
}

/// The index range from the first to one past the last non-zero entry of `v` (empty if none).
///
/// The right-hand side skips the entries outside it: `fma(w, 0, r) = r + (±0) = r` for finite `w`
/// and `r ≠ −0`, and an entry of the right-hand side is never `−0` (it starts at `+0`; a rounded sum
/// is `−0` only if both terms are, or if a negative product underflows below the smallest subnormal,
/// about 5e-324), so the skipped operations change no bit.
fn nonzero_range(v: &[f64]) -> (usize, usize) {
    match v.iter().position(|&x| x != 0.0) {
        Some(a) => (
            a,
            v.len() - v.iter().rev().position(|&x| x != 0.0).unwrap_or(0),
        ),
        None => (0, 0),
    }
}

impl Pattern {
    /// `dst += w P` (row-major `n × n`).
    fn add_scaled(&self, n: usize, w: f64, dst: &mut [f64]) {
        self.for_each_entry(n, |r, c, v| dst[r * n + c] += w * v);
    }

    /// Call `f(row, column, value)` for every stored entry (a dense block's zeros included), row by
    /// row within a block.
    fn for_each_entry(&self, n: usize, mut f: impl FnMut(usize, usize, f64)) {
        match self {
            Pattern::Dense {
                r0,
                c0,
                rows,
                cols,
                data,
                ..
            } => {
                for r in 0..*rows {
                    for c in 0..*cols {
                        f(r0 + r, c0 + c, data[r * cols + c]);
                    }
                }
            }
            Pattern::Diagonal(d) => {
                for i in 0..n {
                    f(i, i, d[i]);
                }
            }
            Pattern::Sparse(e) => {
                for &(r, c, v) in e {
                    f(r, c, v);
                }
            }
        }
    }
}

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

/// Which compiled variant of the step kernel a [`Solver`] runs. All evaluate the same formulas in
/// the same order; the vectorised ones fuse multiply-adds, so they agree with the portable one to
/// rounding, not bitwise.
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
        Dispatch::new(self).is_some()
    }
}

/// Proof that the running CPU has AVX2 and FMA (only [`Avx2FmaToken::new`] makes one).
#[derive(Debug, Clone, Copy)]
pub struct Avx2FmaToken(());

impl Avx2FmaToken {
    /// A token if the running CPU has AVX2 and FMA.
    pub fn new() -> Option<Avx2FmaToken> {
        #[cfg(target_arch = "x86_64")]
        {
            let ok = std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma");
            ok.then_some(Avx2FmaToken(()))
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            None
        }
    }
}

/// Proof that the running CPU has AVX-512F, AVX2 and FMA (only [`Avx512Token::new`] makes one).
#[derive(Debug, Clone, Copy)]
pub struct Avx512Token(());

impl Avx512Token {
    /// A token if the running CPU has AVX-512F, AVX2 and FMA.
    pub fn new() -> Option<Avx512Token> {
        #[cfg(target_arch = "x86_64")]
        {
            let ok =
                std::arch::is_x86_feature_detected!("avx512f") && Avx2FmaToken::new().is_some();
            ok.then_some(Avx512Token(()))
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            None
        }
    }
}

/// The kernel in use, with the proof of its CPU features.
#[derive(Debug, Clone, Copy)]
enum Dispatch {
    Portable,
    // The tokens are only read on x86-64 (the only target with vector kernels).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    Avx2(Avx2FmaToken),
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    Avx512(Avx512Token),
}

impl Dispatch {
    fn new(k: Kernel) -> Option<Dispatch> {
        match k {
            Kernel::Portable => Some(Dispatch::Portable),
            Kernel::Avx2Fma => Avx2FmaToken::new().map(Dispatch::Avx2),
            Kernel::Avx512 => Avx512Token::new().map(Dispatch::Avx512),
        }
    }

    fn kernel(self) -> Kernel {
        match self {
            Dispatch::Portable => Kernel::Portable,
            Dispatch::Avx2(_) => Kernel::Avx2Fma,
            Dispatch::Avx512(_) => Kernel::Avx512,
        }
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

/// The integrator state and its preallocated work buffers for one [`Family`].
#[derive(Debug, Clone)]
pub struct Solver {
    /// The system family.
    fam: Family,
    /// Scheme coefficients for `h` and the parameters.
    c: Coeffs,
    /// The scheme's parameters (for a change of step).
    params: GenAlpha,
    /// Coordinates `x`.
    q: Vec<f64>,
    /// `x'`.
    qd: Vec<f64>,
    /// `x''`.
    qdd: Vec<f64>,
    /// Auxiliary α-acceleration.
    acc: Vec<f64>,
    /// Factorised effective matrices of the steps being advanced.
    plan: Plan,
    /// How the lane kernel assembles the effective matrices.
    prog: Program,
    /// The kernel variant in use.
    kernel: Dispatch,
    /// Factorise the next group while applying one ([`OVERLAP_BUDGET_BYTES`]), else one group after
    /// another.
    overlap: bool,
}

/// Largest memory of the two groups of factors that [`Solver::advance`] keeps in use at once (the
/// group being applied and the next, being factorised, interleaved) \[B\]: a third of a 32 KiB L1
/// data cache, which also holds the family's arrays and the steps' coefficients. Beyond it a group is
/// factorised and then applied, one at a time. Measured on the seed trip (AVX2): one span of 8 modes
/// (2 × 4 KiB) is 5 % faster interleaved; two spans and the sheave (2 × 10.3 KiB) are 5–7 % faster one
/// group after another, with half the L1 misses (cachegrind, 32 KiB 8-way: 3.45 M → 1.66 M a trip).
pub const OVERLAP_BUDGET_BYTES: usize = 12 * 1024;

/// Why [`Solver::advance`] stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdvanceError<E> {
    /// Step `k` (index into the coefficient sets) failed; the state is the one after step `k − 1`.
    Step(usize, StepFailure),
    /// The observer returned an error after step `k`.
    Observer(usize, E),
}

impl Solver {
    /// A new integrator of the family `fam` at `x = x' = x'' = 0` (call [`Solver::set_static`] or
    /// [`Solver::set_state`] next), step `h > 0`. Uses [`Kernel::detect`].
    pub fn new(fam: Family, h: f64, p: GenAlpha) -> Solver {
        let n = fam.n;
        let z = vec![0.0; n];
        let env = fam.envelope();
        let plan = Plan::new(&env, fam.terms.len());
        let prog = Program::new(&fam, &env);
        let factors = 2 * std::mem::size_of_val(&plan.groups[0].lu[..]);
        Solver {
            fam,
            c: Coeffs::new(&p, h),
            params: p,
            q: z.clone(),
            qd: z.clone(),
            qdd: z.clone(),
            acc: z,
            plan,
            prog,
            kernel: Dispatch::new(Kernel::detect()).unwrap_or(Dispatch::Portable),
            overlap: factors <= OVERLAP_BUDGET_BYTES,
        }
    }

    /// Take steps of `h > 0` from the next [`Solver::advance`] on (the state carries over: the scheme
    /// is one-step). Setting the current step again changes nothing.
    pub fn set_step(&mut self, h: f64) {
        if h != self.c.h {
            self.c = Coeffs::new(&self.params, h);
        }
    }

    /// The kernel variant in use.
    pub fn kernel(&self) -> Kernel {
        self.kernel.kernel()
    }

    /// Select the kernel variant (for tests and benchmarks). Returns `false`, and keeps the current
    /// one, if the running CPU does not support `k`.
    pub fn set_kernel(&mut self, k: Kernel) -> bool {
        match Dispatch::new(k) {
            Some(d) => {
                self.kernel = d;
                true
            }
            None => false,
        }
    }

    /// The family.
    pub fn family(&self) -> &Family {
        &self.fam
    }

    /// Coordinates `x`.
    #[inline]
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// `x'`.
    #[inline]
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// `x''` (satisfies the equation of motion at the current time).
    #[inline]
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// Static equilibrium for the coefficients `co`: `K x = f`, `x' = 0`, then `x''` from the
    /// equation of motion.
    pub fn set_static(&mut self, co: &Coefficients) -> Result<(), StepFailure> {
        let asm = self.fam.assemble(co);
        let mut k = asm.k;
        let mut q = asm.f;
        if !super::linalg::solve_in_place(self.fam.n, &mut k, &mut q) {
            return Err(StepFailure::Singular);
        }
        let qd = vec![0.0; self.fam.n];
        self.set_state(co, &q, &qd)
    }

    /// Set `x`, `x'` for the coefficients `co` and compute the consistent `x'' = M⁻¹ (f − C x' −
    /// K x)`; the auxiliary acceleration starts equal to `x''`.
    pub fn set_state(
        &mut self,
        co: &Coefficients,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), StepFailure> {
        let n = self.fam.n;
        let asm = self.fam.assemble(co);
        self.q.copy_from_slice(&q[..n]);
        self.qd.copy_from_slice(&qd[..n]);
        let mut r = asm.f.clone();
        for j in 0..n {
            for i in 0..n {
                r[j] -= asm.c[j * n + i] * qd[i] + asm.k[j * n + i] * q[i];
            }
        }
        let mut m = asm.m;
        if !super::linalg::solve_in_place(n, &mut m, &mut r) {
            return Err(StepFailure::Singular);
        }
        if r.iter().any(|x| !x.is_finite()) {
            return Err(StepFailure::NonFinite);
        }
        self.qdd.copy_from_slice(&r);
        self.acc.copy_from_slice(&r);
        Ok(())
    }

    /// Advance one step `h` to the coefficients `co` (at `t_{n+1}`). No allocation. For a run of
    /// steps [`Solver::advance`] is faster and gives bit-for-bit the same states.
    pub fn step(&mut self, co: &Coefficients) -> Result<(), StepFailure> {
        self.advance(std::slice::from_ref(co), |_, _| Ok::<(), ()>(()))
            .map_err(|e| match e {
                AdvanceError::Step(_, f) => f,
                AdvanceError::Observer(..) => unreachable!("the observer never fails"),
            })
    }

    /// Advance one step per coefficient set of `cos` (at `t_{n+1}, t_{n+2}, …`), calling
    /// `after(k, self)` after step `k`. No allocation.
    ///
    /// The steps go in groups of eight: while the steps of one group are applied one after another
    /// (the state-dependent chain: right-hand side and two triangular solves), the next group's
    /// matrices are assembled and factorised, one of eight slices after each step — independent work
    /// the processor overlaps with the chain (or, for large systems, each group is factorised and
    /// then applied: [`OVERLAP_BUDGET_BYTES`]). With AVX2 + FMA or AVX-512 the eight factorisations
    /// of a group run together, one per vector lane (see the module doc). The arithmetic is exactly
    /// that of one [`Solver::step`] after another.
    pub fn advance<E>(
        &mut self,
        cos: &[Coefficients],
        mut after: impl FnMut(usize, &Solver) -> Result<(), E>,
    ) -> Result<(), AdvanceError<E>> {
        // Interleaved: group `g` is applied while group `1 − g` is factorised, one phase after
        // each step. In turn: each group in plan group 0, factorised (all phases), then applied.
        let overlap = self.overlap;
        let mut groups = cos.chunks(LANES);
        let Some(mut cur) = groups.next() else {
            return Ok(());
        };
        // Factorisation only: cannot fail (a singular matrix is recorded in the group).
        let first = Next {
            cos: cur,
            phase: 0,
            to: PHASES,
            grp: 0,
        };
        let _ = self.step_slot(None, Some(first));
        let (mut g, mut base) = (0, 0);
        loop {
            let upcoming = groups.next();
            let ahead = if overlap { upcoming } else { None };
            for s in 0..cur.len() {
                if self.plan.groups[g].failed == Some(s) {
                    return Err(AdvanceError::Step(base + s, StepFailure::Singular));
                }
                let next = ahead.map(|cos| Next {
                    cos,
                    phase: s,
                    to: s + 1,
                    grp: 1 - g,
                });
                self.step_slot(Some((g, s, &cur[s])), next)
                    .map_err(|e| AdvanceError::Step(base + s, e))?;
                after(base + s, self).map_err(|e| AdvanceError::Observer(base + s, e))?;
            }
            let Some(nx) = upcoming else {
                return Ok(());
            };
            // The phases of the next group still to run: all of them in turn, those a short group
            // (the last) left when interleaved.
            let (from, grp) = if overlap { (cur.len(), 1 - g) } else { (0, g) };
            if from < PHASES {
                let next = Next {
                    cos: nx,
                    phase: from,
                    to: PHASES,
                    grp,
                };
                let _ = self.step_slot(None, Some(next));
            }
            base += cur.len();
            cur = nx;
            g = grp;
        }
    }

    /// Apply step `s` of plan group `g` (if any, with its coefficients) to the state, then run the
    /// factorisation phases `next` (if any).
    #[inline]
    fn step_slot(
        &mut self,
        k: Option<(usize, usize, &Coefficients)>,
        next: Option<Next<'_>>,
    ) -> Result<(), StepFailure> {
        let ctx = Ctx {
            fam: &self.fam,
            c: &self.c,
            prog: &self.prog,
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
        let small = CONST_DIMS.contains(&self.fam.n);
        let plan = &mut self.plan;
        match (self.kernel, small) {
            // SAFETY (all four): the token proves the running CPU has the kernel's features.
            #[cfg(target_arch = "x86_64")]
            (Dispatch::Avx512(tok), true) => unsafe {
                step_and_factor_avx512(tok, ctx, plan, k, next)
            },
            #[cfg(target_arch = "x86_64")]
            (Dispatch::Avx512(tok), false) => unsafe {
                step_and_factor_avx512_big(tok, ctx, plan, k, next)
            },
            #[cfg(target_arch = "x86_64")]
            (Dispatch::Avx2(tok), true) => unsafe { step_and_factor_fma(tok, ctx, plan, k, next) },
            #[cfg(target_arch = "x86_64")]
            (Dispatch::Avx2(tok), false) => unsafe {
                step_and_factor_fma_big(tok, ctx, plan, k, next)
            },
            (_, true) => step_and_factor::<Plain, true>((), ctx, plan, k, next),
            (_, false) => step_and_factor_portable_big(ctx, plan, k, next),
        }
    }
}

/// A kernel variant: its multiply-add and how it factorises a group (by default one step per
/// phase with the scalar LU). `Token` proves the CPU features the variant needs.
trait Variant: MulAdd + Sized {
    /// Proof of the CPU features.
    type Token: Copy;

    /// Phase `phase` (of [`PHASES`]) of factorising the group `cos` (one to [`LANES`] steps) into
    /// `grp`. By default phase `s` factorises step `s` alone with the scalar kernel.
    #[inline(always)]
    fn factor_phase<const CAP: usize>(
        _tok: Self::Token,
        n: usize,
        ctx: Ctx<'_>,
        cos: &[Coefficients],
        phase: usize,
        grp: &mut Group,
    ) {
        if phase == 0 {
            grp.failed = None;
        }
        if let Some(co) = cos.get(phase) {
            grp.factor_scalar::<Self, CAP>(n, ctx, co, phase);
        }
    }
}

impl Variant for Plain {
    type Token = ();
}

/// A fused-multiply-add kernel variant (one rounding in `a b + c`) whose factorisations run in the
/// lane kernel `lanes::$phase`.
macro_rules! fused_variant {
    ($(#[$doc:meta])* $name:ident, $tok:ty, $phase:ident) => {
        $(#[$doc])*
        #[cfg(target_arch = "x86_64")]
        struct $name;

        #[cfg(target_arch = "x86_64")]
        impl MulAdd for $name {
            #[inline(always)]
            fn mul_add(a: f64, b: f64, c: f64) -> f64 {
                a.mul_add(b, c)
            }
        }

        #[cfg(target_arch = "x86_64")]
        impl Variant for $name {
            type Token = $tok;

            #[inline(always)]
            fn factor_phase<const CAP: usize>(
                tok: $tok,
                n: usize,
                ctx: Ctx<'_>,
                cos: &[Coefficients],
                phase: usize,
                grp: &mut Group,
            ) {
                // SAFETY: the token proves the CPU features of the lane kernel.
                unsafe { lanes::$phase::<CAP>(tok, n, ctx, cos, phase, grp) }
            }
        }
    };
}

fused_variant!(
    /// Fused `a b + c`, factorisations vectorised with AVX2 (two registers per eight lanes).
    FusedAvx2,
    Avx2FmaToken,
    phase_avx2
);
fused_variant!(
    /// Fused `a b + c`, factorisations vectorised with AVX-512.
    FusedAvx512,
    Avx512Token,
    phase_avx512
);

/// Read-only inputs of one step.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    fam: &'a Family,
    c: &'a Coeffs,
    prog: &'a Program,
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

/// The factorised effective matrices and right-hand-side coefficients of one group of up to
/// [`LANES`] steps (state-independent, see [`Solver::advance`]), lane `s` for step `s`.
#[derive(Debug, Clone)]
struct Group {
    /// The entries of the envelope in its [`Layout`] (entry `(r, c)` at `r · stride + c`): `J = L U`
    /// with the multipliers of the unit lower triangle `L` below the diagonal, `U` on it and, once
    /// the group is complete, `U' = D⁻¹ U` (rows divided by their pivots) above it — what
    /// `lu_solve_factored` takes. A step whose rows were exchanged has dense factors: they are in
    /// `dense` instead.
    lu: Vec<Lane8>,
    /// Storage of `lu`.
    layout: Layout,
    /// Per step (`n × n` row-major each, as `lu`), the factors of a step whose rows were exchanged
    /// (`pivoted`); written only then.
    dense: Vec<f64>,
    /// `1 / U_kk` (`n`).
    invd: Vec<Lane8>,
    /// `|U_kk|` (`n`), kept between the phases of the vectorised kernel.
    pivot: Vec<Lane8>,
    /// Singular-pivot threshold per step (vectorised kernel).
    tiny: Lane8,
    /// Steps whose pivots have all passed the no-exchange test so far (bit `s`).
    ok: u8,
    /// Per step (`n` each): row order of `P J` (row `j` is row `perm[j]` of `J`), when exchanged.
    perm: Vec<usize>,
    /// Per step: rows were exchanged.
    pivoted: [bool; LANES],
    /// Per term: the weight `μ + gp γ + bp κ` of each lane (vectorised kernel).
    jw: Vec<Lane8>,
    /// Column boundaries of the elimination phases `1 ..`: phase `p` eliminates columns
    /// `bounds[p − 1] .. bounds[p]`, the last phase up to `n`.
    bounds: [usize; PHASES],
    /// The first step (index in the group) whose effective matrix could not be factorised.
    failed: Option<usize>,
    /// Where the factors can be non-zero (the family's pattern, symbolically eliminated).
    env: Envelope,
}

impl Group {
    fn new(env: &Envelope, terms: usize) -> Group {
        let n = env.dim();
        // Work of eliminating column `col` inside the envelope: rows below × entries right.
        let work = |col: usize| env.column_work(col) as f64;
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
        let layout = Layout::of(env);
        Group {
            lu: vec![Lane8::default(); layout.len()],
            layout,
            dense: vec![0.0; LANES * n * n],
            invd: vec![Lane8::default(); n],
            pivot: vec![Lane8::default(); n],
            tiny: Lane8::default(),
            ok: 0,
            perm: vec![0; LANES * n],
            pivoted: [false; LANES],
            jw: vec![Lane8::default(); terms],
            bounds,
            failed: None,
            env: env.clone(),
        }
    }

    /// Entry `(r, c)` of step `s`'s factors as the solve reads it (`L`, `U'`; zero outside the
    /// envelope of a step without row exchanges).
    #[cfg(test)]
    fn factor(&self, s: usize, r: usize, c: usize) -> f64 {
        let n = self.env.dim();
        if self.pivoted[s] {
            self.dense[s * n * n + r * n + c]
        } else {
            self.layout.index(r, c).map_or(0.0, |i| self.lu[i].0[s])
        }
    }

    /// Factorise step `s` (coefficients `co`) with the scalar kernel ([`factor_step`]) into lane
    /// `s`; records a singular matrix.
    #[inline(always)]
    fn factor_scalar<F: MulAdd, const CAP: usize>(
        &mut self,
        n: usize,
        ctx: Ctx<'_>,
        co: &Coefficients,
        s: usize,
    ) {
        match factor_step::<F, CAP>(n, ctx, co, &self.env) {
            Ok(f) => {
                // U's rows divided by their pivots (`U' = D⁻¹ U`, see `lu_solve_factored`). Without
                // row exchanges the factors are zero outside the envelope (`lu_factor`).
                let entry = |r: usize, k: usize| {
                    if k > r {
                        f.lu[r][k] * f.invd[r]
                    } else {
                        f.lu[r][k]
                    }
                };
                if f.pivoted {
                    let d = &mut self.dense[s * n * n..(s + 1) * n * n];
                    for r in 0..n {
                        for k in 0..n {
                            d[r * n + k] = entry(r, k);
                        }
                    }
                } else {
                    let st = self.layout.stride();
                    for r in 0..n {
                        for k in self.layout.row(r) {
                            self.lu[r * st + k].0[s] = entry(r, k);
                        }
                    }
                }
                for k in 0..n {
                    self.invd[k].0[s] = f.invd[k];
                }
                self.perm[s * n..(s + 1) * n].copy_from_slice(&f.perm[..n]);
                self.pivoted[s] = f.pivoted;
            }
            Err(_) => {
                self.failed = Some(self.failed.map_or(s, |x| x.min(s)));
            }
        }
    }
}

/// The two groups of a [`Solver`]: one being applied, the next being factorised.
#[derive(Debug, Clone)]
struct Plan {
    groups: [Group; 2],
}

impl Plan {
    fn new(env: &Envelope, terms: usize) -> Plan {
        Plan {
            groups: [Group::new(env, terms), Group::new(env, terms)],
        }
    }
}

/// How the lane kernel assembles the effective matrices of a group: the entries that can be
/// non-zero (every entry a term stores, and the envelope, whose fill must start at zero), in classes
/// of entries that sum the same terms in the same order (the order of the scalar assembly in
/// [`factor_step`]: the full dense terms, then the others). Each entry is summed in registers from
/// `+0` and stored once, instead of clearing the whole matrix and adding one term after another to
/// it; the other entries are never read (see `lanes`).
#[derive(Debug, Clone, PartialEq, Default)]
struct Program {
    classes: Vec<Class>,
}

/// Entries of the effective matrix that sum the same terms in the same order.
#[derive(Debug, Clone, PartialEq)]
struct Class {
    /// The terms, in order.
    terms: Vec<usize>,
    /// Index of each entry in the group's [`Layout`].
    pos: Vec<usize>,
    /// Per entry, the terms' values (`terms.len()` each).
    values: Vec<f64>,
}

impl Program {
    fn new(fam: &Family, env: &Envelope) -> Program {
        let n = fam.n;
        let layout = Layout::of(env);
        let mut contrib: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n * n];
        let mut live = vec![false; n * n];
        for &k in fam.full.iter().chain(&fam.rest) {
            fam.terms[k].pattern.for_each_entry(n, |r, c, v| {
                contrib[r * n + c].push((k, v));
                live[r * n + c] = true;
            });
        }
        for r in 0..n {
            // Row r of the envelope: L(r, c) for the columns c < r whose range reaches r, U(r, c)
            // from the diagonal to the row's end.
            let lo = (0..r).find(|&c| env.lower_end(c) > r).unwrap_or(r);
            for c in lo..env.upper_end(r).max(r + 1) {
                live[r * n + c] = true;
            }
        }
        let mut classes: Vec<Class> = Vec::new();
        for (idx, list) in contrib.iter().enumerate() {
            if !live[idx] {
                continue;
            }
            let terms: Vec<usize> = list.iter().map(|e| e.0).collect();
            let i = match classes.iter().position(|c| c.terms == terms) {
                Some(i) => i,
                None => {
                    classes.push(Class {
                        terms,
                        pos: Vec::new(),
                        values: Vec::new(),
                    });
                    classes.len() - 1
                }
            };
            let pos = layout.index(idx / n, idx % n);
            classes[i]
                .pos
                .push(pos.expect("the envelope holds every entry of the terms and its own"));
            classes[i].values.extend(list.iter().map(|e| e.1));
        }
        Program { classes }
    }
}

/// Weight of a term in the effective matrix `J = M + gp C + bp K`: `μ + gp γ + bp κ`.
#[inline(always)]
fn j_weight(t: &Term, c: &Coeffs, co: &Coefficients) -> f64 {
    let get = |s: Option<usize>| s.map_or(0.0, |s| co.0[s]);
    get(t.mass) + c.gp * get(t.damping) + c.bp * get(t.stiffness)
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
}

/// Assemble the effective matrix `J = Σ_k (μ_k + gp γ_k + bp κ_k) P_k` for the coefficients `co`
/// and factorise it ([`lu_factor`]). State-independent. `CAP ≥ n` is the size of the stack matrix
/// (`CAP = n` for the compile-time sizes). The full dense terms are summed first, then the others,
/// each in order with one multiply-add per entry (the lane kernel does the same operations).
#[inline(always)]
fn factor_step<F: MulAdd, const CAP: usize>(
    n: usize,
    ctx: Ctx<'_>,
    co: &Coefficients,
    env: &Envelope,
) -> Result<Factors<CAP>, StepFailure> {
    let mut jm = [[0.0; CAP]; CAP];
    let fam = ctx.fam;
    for &k in fam.full.iter().chain(&fam.rest) {
        let t = &fam.terms[k];
        let w = j_weight(t, ctx.c, co);
        match &t.pattern {
            Pattern::Dense {
                r0,
                c0,
                rows,
                cols,
                data,
                ..
            } => {
                if *rows == n && *cols == n {
                    for j in 0..n {
                        for i in 0..n {
                            jm[j][i] = F::mul_add(w, data[j * n + i], jm[j][i]);
                        }
                    }
                } else {
                    for r in 0..*rows {
                        for c in 0..*cols {
                            let x = &mut jm[r0 + r][c0 + c];
                            *x = F::mul_add(w, data[r * cols + c], *x);
                        }
                    }
                }
            }
            Pattern::Diagonal(d) => {
                for i in 0..n {
                    jm[i][i] = F::mul_add(w, d[i], jm[i][i]);
                }
            }
            Pattern::Sparse(e) => {
                for &(r, c, v) in e {
                    jm[r][c] = F::mul_add(w, v, jm[r][c]);
                }
            }
        }
    }
    let mut perm = [0usize; CAP];
    let mut invd = [0.0; CAP];
    let pivoted = lu_factor::<F, CAP>(n, &mut jm, &mut invd, &mut perm, Some(env))
        .map_err(|_| StepFailure::Singular)?;
    Ok(Factors {
        lu: jm,
        invd,
        perm,
        pivoted,
    })
}

/// The batched LU: [`factor_step`] for up to [`LANES`] steps at once, every operation vectorised
/// across the steps, *without* row exchanges, in [`PHASES`] phases; one body, compiled for AVX2 (two
/// registers per lane vector) and for AVX-512 (one). x86-64 only.
///
/// For each step the kernel checks that threshold partial pivoting would have exchanged no rows
/// (every diagonal pivot at least [`super::linalg::PIVOT_THRESHOLD`] times the magnitude of every
/// entry below it, and above the singular threshold): then the arithmetic — the same operations in the same order, fused multiply-adds as in
/// the scalar fused kernel — and so the factors are bit for bit those of [`factor_step`]. The other
/// steps (a matrix that needs pivoting, or a singular one) go to [`factor_step`].
#[cfg(target_arch = "x86_64")]
mod lanes {
    use super::super::linalg::{column_bounds, PIVOT_THRESHOLD};
    use super::{
        Avx2FmaToken, Avx512Token, Class, Coefficients, Ctx, FusedAvx2, Group, Lane8, LANES,
        MAX_DIM, PHASES, SINGULAR_PIVOT_REL,
    };
    use std::arch::x86_64::*;

    /// Eight f64 lanes and the operations the kernel needs (IEEE, lane by lane).
    ///
    /// Every value of a `Simd` type comes from [`Simd::ld`] or [`Simd::splat`], which take the
    /// token proving the CPU features, so the safe methods below are sound.
    trait Simd: Copy {
        /// Proof of the CPU features.
        type Token: Copy;
        fn ld(tok: Self::Token, x: &Lane8) -> Self;
        fn st(self, x: &mut Lane8);
        fn splat(tok: Self::Token, x: f64) -> Self;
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

    // SAFETY (all methods): an `Avx2` value exists only after an `Avx2FmaToken` proved AVX2 + FMA
    // (`ld`, `splat`); `Lane8` is eight f64 aligned to 64 bytes, so both halves are 32-byte aligned.
    impl Simd for Avx2 {
        type Token = Avx2FmaToken;
        #[inline(always)]
        fn ld(_tok: Avx2FmaToken, x: &Lane8) -> Self {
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
        fn splat(_tok: Avx2FmaToken, x: f64) -> Self {
            unsafe { Avx2([_mm256_set1_pd(x); 2]) }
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
            let m = Avx2(unsafe { [_mm256_set1_pd(-0.0); 2] });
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

    // SAFETY (all methods): an `Avx512` value exists only after an `Avx512Token` proved AVX-512F
    // (`ld`, `splat`); `Lane8` is eight f64 aligned to 64 bytes.
    impl Simd for Avx512 {
        type Token = Avx512Token;
        #[inline(always)]
        fn ld(_tok: Avx512Token, x: &Lane8) -> Self {
            unsafe { Avx512(_mm512_load_pd(x.0.as_ptr())) }
        }
        #[inline(always)]
        fn st(self, x: &mut Lane8) {
            unsafe { _mm512_store_pd(x.0.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn splat(_tok: Avx512Token, x: f64) -> Self {
            unsafe { Avx512(_mm512_set1_pd(x)) }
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

    /// The system size as a compile-time constant where the kernel was instantiated for it
    /// (`CAP = n`, see `with_const_dims`), else the runtime `n ≤ MAX_DIM`.
    #[inline(always)]
    fn dims<const CAP: usize>(n: usize) -> usize {
        if CAP == MAX_DIM {
            n
        } else {
            CAP
        }
    }

    /// Phase `phase` with AVX2 + FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn phase_avx2<const CAP: usize>(
        tok: Avx2FmaToken,
        n: usize,
        ctx: Ctx<'_>,
        cos: &[Coefficients],
        phase: usize,
        grp: &mut Group,
    ) {
        phase_body::<Avx2, CAP>(tok, dims::<CAP>(n), ctx, cos, phase, grp)
    }

    /// Phase `phase` with AVX-512F.
    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn phase_avx512<const CAP: usize>(
        tok: Avx512Token,
        n: usize,
        ctx: Ctx<'_>,
        cos: &[Coefficients],
        phase: usize,
        grp: &mut Group,
    ) {
        phase_body::<Avx512, CAP>(tok, dims::<CAP>(n), ctx, cos, phase, grp)
    }

    /// Phase 0 assembles, phases `1 .. PHASES` eliminate their column ranges, the last one also
    /// finishes.
    #[inline(always)]
    fn phase_body<V: Simd, const CAP: usize>(
        tok: V::Token,
        n: usize,
        ctx: Ctx<'_>,
        cos: &[Coefficients],
        phase: usize,
        grp: &mut Group,
    ) {
        if phase == 0 {
            assemble::<V>(tok, ctx, cos, grp);
        } else if phase < PHASES - 1 {
            let (lo, hi) = (grp.bounds[phase - 1], grp.bounds[phase]);
            eliminate::<V>(tok, n, grp, lo, hi);
        } else {
            eliminate::<V>(tok, n, grp, grp.bounds[PHASES - 2], n);
            finish::<V, CAP>(tok, n, ctx, cos, grp);
        }
    }

    /// Phase 0: the effective matrices from the family's terms (in the order and with the
    /// operations of `factor_step`), the singular thresholds; resets the group's checks.
    #[inline(always)]
    fn assemble<V: Simd>(tok: V::Token, ctx: Ctx<'_>, cos: &[Coefficients], grp: &mut Group) {
        grp.failed = None;
        grp.ok = u8::MAX;
        let m = cos.len().clamp(1, LANES);
        // `j_weight` of every lane, its slot look-ups taken out of the lane loop. Unused lanes
        // repeat the last step (computed, never used).
        let (gp, bp) = (ctx.c.gp, ctx.c.bp);
        let lane: [&Coefficients; LANES] = std::array::from_fn(|s| &cos[s.min(m - 1)]);
        let slot = |k: Option<usize>| -> [f64; LANES] {
            k.map_or([0.0; LANES], |k| std::array::from_fn(|s| lane[s].0[k]))
        };
        for (t, jw) in ctx.fam.terms.iter().zip(grp.jw.iter_mut()) {
            let (m, d, k) = (slot(t.mass), slot(t.damping), slot(t.stiffness));
            for s in 0..LANES {
                jw.0[s] = m[s] + gp * d[s] + bp * k[s];
            }
        }
        let lu = &mut grp.lu[..];
        let zero = V::splat(tok, 0.0);
        // Each live entry summed in registers from +0 over its terms, in the order of
        // `factor_step`, and stored once; the largest |entry| per step in two running maxima (NaN
        // skipped, as in `lu_factor`; the entries outside the program are zeros of the scalar matrix,
        // so the maximum is its maximum). Classes of up to eight terms keep the weights in registers.
        let (mut m0, mut m1) = (zero, zero);
        let jw = &grp.jw;
        for class in &ctx.prog.classes {
            (m0, m1) = match class.terms.len() {
                0 => class_sum::<V, 0>(tok, class, jw, lu, m0, m1),
                1 => class_sum::<V, 1>(tok, class, jw, lu, m0, m1),
                2 => class_sum::<V, 2>(tok, class, jw, lu, m0, m1),
                3 => class_sum::<V, 3>(tok, class, jw, lu, m0, m1),
                4 => class_sum::<V, 4>(tok, class, jw, lu, m0, m1),
                5 => class_sum::<V, 5>(tok, class, jw, lu, m0, m1),
                6 => class_sum::<V, 6>(tok, class, jw, lu, m0, m1),
                7 => class_sum::<V, 7>(tok, class, jw, lu, m0, m1),
                8 => class_sum::<V, 8>(tok, class, jw, lu, m0, m1),
                _ => class_sum_any::<V>(tok, class, jw, lu, m0, m1),
            };
        }
        let scale = m0.max(m1);
        scale
            .mul(V::splat(tok, SINGULAR_PIVOT_REL))
            .st(&mut grp.tiny);
    }

    /// The entries of one class ([`Program`]) with `M` terms: `Σ_t w_t p_t` from `+0` in term order
    /// (one fused multiply-add each, as `factor_step`), stored; returns the running maxima of |entry|
    /// (alternate entries into `m0`, `m1`).
    #[inline(always)]
    fn class_sum<V: Simd, const M: usize>(
        tok: V::Token,
        class: &Class,
        jw: &[Lane8],
        lu: &mut [Lane8],
        mut m0: V,
        mut m1: V,
    ) -> (V, V) {
        let zero = V::splat(tok, 0.0);
        let mut w = [zero; M];
        for (wt, &k) in w.iter_mut().zip(&class.terms) {
            *wt = V::ld(tok, &jw[k]);
        }
        if M == 0 {
            // Entries of no term: `+0` (whose magnitude leaves the maxima as they are).
            for &pos in &class.pos {
                zero.st(&mut lu[pos]);
            }
            return (m0, m1);
        }
        // (A function, not a closure: a closure would not inherit the caller's target features.)
        #[inline(always)]
        fn sum<V: Simd, const M: usize>(tok: V::Token, w: &[V; M], v: &[f64]) -> V {
            let mut acc = V::splat(tok, 0.0);
            for t in 0..M {
                acc = w[t].fmadd(V::splat(tok, v[t]), acc);
            }
            acc
        }
        // Entries in pairs, the first into `m0`, the second into `m1`.
        let mut entries = class.pos.iter().zip(class.values.chunks_exact(M));
        while let Some((&p0, v0)) = entries.next() {
            let a0 = sum::<V, M>(tok, &w, v0);
            a0.st(&mut lu[p0]);
            m0 = a0.abs().max(m0);
            let Some((&p1, v1)) = entries.next() else {
                break;
            };
            let a1 = sum::<V, M>(tok, &w, v1);
            a1.st(&mut lu[p1]);
            m1 = a1.abs().max(m1);
        }
        (m0, m1)
    }

    /// [`class_sum`] for any number of terms (weights loaded per entry).
    #[inline(always)]
    fn class_sum_any<V: Simd>(
        tok: V::Token,
        class: &Class,
        jw: &[Lane8],
        lu: &mut [Lane8],
        mut m0: V,
        mut m1: V,
    ) -> (V, V) {
        let m = class.terms.len();
        for (e, (&pos, v)) in class
            .pos
            .iter()
            .zip(class.values.chunks_exact(m))
            .enumerate()
        {
            let mut acc = V::splat(tok, 0.0);
            for (&k, &p) in class.terms.iter().zip(v) {
                acc = V::ld(tok, &jw[k]).fmadd(V::splat(tok, p), acc);
            }
            acc.st(&mut lu[pos]);
            if e % 2 == 0 {
                m0 = acc.abs().max(m0);
            } else {
                m1 = acc.abs().max(m1);
            }
        }
        (m0, m1)
    }

    /// Elimination of columns `lo .. hi` (no row exchanges), with the check that threshold pivoting
    /// would have kept every diagonal pivot.
    #[inline(always)]
    fn eliminate<V: Simd>(tok: V::Token, n: usize, grp: &mut Group, lo: usize, hi: usize) {
        if grp.env.is_dense() {
            eliminate_dense::<V>(tok, n, grp, lo, hi);
        } else {
            eliminate_strided::<V>(tok, n, grp, lo, hi);
        }
    }

    /// [`eliminate`] of a dense envelope (row-major `n × n` layout).
    #[inline(always)]
    fn eliminate_dense<V: Simd>(tok: V::Token, n: usize, grp: &mut Group, lo: usize, hi: usize) {
        let Group {
            lu,
            invd,
            pivot,
            ok,
            ..
        } = grp;
        let lu = &mut lu[..n * n];
        let thr = V::splat(tok, PIVOT_THRESHOLD);
        for col in lo..hi {
            let p = V::ld(tok, &lu[col * n + col]);
            let d = p.abs();
            d.st(&mut pivot[col]);
            let (top, below) = lu.split_at_mut((col + 1) * n);
            for row in below.chunks_exact(n) {
                // The threshold rule of `lu_factor`: `PIVOT_THRESHOLD |a_rc| ≤ |a_cc|` (rounding is
                // monotone, so this is its test on the column maximum). False for NaN as well: such a
                // step goes to the pivoting path.
                *ok &= V::ld(tok, &row[col]).abs().mul(thr).le(d);
            }
            let inv = V::splat(tok, 1.0).div(p);
            inv.st(&mut invd[col]);
            // Row `col` of U right of the pivot and the same columns of each row below, as slices
            // of equal length (no index checks in the inner loop).
            let prow = &top[col * n + col + 1..col * n + n];
            for row in below.chunks_exact_mut(n) {
                let (head, tail) = row.split_at_mut(col + 1);
                let factor = V::ld(tok, &head[col]).mul(inv);
                for (x, u) in tail[..prow.len()].iter_mut().zip(prow) {
                    // fma(−factor, u, x), one rounding, as `F::mul_add(-factor, u, x)`.
                    factor.fnmadd(V::ld(tok, u), V::ld(tok, x)).st(x);
                }
                factor.st(&mut head[col]);
            }
        }
    }

    /// [`eliminate`] inside the envelope, in the group's [`Layout`] (entry `(r, c)` at
    /// `r · stride + c`): the operations of the dense loops on the entries that can be non-zero (the
    /// skipped ones are exact zeros, so the factors are the same bit for bit).
    #[inline(always)]
    fn eliminate_strided<V: Simd>(tok: V::Token, n: usize, grp: &mut Group, lo: usize, hi: usize) {
        let Group {
            lu,
            invd,
            pivot,
            ok,
            env,
            layout,
            ..
        } = grp;
        let st = layout.stride();
        let thr = V::splat(tok, PIVOT_THRESHOLD);
        for col in lo..hi {
            let (r_end, k_end) = column_bounds::<true>(env, n, col);
            let p = V::ld(tok, &lu[col * st + col]);
            let d = p.abs();
            d.st(&mut pivot[col]);
            // Row `col` ends at `col · stride + k_end`; the rows below start after it (the layout
            // keeps consecutive rows apart), each at `r · stride + col` with `k_end − col` entries:
            // chunks of the stride, when the rows are not wider than it (else one by one).
            let split = col * st + k_end;
            let (top, bottom) = lu.split_at_mut(split);
            let width = k_end - col;
            let rows = r_end - col - 1;
            let prow = &top[col * st + col + 1..];
            let inv = V::splat(tok, 1.0).div(p);
            inv.st(&mut invd[col]);
            if rows == 0 {
                continue;
            }
            let first = (col + 1) * st + col - split;
            let below = &mut bottom[first..first + (rows - 1) * st + width];
            eliminate_rows::<V>(tok, below, st, width, prow, inv, d, thr, ok);
        }
    }

    /// The rows below a pivot of magnitude `d` and reciprocal `inv` in one column, `below`: rows
    /// `step` apart, each `width` entries from the pivot column on; the pivot row's entries right
    /// of the pivot are `prow`. The threshold test and the updates of the dense loops.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn eliminate_rows<V: Simd>(
        tok: V::Token,
        below: &mut [Lane8],
        step: usize,
        width: usize,
        prow: &[Lane8],
        inv: V,
        d: V,
        thr: V,
        ok: &mut u8,
    ) {
        let rows = (below.len() - width) / step + 1;
        for i in 0..rows {
            // The threshold rule, as in the dense loops.
            *ok &= V::ld(tok, &below[i * step]).abs().mul(thr).le(d);
        }
        for i in 0..rows {
            let row = &mut below[i * step..i * step + width];
            let (head, tail) = row.split_at_mut(1);
            let factor = V::ld(tok, &head[0]).mul(inv);
            for (x, u) in tail.iter_mut().zip(prow) {
                // fma(−factor, u, x), one rounding, as `F::mul_add(-factor, u, x)`.
                factor.fnmadd(V::ld(tok, u), V::ld(tok, x)).st(x);
            }
            factor.st(&mut head[0]);
        }
    }

    /// Last phase: the singular-pivot check; the steps that failed a check are factorised again by
    /// the scalar kernel (into their lanes).
    #[inline(always)]
    fn finish<V: Simd, const CAP: usize>(
        tok: V::Token,
        n: usize,
        ctx: Ctx<'_>,
        cos: &[Coefficients],
        grp: &mut Group,
    ) {
        let tiny = V::ld(tok, &grp.tiny);
        let mut ok = grp.ok;
        for p in &grp.pivot[..n] {
            ok &= V::ld(tok, p).gt(tiny);
        }
        // U's rows divided by their pivots (`U' = D⁻¹ U`, as `Group::factor_scalar`).
        let st = grp.layout.stride();
        for r in 0..n {
            let inv = V::ld(tok, &grp.invd[r]);
            let end = grp.layout.row(r).end;
            for x in &mut grp.lu[r * st + r + 1..r * st + end] {
                V::ld(tok, x).mul(inv).st(x);
            }
        }
        for (s, co) in cos.iter().take(LANES).enumerate() {
            if ok & (1 << s) != 0 {
                grp.pivoted[s] = false;
            } else {
                grp.factor_scalar::<FusedAvx2, CAP>(n, ctx, co, s);
            }
        }
    }
}

/// The state `x, x', x'', α_acc` of the integrator.
struct State<'a> {
    q: &'a mut [f64],
    qd: &'a mut [f64],
    qdd: &'a mut [f64],
    acc: &'a mut [f64],
}

/// Advance the state by one prepared step (step `s` of group `grp`, coefficients `co`): predictors,
/// right-hand side `f − C x'* − K x*`, the two triangular solves with the stored factors, and the update. This is
/// the only state-dependent part of a step. Works on stack copies of the state (`CAP ≥ n`), so that
/// the compiler sees no aliasing between the state and the plan.
#[inline(always)]
fn apply_step<F: MulAdd, const CAP: usize>(
    n: usize,
    ctx: Ctx<'_>,
    grp: &Group,
    s: usize,
    co: &Coefficients,
    state: State<'_>,
) -> Result<(), StepFailure> {
    let Ctx { fam, c, .. } = ctx;
    let nn = n * n;
    let invd = &grp.invd[..n];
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

    // Predictors (everything known at t_n): α_acc_{n+1} = cfac x''_{n+1} + r_a.
    let mut dpred = [0.0; CAP];
    let mut vpred = [0.0; CAP];
    let mut r_a = [0.0; CAP];
    for i in 0..n {
        r_a[i] = F::mul_add(c.af, qdd[i], -c.am * acc[i]);
        let d = F::mul_add(c.h, qd[i], q[i]);
        dpred[i] = F::mul_add(c.hhb, r_a[i], F::mul_add(c.hh_half_mb, acc[i], d));
        vpred[i] = F::mul_add(c.hg, r_a[i], F::mul_add(c.h_1mg, acc[i], qd[i]));
    }

    // rhs = f − Σ_k P_k (γ_k x'* + κ_k x*). The dense products are accumulated column by column
    // (contiguous columns of the stored transposes) into four independent sums (a short
    // dependency chain); diagonal and sparse terms go straight into the right-hand side.
    let mut rhs = [0.0; CAP];
    // (Loads and diagonals only over their non-zero ranges, see `nonzero_range`.)
    for (l, (&slot, &(a, b))) in fam.load_slots.iter().zip(&fam.load_range).enumerate() {
        let w = co.0[slot];
        let y = &fam.load_t[l * n + a..l * n + b];
        for (r, &yj) in rhs[a..b].iter_mut().zip(y) {
            *r = F::mul_add(w, yj, *r);
        }
    }
    // The full dense terms: columns of their stored transposes scaled by x, into four named
    // accumulators (registers; a short dependency chain). Without such terms (two spans: every
    // block is shorter than the system) the sums would subtract exact zeros: skipped.
    if !fam.stacked.is_empty() {
        let (mut a0, mut a1, mut a2, mut a3) = ([0.0; CAP], [0.0; CAP], [0.0; CAP], [0.0; CAP]);
        for (si, &k) in fam.stacked.iter().enumerate() {
            let t = &fam.terms[k];
            let gw = t.damping.map_or(0.0, |k| co.0[k]);
            let kw = t.stiffness.map_or(0.0, |k| co.0[k]);
            let mut x = [0.0; CAP];
            for i in 0..n {
                x[i] = F::mul_add(gw, vpred[i], kw * dpred[i]);
            }
            let tt = &fam.stack_t[si * nn..(si + 1) * nn];
            let mut i = 0;
            while i < n {
                let col = &tt[i * n..i * n + n];
                let acc = match i % 4 {
                    0 => &mut a0,
                    1 => &mut a1,
                    2 => &mut a2,
                    _ => &mut a3,
                };
                for j in 0..n {
                    acc[j] = F::mul_add(col[j], x[i], acc[j]);
                }
                i += 1;
            }
        }
        for j in 0..n {
            rhs[j] -= (a0[j] + a1[j]) + (a2[j] + a3[j]);
        }
    }
    // Diagonal terms.
    for (di, &k) in fam.diag_terms.iter().enumerate() {
        let t = &fam.terms[k];
        let gw = t.damping.map_or(0.0, |k| co.0[k]);
        let kw = t.stiffness.map_or(0.0, |k| co.0[k]);
        let d = &fam.diag_t[di * n..di * n + n];
        let (a, b) = fam.diag_range[di];
        let (v, dp) = (&vpred[a..b], &dpred[a..b]);
        for (((r, &dj), &vi), &di) in rhs[a..b].iter_mut().zip(&d[a..b]).zip(v).zip(dp) {
            let x = F::mul_add(gw, vi, kw * di);
            *r = F::mul_add(-dj, x, *r);
        }
    }
    // The other terms that enter C or K (`xs`: one buffer for their columns of `γ x'* + κ x*`).
    let mut xs = [0.0; CAP];
    for &k in &fam.others_ck {
        let t = &fam.terms[k];
        let gw = t.damping.map_or(0.0, |k| co.0[k]);
        let kw = t.stiffness.map_or(0.0, |k| co.0[k]);
        // `γ x'* + κ x*` at the columns the term reads only.
        let xat = |i: usize| F::mul_add(gw, vpred[i], kw * dpred[i]);
        match &t.pattern {
            Pattern::Dense {
                r0,
                c0,
                rows,
                cols,
                t: tr,
                ..
            } => {
                let x = &mut xs[..*cols];
                let (v, d) = (&vpred[*c0..c0 + cols], &dpred[*c0..c0 + cols]);
                for ((xi, &vi), &di) in x.iter_mut().zip(v).zip(d) {
                    *xi = F::mul_add(gw, vi, kw * di);
                }
                let x = &*x;
                // Registers for the rows of the common block heights (two spans: 8 or 9 rows of
                // 17; one span: the 8 × 7 D, whose slice loop stored and reloaded its 8 rows after
                // each column, a fifth of the one-span step's samples).
                match *rows {
                    4 if CAP >= 4 => dense_block_into::<F, 4>(*r0, x, tr, &mut rhs),
                    5 if CAP >= 5 => dense_block_into::<F, 5>(*r0, x, tr, &mut rhs),
                    8 if CAP >= 8 => dense_block_into::<F, 8>(*r0, x, tr, &mut rhs),
                    9 if CAP >= 9 => dense_block_into::<F, 9>(*r0, x, tr, &mut rhs),
                    16 if CAP >= 16 => dense_block_into::<F, 16>(*r0, x, tr, &mut rhs),
                    _ => {
                        dense_block_slice::<F>(*r0, *rows, x, tr, &mut rhs);
                    }
                }
            }
            Pattern::Diagonal(d) => {
                for i in 0..n {
                    rhs[i] = F::mul_add(-d[i], xat(i), rhs[i]);
                }
            }
            Pattern::Sparse(e) => {
                for &(r, k, v) in e {
                    rhs[r] = F::mul_add(-v, xat(k), rhs[r]);
                }
            }
        }
    }

    // Solve P J x = P rhs: row order, then L (unit lower) forward and U' backward. The factors of
    // a step with row exchanges are dense (`Group::dense`); the others are in the group's layout,
    // whose stride is a compile-time constant for the compile-time sizes (row-major `n × n`, or
    // the two-block layout of two spans of 8 modes and the sheave, stride 9).
    let inv = |k: usize| invd[k].0[s];
    let env = Some(&grp.env);
    let st = grp.layout.stride();
    if grp.pivoted[s] {
        let d = &grp.dense[s * nn..(s + 1) * nn];
        let perm = Some(&grp.perm[s * n..(s + 1) * n]);
        lu_solve_factored::<F, CAP>(n, |r, k| d[r * n + k], inv, perm, env, &mut rhs);
    } else if st == n {
        let lu = &grp.lu[..nn];
        lu_solve_factored::<F, CAP>(n, |r, k| lu[r * n + k].0[s], inv, None, env, &mut rhs);
    } else if CAP == 17 && st == 9 {
        let lu = &grp.lu[..9 * 16 + 17];
        lu_solve_factored::<F, CAP>(n, |r, k| lu[r * 9 + k].0[s], inv, None, env, &mut rhs);
    } else {
        let lu = &grp.lu[..];
        lu_solve_factored::<F, CAP>(n, |r, k| lu[r * st + k].0[s], inv, None, env, &mut rhs);
    }

    // The update into stack arrays first (no aliasing between the four outputs, so the loop
    // vectorises), then stored.
    let (gp, bp) = (c.gp, c.bp);
    let (mut acc_n, mut q_n, mut qd_n) = ([0.0; CAP], [0.0; CAP], [0.0; CAP]);
    let mut finite = true;
    for i in 0..n {
        let x = rhs[i];
        finite &= x.is_finite();
        acc_n[i] = F::mul_add(c.cfac, x, r_a[i]);
        q_n[i] = F::mul_add(bp, x, dpred[i]);
        qd_n[i] = F::mul_add(gp, x, vpred[i]);
    }
    state.qdd[..n].copy_from_slice(&rhs[..n]);
    state.acc[..n].copy_from_slice(&acc_n[..n]);
    state.q[..n].copy_from_slice(&q_n[..n]);
    state.qd[..n].copy_from_slice(&qd_n[..n]);
    if finite {
        Ok(())
    } else {
        Err(StepFailure::NonFinite)
    }
}

/// `rhs[r0 .. r0 + rows] −= P x` for a dense block `P` of `rows` rows, given by its transpose `tr`
/// (row-major `x.len() × rows`), one multiply-add per entry, column after column. Slices of the
/// block's rows and columns: no index checks in the inner loop.
#[inline(always)]
fn dense_block_slice<F: MulAdd>(r0: usize, rows: usize, x: &[f64], tr: &[f64], rhs: &mut [f64]) {
    let out = &mut rhs[r0..r0 + rows];
    for (&xi, col) in x.iter().zip(tr.chunks_exact(rows)) {
        for (o, &cj) in out.iter_mut().zip(col) {
            *o = F::mul_add(-cj, xi, *o);
        }
    }
}

/// `rhs[r0 .. r0 + R] −= P x` for a dense block `P` of `R` rows (a compile-time size), given by its
/// transpose `tr` (row-major `x.len() × R`: column `i` of `P` is row `i` of `tr`). The block's rows of
/// `rhs` are held in registers across the columns instead of being stored and reloaded after each
/// one; the operations (one multiply-add per entry, column after column) and so the results are
/// those of the loop over a slice, bit for bit.
#[inline(always)]
fn dense_block_into<F: MulAdd, const R: usize>(r0: usize, x: &[f64], tr: &[f64], rhs: &mut [f64]) {
    let out: &mut [f64; R] = (&mut rhs[r0..r0 + R])
        .try_into()
        .expect("a block of R rows");
    let mut acc = *out;
    for (&xi, col) in x.iter().zip(tr.chunks_exact(R)) {
        let col: &[f64; R] = col.try_into().expect("a column of R rows");
        for t in 0..R {
            acc[t] = F::mul_add(-col[t], xi, acc[t]);
        }
    }
    *out = acc;
}

/// System sizes with a compile-time specialisation of the kernels: one span of 1, 4, 8 or 16 modes,
/// two spans and the sheave at 8 modes.
const CONST_DIMS: [usize; 5] = [1, 4, 8, 16, 17];

/// Call the generic kernel `$f::<F, CAP>(n, args…)` with `CAP = n` a compile-time constant (after
/// inlining every loop has a fixed trip count), `n` one of [`CONST_DIMS`]. Other sizes run the
/// `CAP = MAX_DIM` instance, compiled in a function of its own (`step_and_factor` with
/// `SMALL = false`) so that its large stack arrays do not enlarge the frame of the common sizes.
macro_rules! with_const_dims {
    ($f:ident::<$F:ty>($n:expr $(, $arg:expr)*)) => {
        match $n {
            1 => $f::<$F, 1>(1 $(, $arg)*),
            4 => $f::<$F, 4>(4 $(, $arg)*),
            8 => $f::<$F, 8>(8 $(, $arg)*),
            16 => $f::<$F, 16>(16 $(, $arg)*),
            17 => $f::<$F, 17>(17 $(, $arg)*),
            n => unreachable!("size {n}: the caller routes sizes outside CONST_DIMS elsewhere"),
        }
    };
}

/// [`Variant::factor_phase`] for a size (see [`with_const_dims`]), phases `next.phase .. next.to`.
#[inline(always)]
fn factor_phase_n<F: Variant, const CAP: usize>(
    n: usize,
    tok: F::Token,
    ctx: Ctx<'_>,
    next: Next<'_>,
    grp: &mut Group,
) {
    for phase in next.phase..next.to {
        F::factor_phase::<CAP>(tok, n, ctx, next.cos, phase, grp)
    }
}

/// Phases of factorising the next group: its coefficient sets, the phases `phase .. to` and the
/// plan group.
#[derive(Clone, Copy)]
struct Next<'a> {
    cos: &'a [Coefficients],
    phase: usize,
    to: usize,
    grp: usize,
}

/// Apply step `s` of plan group `g` to the state ([`apply_step`]), then run one phase of
/// factorising the next group, if any — independent work placed right after the state-dependent
/// chain so the processor can overlap the two. `SMALL`: the size is one of [`CONST_DIMS`].
#[inline(always)]
fn step_and_factor<F: Variant, const SMALL: bool>(
    tok: F::Token,
    ctx: Ctx<'_>,
    plan: &mut Plan,
    k: Option<((usize, usize, &Coefficients), State<'_>)>,
    next: Option<Next<'_>>,
) -> Result<(), StepFailure> {
    let n = ctx.fam.n;
    let r = match k {
        Some(((g, s, co), state)) => {
            let grp = &plan.groups[g];
            if SMALL {
                with_const_dims!(apply_step::<F>(n, ctx, grp, s, co, state))
            } else {
                apply_step::<F, MAX_DIM>(n, ctx, grp, s, co, state)
            }
        }
        None => Ok(()),
    };
    if let Some(next) = next {
        let grp = &mut plan.groups[next.grp];
        if SMALL {
            with_const_dims!(factor_phase_n::<F>(n, tok, ctx, next, grp));
        } else {
            factor_phase_n::<F, MAX_DIM>(n, tok, ctx, next, grp);
        }
    }
    r
}

/// [`step_and_factor`] of the portable kernel for the other sizes (its own frame).
#[inline(never)]
fn step_and_factor_portable_big(
    ctx: Ctx<'_>,
    plan: &mut Plan,
    k: Option<((usize, usize, &Coefficients), State<'_>)>,
    next: Option<Next<'_>>,
) -> Result<(), StepFailure> {
    step_and_factor::<Plain, false>((), ctx, plan, k, next)
}

/// The fused kernels, compiled with their target features, for the sizes of [`CONST_DIMS`]
/// (`$small`) and the others (`$big`); the token proves the features.
macro_rules! fused_entry {
    ($(#[$doc:meta])* $small:ident, $big:ident, $variant:ty, $tok:ty, $features:literal) => {
        $(#[$doc])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        fn $small(
            tok: $tok,
            ctx: Ctx<'_>,
            plan: &mut Plan,
            k: Option<((usize, usize, &Coefficients), State<'_>)>,
            next: Option<Next<'_>>,
        ) -> Result<(), StepFailure> {
            step_and_factor::<$variant, true>(tok, ctx, plan, k, next)
        }

        /// As the kernel above, for the sizes outside `CONST_DIMS`.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        #[inline(never)]
        fn $big(
            tok: $tok,
            ctx: Ctx<'_>,
            plan: &mut Plan,
            k: Option<((usize, usize, &Coefficients), State<'_>)>,
            next: Option<Next<'_>>,
        ) -> Result<(), StepFailure> {
            step_and_factor::<$variant, false>(tok, ctx, plan, k, next)
        }
    };
}

fused_entry!(
    /// [`step_and_factor`] compiled with AVX2 + FMA (same formulas, fused multiply-adds, the
    /// factorisation vectorised across steps).
    step_and_factor_fma,
    step_and_factor_fma_big,
    FusedAvx2,
    Avx2FmaToken,
    "avx2,fma"
);
fused_entry!(
    /// [`step_and_factor`] compiled with AVX-512F (bit for bit the AVX2 + FMA kernel's arithmetic).
    step_and_factor_avx512,
    step_and_factor_avx512_big,
    FusedAvx512,
    Avx512Token,
    "avx512f,avx2,fma"
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::assembly::{
        span_coefficients, Excitation, Galerkin, SheaveSlot, SpanState, SPAN_SLOTS,
    };
    use crate::sim::{Integrator, RopeSystem};

    // The tests drive the integrator with the rope family of `assembly` (a real non-symmetric,
    // time-varying system); the integrator itself sees only matrices and coefficients.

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

    fn coeffs(s: &RopeSystem, st: SpanState) -> Coefficients {
        let mut co = Coefficients::default();
        span_coefficients(s, st, Excitation::default(), 0, &mut co);
        co
    }

    /// The vector kernels the CPU supports; for each one it lacks, say so (the caller then checks
    /// the portable path alone).
    fn vector_kernels(test: &str) -> Vec<Kernel> {
        let mut v = Vec::new();
        for k in [Kernel::Avx2Fma, Kernel::Avx512] {
            if k.is_supported() {
                v.push(k);
            } else {
                eprintln!("{test}: this CPU lacks the features of {k:?}; only the portable path ran for it");
            }
        }
        v
    }

    /// Portable and AVX2/FMA kernels differ only by fused-multiply-add rounding: after 2000 steps of
    /// a moving span the states agree to this relative tolerance (rounding grows slowly through a
    /// stable recursion; observed ~1e-13).
    const KERNEL_AGREEMENT_REL: f64 = 1e-9;

    #[test]
    fn portable_and_vectorised_kernels_agree() {
        // The portable fallback is what CPUs without AVX2 run; check the vectorised kernels against
        // it on a damped moving span (dense non-symmetric effective matrix) for several sizes,
        // including ones without a compile-time specialisation (3, 7, 20). The AVX2 and AVX-512
        // kernels do the same fused operations, so they must agree bit for bit.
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
        let vk = vector_kernels("portable_and_vectorised_kernels_agree");
        for &n in &[1usize, 3, 4, 7, 8, 16, 20, 32] {
            let run = |kernel: Kernel| {
                let mut it = Integrator::new(&s, n, 0.002, p);
                assert!(it.set_kernel(kernel));
                it.set_static(SpanState::at_rest(100.0)).unwrap();
                it.advance(&sts, |_, _| Ok::<(), ()>(())).unwrap();
                (it.q().to_vec(), it.qdd().to_vec())
            };
            let (q0, qdd0) = run(Kernel::Portable);
            assert!(q0.iter().chain(&qdd0).all(|x| x.is_finite()));
            let scale = q0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let qdd_scale = qdd0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let runs: Vec<_> = vk.iter().map(|&k| (k, run(k))).collect();
            for (kernel, (q, qdd)) in &runs {
                for (a, b) in q.iter().zip(&q0) {
                    assert!(
                        (a - b).abs() <= KERNEL_AGREEMENT_REL * scale,
                        "{kernel:?} n={n}: {a} vs {b}"
                    );
                }
                for (a, b) in qdd.iter().zip(&qdd0) {
                    assert!((a - b).abs() <= KERNEL_AGREEMENT_REL * qdd_scale, "n={n}");
                }
                assert_eq!(
                    q, &runs[0].1 .0,
                    "{kernel:?} n={n}: not bitwise the AVX2 kernel"
                );
                assert_eq!(qdd, &runs[0].1 .1);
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
    fn register_block_product_is_bitwise_the_slice_loop() {
        // `dense_block_into` keeps a block's rows of the right-hand side in registers; it claims the
        // operations of the loop over a slice (one fused or plain multiply-add per entry, column
        // after column), so both must give the same bits, for a 9-row block at row offset 8 (the
        // counterweight block of two 8-mode spans) and an 8-row block at offset 0.
        let x: Vec<f64> = (0..8).map(|i| 0.7 - 0.13 * i as f64).collect();
        let tr: Vec<f64> = (0..72)
            .map(|k| ((k * 37 % 23) as f64 - 11.0) / 7.0)
            .collect();
        let rhs0: Vec<f64> = (0..17).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let (mut a, mut b) = (rhs0.clone(), rhs0.clone());
        dense_block_into::<Plain, 9>(8, &x, &tr, &mut a);
        dense_block_slice::<Plain>(8, 9, &x, &tr, &mut b);
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(
            bits(&a),
            bits(&rhs0),
            "the block changed the right-hand side"
        );
        let (mut a, mut b) = (rhs0.clone(), rhs0);
        dense_block_into::<Plain, 8>(0, &x[..7], &tr[..56], &mut a);
        dense_block_slice::<Plain>(0, 8, &x[..7], &tr[..56], &mut b);
        assert_eq!(bits(&a), bits(&b));
    }

    #[test]
    fn family_storage_reproduces_the_dense_matrices() {
        // The family stores each constant matrix by its structure (dense block, diagonal, entries);
        // assembled back it must equal the dense weighted sum to rounding (1e-12 of the largest
        // entry; dropped structural zeros are below 1e-12 relative by definition), for the one-span
        // (A arrow, S diagonal, e eᵀ one entry) and the coupled family (blocks at offsets).
        let g = Galerkin::new(6);
        let s = RopeSystem {
            eta: 0.003,
            c_car: 50.0,
            rho_c: 0.58,
            ..sys()
        };
        let st = SpanState {
            l: 40.0,
            v: -5.0,
            a: 0.7,
        };
        let co = coeffs(&s, st);
        let asm = g.single_family().assemble(&co);
        let n = 6;
        let m_e = s.m_e(40.0);
        for j in 0..n {
            for i in 0..n {
                let k = j * n + i;
                let ee = g.e_vec[j] * g.e_vec[i];
                let m = s.rho * 40.0 * g.a[k] + m_e * ee;
                let k_ = s.rho * (0.7 - 2.0 * 25.0 / 40.0) * g.b[k]
                    + s.rho * 25.0 / 40.0 * g.d[k]
                    + s.ea / 40.0 * g.s[k]
                    + s.ea * s.eta * -5.0 / 1600.0 * g.e_mat[k];
                assert!((asm.m[k] - m).abs() < 1e-12 * 1e3, "M[{j},{i}]");
                assert!((asm.k[k] - k_).abs() < 1e-12 * 1e6, "K[{j},{i}]");
            }
        }
        let kinds: Vec<&str> = g
            .single_family()
            .terms()
            .iter()
            .map(|t| match t.pattern {
                Pattern::Dense { .. } => "dense",
                Pattern::Diagonal(_) => "diag",
                Pattern::Sparse(_) => "sparse",
            })
            .collect();
        assert_eq!(kinds, ["sparse", "dense", "dense", "diag", "dense", "diag"]);
        // Coupled: M is symmetric (model.md §8.4).
        let fam = g.coupled_family();
        let mut co = Coefficients::default();
        span_coefficients(&s, st, Excitation::default(), 0, &mut co);
        let sw = RopeSystem {
            m: 300.0,
            c_car: 0.0,
            ..s.clone()
        };
        span_coefficients(
            &sw,
            SpanState {
                l: 70.0,
                v: 5.0,
                a: -0.7,
            },
            Excitation::default(),
            11,
            &mut co,
        );
        co.0[22] = 61.0;
        let asm = fam.assemble(&co);
        let d = 2 * n + 1;
        for j in 0..d {
            for i in 0..d {
                assert!(
                    (asm.m[j * d + i] - asm.m[i * d + j]).abs() < 1e-12 * 1e3,
                    "M[{j},{i}]"
                );
            }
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

    /// Residual of the equation of motion `M x'' + C x' + K x − f` for the coefficients `co`,
    /// relative to the largest term (the Arnold–Brüls form satisfies it at every step, to rounding).
    fn motion_residual(it: &Solver, co: &Coefficients) -> f64 {
        let asm = it.family().assemble(co);
        let n = asm.n;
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

    /// A light, soft, fast-moving span: the transport term 2 rho v B dominates its effective matrix
    /// (dense and far from symmetric).
    fn pivoting_system() -> RopeSystem {
        RopeSystem {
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
        }
    }

    /// Slot of the [`with_kick`] term (unused by the rope families, which take at most 26).
    const KICK: usize = MAX_COEFFS - 1;

    /// `fam` plus a damping term at (1, 0) weighted by slot [`KICK`]: with the weight of [`kick`],
    /// `J_10 = gp 1e4` outweighs `J_00` (O(1–10) for the systems here) far beyond the pivot
    /// threshold, so row 1 must become the pivot of column 0; with weight 0 the term is absent.
    /// Inside the first span's block, so the envelope of a two-span family is unchanged.
    fn with_kick(mut fam: Family) -> Family {
        let n = fam.dim();
        let mut p = vec![0.0; n * n];
        p[n] = 1.0;
        fam.add(&p, None, Some(KICK), None);
        fam
    }

    /// `co` with the [`with_kick`] term switched on.
    fn kick(mut co: Coefficients) -> Coefficients {
        co.0[KICK] = 1e4;
        co
    }

    #[test]
    fn every_step_satisfies_the_equation_of_motion_with_and_without_row_exchanges() {
        // Steps alternate between a fast state (row exchanges) and a span at rest (none), so every
        // group mixes both. Each step's x'' must satisfy M x'' + C x' + K x = f at its coefficients
        // (the scheme's defining equation) to 1e-12 of the largest term (observed ~1e-16), on every
        // kernel.
        const RESIDUAL_REL: f64 = 1e-12;
        let s = RopeSystem {
            eta: 0.0,
            rho_c: 0.0,
            f: 0.0,
            c_car: 0.0,
            ..pivoting_system()
        };
        let h = 0.1;
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let fast = kick(coeffs(
            &s,
            SpanState {
                l: 1.0,
                v: -100.0,
                a: 0.0,
            },
        ));
        let rest = coeffs(&s, SpanState::at_rest(1.0));
        let fam = with_kick(Galerkin::new(8).single_family());
        let c = Coeffs::new(&p, h);
        let prog = Program::new(&fam, &fam.envelope());
        let ctx = Ctx {
            fam: &fam,
            c: &c,
            prog: &prog,
        };
        // Check the premise: pivoting exchanges rows for the kicked fast state, not at rest.
        assert!(
            factor_step::<Plain, 8>(8, ctx, &fast, &Envelope::dense(8))
                .unwrap()
                .pivoted
        );
        assert!(
            !factor_step::<Plain, 8>(8, ctx, &rest, &Envelope::dense(8))
                .unwrap()
                .pivoted
        );
        let cos: Vec<Coefficients> = (0..13)
            .map(|k| if k % 2 == 0 { fast } else { rest })
            .collect();
        let mut kernels = vec![Kernel::Portable];
        kernels.extend(vector_kernels(
            "every_step_satisfies_the_equation_of_motion",
        ));
        for kernel in kernels {
            let mut it = Solver::new(fam.clone(), h, p);
            assert!(it.set_kernel(kernel));
            it.set_static(&rest).unwrap();
            let mut steps = 0;
            it.advance(&cos, |k, it| {
                let r = motion_residual(it, &cos[k]);
                assert!(r < RESIDUAL_REL, "{kernel:?} step {k}: residual {r:e}");
                steps += 1;
                Ok::<(), ()>(())
            })
            .unwrap();
            assert_eq!(steps, cos.len());
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vectorised_factors_are_bitwise_the_scalar_fused_factors() {
        // The lane kernels claim the exact operations of the scalar fused kernel (`factor_step`)
        // for steps that need no row exchange, and hand the others to it: compare every step's
        // factors, pivots and coefficients bit for bit, on a group mixing exchange and no-exchange
        // steps and on a short group, for a compile-time and a runtime size, one span and two.
        // (`f64::mul_add` is correctly rounded with or without FMA hardware, so the scalar
        // reference needs no target feature.) Without the CPU features the test says so and checks
        // the scalar factors against the portable solve instead (`every_step_satisfies…`).
        let s = pivoting_system();
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let fast = |l: f64| {
            kick(coeffs(
                &s,
                SpanState {
                    l,
                    v: -100.0,
                    a: 0.3,
                },
            ))
        };
        let slow = |l: f64| coeffs(&s, SpanState { l, v: 1.0, a: -0.2 });
        // Two spans on one sheave: the car side as above, the counterweight side (slots from 11) in
        // the opposite motion on a span 2 m longer, the reflected sheave mass in slot 22.
        let two = |car: Coefficients, l: f64, v: f64| {
            let mut co = car;
            let st = SpanState {
                l: l + 2.0,
                v: -v,
                a: 0.1,
            };
            span_coefficients(&s, st, Excitation::default(), SPAN_SLOTS, &mut co);
            co.0[SheaveSlot::Mass as usize] = 61.0;
            co
        };
        let c = Coeffs::new(&p, 0.1);
        let kernels = vector_kernels("vectorised_factors_are_bitwise_the_scalar_fused_factors");
        for (n, coupled) in [(8usize, false), (7, false), (17, true), (9, true)] {
            let g = Galerkin::new(if coupled { n / 2 } else { n });
            let fam = with_kick(if coupled {
                g.coupled_family()
            } else {
                g.single_family()
            });
            assert_eq!(fam.dim(), n);
            // The coupled matrices are two blocks sharing the sheave row and column: not dense.
            assert_eq!(fam.envelope().is_dense(), !coupled, "n={n}");
            let prog = Program::new(&fam, &fam.envelope());
            let ctx = Ctx {
                fam: &fam,
                c: &c,
                prog: &prog,
            };
            let at = |fast_lane: bool, l: f64| match (fast_lane, coupled) {
                (true, false) => fast(l),
                (false, false) => slow(l),
                (true, true) => two(fast(l), l, -100.0),
                (false, true) => two(slow(l), l, 1.0),
            };
            let mixed: Vec<Coefficients> =
                (0..LANES).map(|k| at(k % 3 == 0, 1.0 + k as f64)).collect();
            // The second set reuses the plans of the first: a lane whose rows were exchanged keeps
            // its dense factors apart (`Group::dense`), and the next steps in that lane must read
            // only the envelope's entries, which the lane kernel assembles afresh.
            let env = fam.envelope();
            let mut plans: Vec<Plan> = kernels
                .iter()
                .map(|_| Plan::new(&env, fam.terms.len()))
                .collect();
            let short = vec![at(false, 5.0), at(true, 1.5), at(false, 3.0)];
            for cos in [mixed, short] {
                for (&kernel, plan) in kernels.iter().zip(plans.iter_mut()) {
                    for phase in 0..PHASES {
                        let next = Next {
                            cos: &cos,
                            phase,
                            to: phase + 1,
                            grp: 1,
                        };
                        let small = CONST_DIMS.contains(&n);
                        // SAFETY: `vector_kernels` returned only supported kernels.
                        let r = unsafe {
                            match (kernel, small) {
                                (Kernel::Avx512, true) => step_and_factor_avx512(
                                    Avx512Token::new().unwrap(),
                                    ctx,
                                    plan,
                                    None,
                                    Some(next),
                                ),
                                (Kernel::Avx512, false) => step_and_factor_avx512_big(
                                    Avx512Token::new().unwrap(),
                                    ctx,
                                    plan,
                                    None,
                                    Some(next),
                                ),
                                (_, true) => step_and_factor_fma(
                                    Avx2FmaToken::new().unwrap(),
                                    ctx,
                                    plan,
                                    None,
                                    Some(next),
                                ),
                                (_, false) => step_and_factor_fma_big(
                                    Avx2FmaToken::new().unwrap(),
                                    ctx,
                                    plan,
                                    None,
                                    Some(next),
                                ),
                            }
                        };
                        r.unwrap();
                    }
                    let grp = &plan.groups[1];
                    assert_eq!(grp.failed, None);
                    let exchanged = &grp.pivoted[..cos.len()];
                    assert!(
                        exchanged.contains(&true) && exchanged.contains(&false),
                        "n={n} {exchanged:?}"
                    );
                    let mut reference = Group::new(&fam.envelope(), fam.terms.len());
                    // Elimination inside the envelope skips exact zeros only: the dense
                    // elimination gives the same bits.
                    let mut dense = Group::new(&Envelope::dense(n), fam.terms.len());
                    for (k, co) in cos.iter().enumerate() {
                        reference.factor_scalar::<FusedAvx2, MAX_DIM>(n, ctx, co, k);
                        dense.factor_scalar::<FusedAvx2, MAX_DIM>(n, ctx, co, k);
                        // The entries the solve reads: all after an exchange, else the envelope's.
                        let read = |idx: usize| {
                            let (r, c) = (idx / n, idx % n);
                            grp.pivoted[k]
                                || (c <= r && r < env.lower_end(c).max(c + 1))
                                || (c > r && r >= env.upper_start(c))
                        };
                        let lane = |g: &Group| {
                            let lu: Vec<u64> = (0..n * n)
                                .filter(|&i| read(i))
                                .map(|i| g.factor(k, i / n, i % n).to_bits())
                                .collect();
                            let inv: Vec<u64> = g.invd.iter().map(|x| x.0[k].to_bits()).collect();
                            (lu, inv, g.pivoted[k])
                        };
                        assert_eq!(lane(grp), lane(&reference), "{kernel:?} n={n} step {k}");
                        assert_eq!(lane(&dense), lane(&reference), "dense n={n} step {k}");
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
        // `advance` factorises groups ahead (vectorised across steps where the CPU allows) while it
        // applies the previous group; the arithmetic is defined to be that of single steps, so the
        // states must agree bit for bit, for any number of steps (short last groups included).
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
    fn both_schedules_give_the_same_states_bit_for_bit() {
        // `advance` interleaves the next group's factorisation with the steps of one group, or (for
        // large systems) factorises each group before its steps: the same operations on the same
        // values, so every state after every step must agree bit for bit, for one span and for two
        // with the sheave, over two full groups and a short one.
        let s = sys();
        let p = GenAlpha::chung_hulbert(0.9).unwrap();
        let g = Galerkin::new(8);
        let span = |k: usize, l0: f64| SpanState {
            l: l0 - 0.012 * k as f64,
            v: -6.0,
            a: -1.0,
        };
        for coupled in [false, true] {
            let fam = if coupled {
                g.coupled_family()
            } else {
                g.single_family()
            };
            let cos: Vec<Coefficients> = (0..21)
                .map(|k| {
                    let mut co = Coefficients::default();
                    span_coefficients(&s, span(k, 100.0), Excitation::default(), 0, &mut co);
                    if coupled {
                        let w = span(k, 12.0);
                        let w = SpanState { v: -w.v, ..w };
                        span_coefficients(&s, w, Excitation::default(), SPAN_SLOTS, &mut co);
                        co.0[SheaveSlot::Mass as usize] = 61.0;
                        co.0[SheaveSlot::Damp as usize] = 2.0e4;
                        co.0[SheaveSlot::Stiff as usize] = 3.0e5;
                        co.0[SheaveSlot::Load as usize] = 150.0 * (k as f64).sin();
                    }
                    co
                })
                .collect();
            let mut first = Solver::new(fam.clone(), 0.002, p);
            // The default schedule: interleaved for one span (2 × 4 KiB of factors), in turn for
            // two spans and the sheave (2 × 10.3 KiB), see `OVERLAP_BUDGET_BYTES`.
            assert_eq!(first.overlap, !coupled);
            first.set_static(&cos[0]).unwrap();
            let mut second = first.clone();
            second.overlap = !first.overlap;
            let run = |it: &mut Solver| {
                let mut states = Vec::new();
                it.advance(&cos, |_, it| {
                    states.push((it.q().to_vec(), it.qd().to_vec(), it.qdd().to_vec()));
                    Ok::<(), ()>(())
                })
                .unwrap();
                states
            };
            let (a, b) = (run(&mut first), run(&mut second));
            assert_eq!(a.len(), cos.len());
            assert!(a.last().unwrap().0.iter().any(|&x| x != 0.0));
            assert_eq!(a, b, "coupled = {coupled}");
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
