//! The equations of motion: the constant Galerkin arrays of model.md §4, the coefficients that make
//! `M, C, K, f` of one span (§4) and of two spans coupled through the sheave (§8.4) from them, and
//! the tensions at the sheave and at the car (§8.5, §3). This is the only place the equations of
//! motion are written; the integrator ([`super::integrator`]) sums what this module describes.
//!
//! # One span (model.md §4)
//!
//! Storage: dense row-major `N × N`, entry `(j, i)` at `j * N + i` — row `j` is the weighting function
//! `φ_j`, column `i` the trial function `φ_i`. The seven constant arrays are integrated once with a
//! composite Gauss–Legendre rule ([`super::basis::composite_rule`]); the time-varying matrices are
//! scalar-weighted sums of them:
//!
//! ```text
//! M = rho l A + m_e e eᵀ
//! C = 2 rho v B + (EA eta / l) S + c_car e eᵀ
//! K = rho (a − 2 v²/l) B + rho (v²/l) D + (EA / l) S + (EA eta v / l²) E
//! f = rho l (g − a − δ̈) b + (m_e (g − a − δ̈) + F − c_car δ̇) e
//! ```
//!
//! (`δ = 0` for a rigid sheave; with eccentricity `δ` moves the departure point, a base excitation.)
//!
//! # Two spans and the sheave (model.md §8.4)
//!
//! The rim displacement `w` is one more trial function on each side, uniform in `x`: `ψ = σ` with
//! `σ = +1` on the car side (rope paid out to the car) and `σ = −1` on the counterweight side. On the
//! extended basis `(φ_1 … φ_N, ψ)` the arrays above gain one row and column: `A_ψi = σ b_i`,
//! `A_ψψ = 1`, `B_ψi = σ β1_i` with `β1_i = ∫ (1 − ξ) φ_i'`, `D_ψi = σ β2_i` with
//! `β2_i = ∫ (1 − ξ)² φ_i''`, `b_ψ = e_ψ = σ`, and zero elsewhere (`ψ' = 0`). Each side's `M, C, K, f` of
//! §4 on its extended basis, plus the sheave `m_s ẅ + K_p ẇ + K_i w = F_ff − m_s a + F_r` on the
//! shared `w`, is exactly the system of §8.4: the `ψ` rows are the sheave row (weighting with the
//! rigid shift), the `ψ` columns the coupling `h = rho l b + m_e e` (and `c_car e`), and the `ψ`
//! loads `M*(g − a − δ̈) + F − c_car δ̇` of the two sides with the feed-forward `F_ff` leave
//! `−(M_c* − M_w*) δ̈ − c_car δ̇ + F_r` on the sheave row. The unknowns are ordered `(q, w, p)`: the
//! car side occupies rows `0 ..= N`, the counterweight side `N ..= 2N`, sharing row `N` (`w`).
//!
//! # Tension at the sheave (model.md §8.5)
//!
//! The `ψ` row of a side, divided by `σ`, is the rope tension at its departure point:
//!
//! ```text
//! N(0) = M*(g − a − δ̈ − ẅ_s) + F − c_car (ẇ_s + δ̇ + q̇_1) − hᵀ q̈
//!        − rho [ 2 v β1ᵀ q̇ + ( (a − 2 v²/l) β1ᵀ + (v²/l) β2ᵀ ) q ],    M* = m_e + rho l,  w_s = σ w
//! ```
//!
//! exact in statics (`(m_e + rho l) g + F` at rest), unlike the series slope `EA u_x(0)`, which
//! converges like `1/N` (2.5 % of `rho g l` low at `N = 8`).

// Index loops mirror the matrix formulas (j: row / weighting function, i: column / trial function).
#![allow(clippy::needless_range_loop)]

use super::basis::{composite_rule, ddphi, dphi, phi};
use super::integrator::{Assembled, Coefficients, Family};
use super::RopeSystem;
use crate::consts::G;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// Span kinematics in the x-down frame of model.md §2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanState {
    /// Unstretched span departure point → end mass `l` \[m\].
    pub l: f64,
    /// `v = dl/dt` [m/s] (negative on an up trip for the car side).
    pub v: f64,
    /// `a = dv/dt` [m/s²].
    pub a: f64,
}

impl SpanState {
    /// The span at rest: `v = a = 0`.
    pub fn at_rest(l: f64) -> SpanState {
        SpanState { l, v: 0.0, a: 0.0 }
    }
}

