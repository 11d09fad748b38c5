//! The constant Galerkin matrices of model.md §4 and the assembly of `M, C, K, f` from them.
//!
//! Storage: dense row-major `N × N`, entry `(j, i)` at `j * N + i` — row `j` is the weighting function
//! `φ_j`, column `i` the trial function `φ_i`, so `(M q)_j = Σ_i M[j][i] q_i`.
//!
//! The seven constant arrays are integrated once with a composite Gauss–Legendre rule
//! ([`super::basis::composite_rule`]); the time-varying matrices are scalar-weighted sums of them:
//!
//! ```text
//! M = rho l A + m_e e eᵀ
//! C = 2 rho v B + (EA eta / l) S + c_car e eᵀ
//! K = rho (a − 2 v²/l) B + rho (v²/l) D + (EA / l) S + (EA eta v / l²) E
//! f = rho l (g − a) b + (m_e (g − a) + F) e
//! ```

// Index loops mirror the matrix formulas (j: row / weighting function, i: column / trial function).
#![allow(clippy::needless_range_loop)]

use super::basis::{composite_rule, ddphi, dphi, phi};
use super::RopeSystem;
use crate::problem::G;

/// Span kinematics in the x-down frame of model.md §2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanState {
    /// Unstretched span sheave → car `l` \[m\].
    pub l: f64,
    /// `v = dl/dt` [m/s] (negative on an up trip).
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

/// The constant Galerkin arrays for `N` modes (model.md §4 table), all dimensionless.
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
    /// `φ_i'(0)` (slope of each basis function at the sheave), for the sheave tension.
    pub dphi0: Vec<f64>,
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
        let mut b_vec = vec![0.0; n];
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
        }
    }

    /// [`Galerkin::new`] for `n` modes, computed once per `n` per process and then cloned (the
    /// quadrature is a noticeable share of a short simulation; the arrays depend on `n` only).
    pub fn cached(n: usize) -> Galerkin {
        use std::collections::HashMap;
        use std::sync::{Arc, Mutex, OnceLock};
        static CACHE: OnceLock<Mutex<HashMap<usize, Arc<Galerkin>>>> = OnceLock::new();
        let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
        let found = cache
            .lock()
            .map(|mut m| Arc::clone(m.entry(n).or_insert_with(|| Arc::new(Galerkin::new(n)))));
        match found {
            Ok(g) => (*g).clone(),
            // A poisoned lock (a panic elsewhere while holding it): compute afresh.
            Err(_) => Galerkin::new(n),
        }
    }

    /// Assemble `M, C, K, f` of model.md §4 for the system at span state `st` (allocates; for set-up,
    /// tests and diagnostics — the integrator assembles its effective matrix in place).
    pub fn assemble(&self, sys: &RopeSystem, st: SpanState) -> Assembled {
        let n = self.n;
        let SpanState { l, v, a } = st;
        let m_e = sys.m_e(l);
        let (rho, ea, eta) = (sys.rho, sys.ea, sys.eta);
        let mut m = vec![0.0; n * n];
        let mut c = vec![0.0; n * n];
        let mut k = vec![0.0; n * n];
        for idx in 0..n * n {
            m[idx] = rho * l * self.a[idx];
            c[idx] = 2.0 * rho * v * self.b[idx] + ea * eta / l * self.s[idx];
            k[idx] = rho * (a - 2.0 * v * v / l) * self.b[idx]
                + rho * v * v / l * self.d[idx]
                + ea / l * self.s[idx]
                + ea * eta * v / (l * l) * self.e_mat[idx];
        }
        for j in 0..n {
            for i in 0..n {
                let ee = self.e_vec[j] * self.e_vec[i];
                m[j * n + i] += m_e * ee;
                c[j * n + i] += sys.c_car * ee;
            }
        }
        let f = (0..n)
            .map(|j| rho * l * (G - a) * self.b_vec[j] + (m_e * (G - a) + sys.f) * self.e_vec[j])
            .collect();
        Assembled { n, m, c, k, f }
    }
}

