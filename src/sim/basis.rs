//! Galerkin basis of model.md §4 on the normalised span `ξ = x / l ∈ [0, 1]`, and Gauss–Legendre
//! quadrature used once to integrate the constant matrices.
//!
//! Basis: `φ_1 = ξ`, `φ_{k+1} = sin(k π ξ)` for `k = 1 … N−1`. Index `i` below is zero-based, so
//! `phi(0, ξ) = ξ` and `phi(i, ξ) = sin(i π ξ)` for `i ≥ 1`.

use std::f64::consts::PI;

/// Value of basis function `i` (zero-based) at `xi` [-].
pub fn phi(i: usize, xi: f64) -> f64 {
    if i == 0 {
        xi
    } else {
        (i as f64 * PI * xi).sin()
    }
}

/// First derivative `dφ_i/dξ` of basis function `i` (zero-based) at `xi` [-].
pub fn dphi(i: usize, xi: f64) -> f64 {
    if i == 0 {
        1.0
    } else {
        let k = i as f64 * PI;
        k * (k * xi).cos()
    }
}

/// Second derivative `d²φ_i/dξ²` of basis function `i` (zero-based) at `xi` [-].
pub fn ddphi(i: usize, xi: f64) -> f64 {
    if i == 0 {
        0.0
    } else {
        let k = i as f64 * PI;
        -k * k * (k * xi).sin()
    }
}

/// Newton tolerance on a Legendre root [-]: roots are in `[-1, 1]`, so this is close to machine precision.
const LEGENDRE_ROOT_TOL: f64 = 1e-15;
/// Newton iteration cap (converges in 3 to 5 iterations from the asymptotic guess).
const LEGENDRE_MAX_ITER: usize = 100;

/// Gauss–Legendre nodes and weights on `[-1, 1]` with `n` points (exact for polynomials of degree
/// `2n − 1`). Roots by Newton iteration on `P_n` from the asymptotic guess `cos(π (i − ¼) / (n + ½))`.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..LEGENDRE_MAX_ITER {
            // Three-term recurrence for P_n(z) and P_{n-1}(z).
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pnm1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pnm1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < LEGENDRE_ROOT_TOL {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Points per panel of the composite rule on `[0, 1]`.
const POINTS_PER_PANEL: usize = 12;

/// Composite Gauss–Legendre rule on `[0, 1]`: nodes and weights.
///
/// `panels` panels of `POINTS_PER_PANEL` (12) points each. The integrands of the Galerkin matrices are
/// products of polynomials of degree ≤ 2 with `sin`/`cos` of frequency up to `2 (N−1) π`; with
/// `panels ≥ N` every panel holds at most one period of the fastest factor, on which a 12-point rule is
/// accurate to about machine precision (its error term scales as `(π / panels)^24 / 24!`).
pub fn composite_rule(panels: usize) -> (Vec<f64>, Vec<f64>) {
    let (x, w) = gauss_legendre(POINTS_PER_PANEL);
    let h = 1.0 / panels as f64;
    let mut nodes = Vec::with_capacity(panels * POINTS_PER_PANEL);
    let mut weights = Vec::with_capacity(panels * POINTS_PER_PANEL);
    for p in 0..panels {
        let a = p as f64 * h;
        for (xi, wi) in x.iter().zip(&w) {
            nodes.push(a + 0.5 * h * (xi + 1.0));
            weights.push(0.5 * h * wi);
        }
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quadrature of smooth integrands is exact to rounding.
    const QUAD_TOL: f64 = 1e-13;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        // n points are exact up to degree 2n-1: ∫_{-1}^{1} x^k = 2/(k+1) for even k, 0 for odd k.
        let (x, w) = gauss_legendre(12);
        for k in 0..24 {
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
            let exact = if k % 2 == 0 {
                2.0 / (k as f64 + 1.0)
            } else {
                0.0
            };
            assert!((q - exact).abs() < QUAD_TOL, "k={k}: {q} vs {exact}");
        }
    }

    #[test]
    fn composite_rule_integrates_fast_sines() {
        // ∫_0^1 ξ sin(kπξ) dξ = (−1)^{k+1}/(kπ) (integration by parts).
        let (x, w) = composite_rule(32);
        for k in 1..64 {
            let kp = k as f64 * PI;
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x * (kp * x).sin()).sum();
            let exact = if k % 2 == 1 { 1.0 } else { -1.0 } / kp;
            assert!((q - exact).abs() < QUAD_TOL, "k={k}: {q} vs {exact}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        // Central differences with step 1e-5 have truncation error ~ h² |φ'''| ≈ 1e-10 (kπ)³.
        let h = 1e-5;
        for i in 0..8 {
            for &xi in &[0.1, 0.37, 0.8] {
                let fd1 = (phi(i, xi + h) - phi(i, xi - h)) / (2.0 * h);
                let fd2 = (dphi(i, xi + h) - dphi(i, xi - h)) / (2.0 * h);
                assert!((fd1 - dphi(i, xi)).abs() < 1e-6, "i={i}");
                assert!((fd2 - ddphi(i, xi)).abs() < 1e-5, "i={i}");
            }
        }
        // Sheave condition φ_i(0) = 0 and e = φ(1) = (1, 0, …, 0).
        for i in 0..8 {
            assert!(phi(i, 0.0).abs() < 1e-15);
            let e = if i == 0 { 1.0 } else { 0.0 };
            assert!((phi(i, 1.0) - e).abs() < 1e-14);
        }
    }
}