/// Base excitation of the departure point by the sheave eccentricity (model.md §8.1): `δ` \[m\],
/// `δ̇` [m/s] and `δ̈` [m/s²], down.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Excitation {
    /// `δ` \[m\].
    pub disp: f64,
    /// `δ̇` [m/s].
    pub vel: f64,
    /// `δ̈` [m/s²].
    pub acc: f64,
}

/// The constant Galerkin arrays for `N` modes (model.md §4 table, §8.4 coupling vectors), all
/// dimensionless.
#[derive(Debug, Clone, PartialEq)]
pub struct Galerkin {
    /// Number of modes `N`.
    pub n: usize,
    /// `A_ji = ∫ φ_j φ_i`.
    pub a: Vec<f64>,
    /// `B_ji = ∫ (1 − ξ) φ_j φ_i'`.
    pub b: Vec<f64>,
    /// `D_ji = ∫ (1 − ξ)² φ_j φ_i''`.
    pub d: Vec<f64>,
    /// `S_ji = ∫ φ_j' φ_i'`.
    pub s: Vec<f64>,
    /// `E_ji = ∫ φ_j' [ (1 − ξ) φ_i'' − φ_i' ]`.
    pub e_mat: Vec<f64>,
    /// `b_j = ∫ φ_j`.
    pub b_vec: Vec<f64>,
    /// `e_j = φ_j(1)` = `(1, 0, …, 0)`.
    pub e_vec: Vec<f64>,
    /// `φ_i'(0)` (slope of each basis function at the sheave).
    pub dphi0: Vec<f64>,
    /// `β1_i = ∫ (1 − ξ) φ_i'` (model.md §8.4).
    pub beta1: Vec<f64>,
    /// `β2_i = ∫ (1 − ξ)² φ_i''` (model.md §8.4).
    pub beta2: Vec<f64>,
}

/// Quadrature panels per mode: `panels = PANELS_PER_MODE * N` keeps at most half a period of the
/// fastest integrand factor per 12-point panel (see [`composite_rule`]).
const PANELS_PER_MODE: usize = 2;