/// `M, C, K` (row-major `N × N`) and `f` (length `N`) at one instant: units kg, N·s/m, N/m and N.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembled {
    /// Number of modes.
    pub n: usize,
    /// Mass matrix \[kg\].
    pub m: Vec<f64>,
    /// Damping and gyroscopic matrix [N·s/m].
    pub c: Vec<f64>,
    /// Stiffness matrix [N/m].
    pub k: Vec<f64>,
    /// Load vector \[N\].
    pub f: Vec<f64>,
}

/// Pivot magnitude below which a matrix is treated as singular (relative to the largest entry).
const SINGULAR_PIVOT_REL: f64 = 1e-14;

/// Solve the dense system `mat x = rhs` in place by Gaussian elimination with partial pivoting.
/// `mat` (row-major `n × n`) is destroyed; `rhs` becomes the solution. Returns `false` if a pivot
/// vanishes (singular or non-finite matrix). No allocation.
#[inline(always)]
pub fn solve_in_place(n: usize, mat: &mut [f64], rhs: &mut [f64]) -> bool {
    let mat = &mut mat[..n * n];
    let rhs = &mut rhs[..n];
    let mut scale = 0.0f64;
    for x in mat.iter() {
        scale = scale.max(x.abs());
    }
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
        if piv != col {
            for c in 0..n {
                mat.swap(col * n + c, piv * n + c);
            }
            rhs.swap(col, piv);
        }
        let inv = 1.0 / mat[col * n + col];
        let (top, bottom) = mat.split_at_mut((col + 1) * n);
        let prow = &top[col * n..col * n + n];
        let rc = rhs[col];
        // Full-width row updates (the entries left of `col` are already zero in both rows): a fixed trip
        // count of `n` vectorises cleanly, which beats skipping the zeros for the small `n` used here.
        for (row, r) in bottom.chunks_exact_mut(n).zip(rhs[col + 1..].iter_mut()) {
            let factor = row[col] * inv;
            for (x, &pv) in row.iter_mut().zip(prow) {
                *x -= factor * pv;
            }
            *r -= factor * rc;
        }
    }
    for col in (0..n).rev() {
        let mut acc = rhs[col];
        for c in col + 1..n {
            acc -= mat[col * n + c] * rhs[c];
        }
        rhs[col] = acc / mat[col * n + col];
    }
    true
}

/// Natural angular frequencies [rad/s] of the fixed span `l` (no motion, no damping), ascending: the
/// roots of `det(K − ω² M) = 0` with `M = rho l A + m_e e eᵀ`, `K = (EA / l) S`, both symmetric positive
/// definite, solved as the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ` with `M = L Lᵀ` (nalgebra).
///
/// Returns `None` if `M` is not positive definite (bad parameters).
pub fn modal_frequencies(sys: &RopeSystem, l: f64, n: usize) -> Option<Vec<f64>> {
    use nalgebra::DMatrix;
    let g = Galerkin::new(n);
    let asm = g.assemble(
        &RopeSystem {
            eta: 0.0,
            c_car: 0.0,
            ..sys.clone()
        },
        SpanState::at_rest(l),
    );
    let m = DMatrix::from_row_slice(n, n, &asm.m);
    let k = DMatrix::from_row_slice(n, n, &asm.k);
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
        // second call (served from the cache).
        for n in [1usize, 8, 5, 8] {
            assert_eq!(Galerkin::cached(n), Galerkin::new(n), "n={n}");
        }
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

    #[test]
    fn solver_matches_known_solution() {
        // A non-symmetric 4×4 system that needs pivoting (zero leading entry); x = (1, −2, 3, 0.5).
        let m0 = [
            0.0, 2.0, 1.0, -1.0, 3.0, 1.0, 0.0, 2.0, 1.0, -1.0, 4.0, 0.0, 2.0, 0.0, 1.0, 5.0,
        ];
        let x = [1.0, -2.0, 3.0, 0.5];
        let mut rhs: Vec<f64> = (0..4)
            .map(|r| (0..4).map(|c| m0[r * 4 + c] * x[c]).sum())
            .collect();
        let mut m = m0;
        assert!(solve_in_place(4, &mut m, &mut rhs));
        for c in 0..4 {
            assert!((rhs[c] - x[c]).abs() < 1e-13);
        }
        let mut sing = [1.0, 2.0, 2.0, 4.0];
        let mut r = [1.0, 1.0];
        assert!(!solve_in_place(2, &mut sing, &mut r));
    }
}