impl Galerkin {
    /// Integrate the constant arrays for `n ≥ 1` modes (one-time composite Gauss–Legendre quadrature).
    pub fn new(n: usize) -> Galerkin {
        let (xs, ws) = composite_rule(PANELS_PER_MODE * n.max(1));
        let nn = n * n;
        let (mut a, mut b, mut d, mut s, mut e_mat) = (
            vec![0.0; nn],
            vec![0.0; nn],
            vec![0.0; nn],
            vec![0.0; nn],
            vec![0.0; nn],
        );
        let (mut b_vec, mut beta1, mut beta2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut p = vec![0.0; n];
        let mut dp = vec![0.0; n];
        let mut ddp = vec![0.0; n];
        for (&xi, &w) in xs.iter().zip(&ws) {
            for i in 0..n {
                p[i] = phi(i, xi);
                dp[i] = dphi(i, xi);
                ddp[i] = ddphi(i, xi);
            }
            let r = 1.0 - xi;
            for j in 0..n {
                b_vec[j] += w * p[j];
                beta1[j] += w * r * dp[j];
                beta2[j] += w * r * r * ddp[j];
                for i in 0..n {
                    let k = j * n + i;
                    a[k] += w * p[j] * p[i];
                    b[k] += w * r * p[j] * dp[i];
                    d[k] += w * r * r * p[j] * ddp[i];
                    s[k] += w * dp[j] * dp[i];
                    e_mat[k] += w * dp[j] * (r * ddp[i] - dp[i]);
                }
            }
        }
        let e_vec = (0..n).map(|j| phi(j, 1.0).round()).collect();
        let dphi0 = (0..n).map(|i| dphi(i, 0.0)).collect();
        Galerkin {
            n,
            a,
            b,
            d,
            s,
            e_mat,
            b_vec,
            e_vec,
            dphi0,
            beta1,
            beta2,
        }
    }

    /// `M, C, K, f` of model.md §4 for one span at span state `st` (allocates; for set-up, tests and
    /// diagnostics — the integrator assembles its effective matrix itself from the same family).
    pub fn assemble(&self, sys: &RopeSystem, st: SpanState) -> Assembled {
        let mut co = Coefficients::default();
        span_coefficients(sys, st, Excitation::default(), 0, &mut co);
        self.single_family().assemble(&co)
    }

    /// The extended arrays of one side (model.md §8.4; see the module doc): local size `N + 1`
    /// with `ψ = sigma` last when `rim`, else the `N × N` arrays of §4. Returns the six matrices of
    /// [`SpanSlot`] order `A, B, D, S, E, e eᵀ` and the two loads `b, e`.
    fn side_arrays(&self, sigma: f64, rim: bool) -> ([Vec<f64>; 6], [Vec<f64>; 2]) {
        let n = self.n;
        let m = if rim { n + 1 } else { n };
        let pad = |src: &[f64]| {
            let mut x = vec![0.0; m * m];
            for j in 0..n {
                x[j * m..j * m + n].copy_from_slice(&src[j * n..j * n + n]);
            }
            x
        };
        let (mut a, mut b, mut d) = (pad(&self.a), pad(&self.b), pad(&self.d));
        let (s, e_mat) = (pad(&self.s), pad(&self.e_mat));
        let mut ev = self.e_vec.clone();
        let mut bv = self.b_vec.clone();
        if rim {
            for i in 0..n {
                a[n * m + i] = sigma * self.b_vec[i];
                a[i * m + n] = sigma * self.b_vec[i];
                b[n * m + i] = sigma * self.beta1[i];
                d[n * m + i] = sigma * self.beta2[i];
            }
            a[n * m + n] = 1.0;
            ev.push(sigma);
            bv.push(sigma);
        }
        let mut ee = vec![0.0; m * m];
        for j in 0..m {
            for i in 0..m {
                ee[j * m + i] = ev[j] * ev[i];
            }
        }
        ([a, b, d, s, e_mat, ee], [bv, ev])
    }

    /// Add one side to `fam`: local index `k` of the side goes to `map[k]`, its coefficients sit at
    /// slots `base ..` ([`SpanSlot`]).
    fn add_side(&self, fam: &mut Family, sigma: f64, rim: bool, map: &[usize], base: usize) {
        let dim = fam.dim();
        let m = map.len();
        let (mats, loads) = self.side_arrays(sigma, rim);
        let embed = |x: &[f64]| {
            let mut y = vec![0.0; dim * dim];
            for j in 0..m {
                for i in 0..m {
                    y[map[j] * dim + map[i]] = x[j * m + i];
                }
            }
            y
        };
        let s = |k: SpanSlot| Some(base + k as usize);
        use SpanSlot::*;
        fam.add(&embed(&mats[0]), s(AMass), None, None);
        fam.add(&embed(&mats[1]), None, s(BDamp), s(BStiff));
        fam.add(&embed(&mats[2]), None, None, s(DStiff));
        fam.add(&embed(&mats[3]), None, s(SDamp), s(SStiff));
        fam.add(&embed(&mats[4]), None, None, s(EStiff));
        fam.add(&embed(&mats[5]), s(EeMass), s(EeDamp), None);
        for (y, slot) in loads.iter().zip([LoadB, LoadE]) {
            let mut v = vec![0.0; dim];
            for k in 0..m {
                v[map[k]] = y[k];
            }
            fam.add_load(&v, base + slot as usize);
        }
    }

    /// The family of one span with a rigid sheave (model.md §4): size `N`, slots `0 ..`
    /// ([`span_coefficients`] with `base = 0`).
    pub fn single_family(&self) -> Family {
        let mut fam = Family::new(self.n);
        let map: Vec<usize> = (0..self.n).collect();
        self.add_side(&mut fam, 1.0, false, &map, 0);
        fam
    }

    /// The family of two spans coupled through the sheave (model.md §8.4): size `2N + 1`,
    /// unknowns `(q, w, p)`; car-side slots from 0, counterweight side from [`SPAN_SLOTS`], sheave
    /// slots [`SheaveSlot`] ([`super::drive::coupled_coefficients`]).
    pub fn coupled_family(&self) -> Family {
        let n = self.n;
        let mut fam = Family::new(2 * n + 1);
        let car: Vec<usize> = (0..=n).collect();
        let cwt: Vec<usize> = (n + 1..=2 * n).chain([n]).collect();
        self.add_side(&mut fam, 1.0, true, &car, 0);
        self.add_side(&mut fam, -1.0, true, &cwt, SPAN_SLOTS);
        let dim = 2 * n + 1;
        let mut unit = vec![0.0; dim * dim];
        unit[n * dim + n] = 1.0;
        use SheaveSlot::*;
        fam.add(
            &unit,
            Some(Mass as usize),
            Some(Damp as usize),
            Some(Stiff as usize),
        );
        let mut e = vec![0.0; dim];
        e[n] = 1.0;
        fam.add_load(&e, Load as usize);
        fam
    }
}

/// The constant arrays per mode count, each computed once per cache and then shared by every
/// simulation given the cache: a value held by whoever runs many simulations (the assessment of a
/// design runs every case and scenario with one) and passed to the functions that need the arrays
/// (the quadrature is a noticeable share of a short simulation; the arrays depend on `N` only).
#[derive(Debug, Default)]
pub struct ModeCache {
    arrays: Mutex<BTreeMap<usize, Arc<Galerkin>>>,
}

impl ModeCache {
    /// An empty cache.
    pub fn new() -> ModeCache {
        ModeCache::default()
    }

    /// The arrays for `n` modes ([`Galerkin::new`], computed on the first request for `n`).
    pub fn get(&self, n: usize) -> Arc<Galerkin> {
        match self.arrays.lock() {
            Ok(mut m) => Arc::clone(m.entry(n).or_insert_with(|| Arc::new(Galerkin::new(n)))),
            // A poisoned lock (a panic elsewhere while holding it): compute afresh.
            Err(_) => Arc::new(Galerkin::new(n)),
        }
    }
}

/// Coefficient slots of one span, relative to its base.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpanSlot {
    /// `rho l` (A in M) \[kg\].
    AMass = 0,
    /// `2 rho v` (B in C) [kg/s].
    BDamp,
    /// `rho (a − 2 v²/l)` (B in K) [kg/s²].
    BStiff,
    /// `rho v²/l` (D in K) [kg/s²].
    DStiff,
    /// `EA eta / l` (S in C) [N·s/m].
    SDamp,
    /// `EA / l` (S in K) [N/m].
    SStiff,
    /// `EA eta v / l²` (E in K) [N/m].
    EStiff,
    /// `m_e` (e eᵀ in M) \[kg\].
    EeMass,
    /// `c_car` (e eᵀ in C) [N·s/m].
    EeDamp,
    /// `rho l (g − a − δ̈)` (weight of `b` in f) \[N\].
    LoadB,
    /// `m_e (g − a − δ̈) + F − c_car δ̇` (weight of `e` in f) \[N\].
    LoadE,
}

/// Slots per span.
pub const SPAN_SLOTS: usize = 11;

/// Coefficient slots of the sheave row (absolute).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SheaveSlot {
    /// `m_s` \[kg\].
    Mass = 2 * SPAN_SLOTS as isize,
    /// `K_p` [N·s/m].
    Damp,
    /// `K_i` [N/m].
    Stiff,
    /// `F_ff − m_s a + F_r` \[N\].
    Load,
}

/// The §4 coefficients of one span (`sys` at `st`, departure point excited by `exc`) into slots
/// `base ..` of `co` ([`SpanSlot`]).
#[inline(always)]
pub fn span_coefficients(
    sys: &RopeSystem,
    st: SpanState,
    exc: Excitation,
    base: usize,
    co: &mut Coefficients,
) {
    let SpanState { l, v, a } = st;
    let m_e = sys.m_e(l);
    let (rho, ea, eta) = (sys.rho, sys.ea, sys.eta);
    let inv_l = 1.0 / l;
    let v_l = v * inv_l;
    let k_s = ea * inv_l;
    let c_s = k_s * eta;
    let gl = G - a - exc.acc;
    let x = &mut co.0[base..base + SPAN_SLOTS];
    x[SpanSlot::AMass as usize] = rho * l;
    x[SpanSlot::BDamp as usize] = 2.0 * rho * v;
    x[SpanSlot::BStiff as usize] = rho * (a - 2.0 * v * v_l);
    x[SpanSlot::DStiff as usize] = rho * v * v_l;
    x[SpanSlot::SDamp as usize] = c_s;
    x[SpanSlot::SStiff as usize] = k_s;
    x[SpanSlot::EStiff as usize] = c_s * v_l;
    x[SpanSlot::EeMass as usize] = m_e;
    x[SpanSlot::EeDamp as usize] = sys.c_car;
    x[SpanSlot::LoadB as usize] = rho * l * gl;
    x[SpanSlot::LoadE as usize] = m_e * gl + sys.f - sys.c_car * exc.vel;
}

/// The quasi-static tension at the departure point `M*(g − a) + F` \[N\], `M* = m_e + rho l`: the
/// load the feed-forward takes (model.md §8.3).
#[inline(always)]
pub fn quasi_static_load(sys: &RopeSystem, st: SpanState) -> f64 {
    (sys.m_e(st.l) + sys.rho * st.l) * (G - st.a) + sys.f
}

/// Motion of the rim as one side sees it: `w_s = σ w` and its rates \[m, m/s, m/s²\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rim {
    /// `w_s` \[m\].
    pub w: f64,
    /// `ẇ_s` [m/s].
    pub wd: f64,
    /// `ẅ_s` [m/s²].
    pub wdd: f64,
}

/// Tension at the departure point per rope `N(0)` \[N\] by the equilibrium form of model.md §8.5
/// (see the module doc), for the side state `q, q̇, q̈` of `sys` at `st`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn sheave_tension(
    g: &Galerkin,
    sys: &RopeSystem,
    st: SpanState,
    exc: Excitation,
    rim: Rim,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> f64 {
    let SpanState { l, v, a } = st;
    let m_e = sys.m_e(l);
    let rho_l = sys.rho * l;
    let (mut hq, mut b1q, mut b1qd, mut b2q) = (0.0, 0.0, 0.0, 0.0);
    // Slices of one length: no index checks in the loop.
    let n = g.n;
    let (bv, ev, b1, b2) = (&g.b_vec[..n], &g.e_vec[..n], &g.beta1[..n], &g.beta2[..n]);
    let (q, qd, qdd) = (&q[..n], &qd[..n], &qdd[..n]);
    for i in 0..n {
        hq += (rho_l * bv[i] + m_e * ev[i]) * qdd[i];
        b1q += b1[i] * q[i];
        b1qd += b1[i] * qd[i];
        b2q += b2[i] * q[i];
    }
    let m_star = m_e + rho_l;
    m_star * (G - a - exc.acc - rim.wdd) + sys.f
        - sys.c_car * (rim.wd + exc.vel + qd[0])
        - hq
        - sys.rho * (2.0 * v * b1qd + (a - 2.0 * v * v / l) * b1q + v * v / l * b2q)
}

/// Tension at the end mass per rope `N(l)` \[N\] from its condition (model.md §3 with the rim and
/// the eccentricity, §8.2): `m_e (g − a − δ̈ − ẅ_s − q̈_1) + F − c_car (q̇_1 + ẇ_s + δ̇)`.
#[inline(always)]
pub fn car_tension(
    sys: &RopeSystem,
    st: SpanState,
    exc: Excitation,
    rim: Rim,
    qd: &[f64],
    qdd: &[f64],
) -> f64 {
    sys.m_e(st.l) * (G - st.a - exc.acc - rim.wdd - qdd[0]) + sys.f
        - sys.c_car * (qd[0] + rim.wd + exc.vel)
}

/// Natural angular frequencies [rad/s] of the fixed span `l` (no motion, no damping), ascending: the
/// roots of `det(K − ω² M) = 0` with `M = rho l A + m_e e eᵀ`, `K = (EA / l) S`, both symmetric positive
/// definite, solved as the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ` with `M = L Lᵀ` (nalgebra).
///
/// Returns `None` if `M` is not positive definite (bad parameters). The arrays come from `cache`.
pub fn modal_frequencies(
    cache: &ModeCache,
    sys: &RopeSystem,
    l: f64,
    n: usize,
) -> Option<Vec<f64>> {
    let g = cache.get(n);
    let asm = g.assemble(
        &RopeSystem {
            eta: 0.0,
            c_car: 0.0,
            ..sys.clone()
        },
        SpanState::at_rest(l),
    );
    symmetric_frequencies(n, &asm.m, &asm.k)
}

/// `√λ` of `K x = λ M x` for symmetric `M` (positive definite) and `K`, ascending [rad/s].
pub fn symmetric_frequencies(n: usize, m: &[f64], k: &[f64]) -> Option<Vec<f64>> {
    use nalgebra::DMatrix;
    let m = DMatrix::from_row_slice(n, n, m);
    let k = DMatrix::from_row_slice(n, n, k);
    let chol = m.cholesky()?;
    let linv = chol.l().try_inverse()?;
    let sym = &linv * k * linv.transpose();
    let sym = (&sym + sym.transpose()) * 0.5;
    let mut w: Vec<f64> = sym
        .symmetric_eigenvalues()
        .iter()
        .map(|&x| x.max(0.0).sqrt())
        .collect();
    w.sort_by(|a, b| a.total_cmp(b));
    Some(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Quadrature of the Galerkin integrands is exact to rounding; entries reach (Nπ)² ≈ 10⁴.
    const MATRIX_TOL: f64 = 1e-10;

    fn sign(k: usize) -> f64 {
        if k.is_multiple_of(2) {
            1.0
        } else {
            -1.0
        }
    }

    #[test]
    fn cached_arrays_are_the_computed_ones() {
        // The cache must hand out exactly what the quadrature computes, for every n asked, also on a
        // second call, which is served from the cache (the same shared arrays, not computed again).
        let cache = ModeCache::new();
        for n in [1usize, 8, 5, 8] {
            assert_eq!(*cache.get(n), Galerkin::new(n), "n={n}");
        }
        assert!(Arc::ptr_eq(&cache.get(8), &cache.get(8)));
        // Two caches share nothing.
        assert!(!Arc::ptr_eq(&cache.get(8), &ModeCache::new().get(8)));
    }

    #[test]
    fn closed_forms_of_a_s_b() {
        // Closed forms by elementary integration:
        // A_11 = 1/3, A_1,k+1 = ∫ ξ sin kπξ = (−1)^{k+1}/(kπ), A_{k+1,l+1} = δ_kl / 2;
        // S_11 = 1, S_{k+1,k+1} = (kπ)²/2, all other S entries 0 (∫ cos kπξ = 0);
        // b_1 = 1/2, b_{k+1} = (1 − (−1)^k)/(kπ).
        let n = 10;
        let g = Galerkin::new(n);
        for j in 0..n {
            for i in 0..n {
                let a = g.a[j * n + i];
                let exact_a = match (j, i) {
                    (0, 0) => 1.0 / 3.0,
                    (0, k) | (k, 0) => -sign(k) / (k as f64 * PI),
                    (x, y) if x == y => 0.5,
                    _ => 0.0,
                };
                assert!((a - exact_a).abs() < MATRIX_TOL, "A[{j},{i}]");
                let s = g.s[j * n + i];
                let exact_s = match (j, i) {
                    (0, 0) => 1.0,
                    (x, y) if x == y => (x as f64 * PI).powi(2) / 2.0,
                    _ => 0.0,
                };
                assert!((s - exact_s).abs() < MATRIX_TOL, "S[{j},{i}]");
            }
            let exact_b = if j == 0 {
                0.5
            } else {
                (1.0 - sign(j)) / (j as f64 * PI)
            };
            assert!((g.b_vec[j] - exact_b).abs() < MATRIX_TOL);
        }
        assert_eq!(g.e_vec[0], 1.0);
        assert!(g.e_vec[1..].iter().all(|&x| x == 0.0));
        // B_11 = ∫ (1 − ξ) ξ = 1/6.
        assert!((g.b[0] - 1.0 / 6.0).abs() < MATRIX_TOL);
    }

    #[test]
    fn integration_by_parts_identities() {
        // B + Bᵀ = A: ∫ (1−ξ)(φ_j φ_i)' = [(1−ξ) φ_j φ_i]_0^1 + ∫ φ_j φ_i and the boundary term vanishes.
        // D − 2B is symmetric: D_ji = −∫ (1−ξ)² φ_j' φ_i' + 2 B_ji (parts; φ(0) = 0, (1−ξ)² = 0 at 1).
        // E_j1 = −∫ φ_j' = −φ_j(1) (φ_1'' = 0, φ_1' = 1).
        let n = 12;
        let g = Galerkin::new(n);
        for j in 0..n {
            for i in 0..n {
                let (ji, ij) = (j * n + i, i * n + j);
                assert!((g.b[ji] + g.b[ij] - g.a[ji]).abs() < MATRIX_TOL);
                let w_ji = g.d[ji] - 2.0 * g.b[ji];
                let w_ij = g.d[ij] - 2.0 * g.b[ij];
                assert!((w_ji - w_ij).abs() < MATRIX_TOL * 1e2, "D-2B at {j},{i}");
            }
            assert!((g.e_mat[j * n] + g.e_vec[j]).abs() < MATRIX_TOL);
        }
    }
}
