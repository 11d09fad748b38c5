//! Dense linear algebra for the simulator: Gaussian elimination with partial pivoting, for square
//! systems of any size (`N` for one span, `2N + 1` for two spans and the sheave).
//!
//! Storage is row-major. Nothing here knows what the matrices mean.

// Index loops mirror the elimination formulas.
#![allow(clippy::needless_range_loop)]

/// Pivot magnitude below which a matrix is treated as singular, relative to its largest entry [-]
/// (a few hundred ulps of headroom over the rounding of an elimination of the sizes used here).
pub const SINGULAR_PIVOT_REL: f64 = 1e-14;

/// Multiply-add `a b + c` as a kernel variant computes it: rounded twice ([`Plain`]) or once (the
/// fused variants of the integrator; `f64::mul_add` is correctly rounded on every CPU, one
/// instruction where FMA is enabled).
pub(crate) trait MulAdd {
    /// `a b + c`.
    fn mul_add(a: f64, b: f64, c: f64) -> f64;
}

/// `a b + c` with two roundings (portable).
pub(crate) struct Plain;

impl MulAdd for Plain {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// Solve the dense system `mat x = rhs` in place by Gaussian elimination with partial pivoting.
/// `mat` (row-major `n × n`) is destroyed; `rhs` becomes the solution. Returns `false` if a pivot
/// vanishes (singular or non-finite matrix, [`SINGULAR_PIVOT_REL`]). No allocation. For set-up and
/// diagnostics; the time step uses `lu_factor` / `lu_solve_factored`.
pub fn solve_in_place(n: usize, mat: &mut [f64], rhs: &mut [f64]) -> bool {
    let mat = &mut mat[..n * n];
    let rhs = &mut rhs[..n];
    let scale = mat.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let tiny = scale * SINGULAR_PIVOT_REL;
    for col in 0..n {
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

/// The matrix was singular (a vanishing or NaN pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular;

/// Factorise the leading `n × n` block of `lu` in place (`CAP ≥ n`): Gaussian elimination with
/// partial pivoting, `P J = L U`, the multipliers of the unit lower triangle `L` below the diagonal
/// and `U` on and above it; `invd = 1 / diag(U)`, `perm` the row order of `P J` (row `j` is row
/// `perm[j]` of `J`). Returns whether rows were exchanged; `Err` for a vanishing or NaN pivot
/// (relative to the largest entry, [`SINGULAR_PIVOT_REL`]).
///
/// Row updates start at the vector-aligned column `col & !3` instead of `col + 1`: entries left of the
/// pivot column are never read again, and whole 4-wide chunks vectorise cleanly; the multipliers are
/// kept apart in `lower` (rows exchanged along) and merged at the end.
#[inline(always)]
pub(crate) fn lu_factor<F: MulAdd, const CAP: usize>(
    n: usize,
    lu: &mut [[f64; CAP]; CAP],
    invd: &mut [f64; CAP],
    perm: &mut [usize; CAP],
) -> Result<bool, Singular> {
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
            return Err(Singular);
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
pub(crate) fn lu_solve_factored<F: MulAdd, const CAP: usize>(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solver_matches_known_solution() {
        // A non-symmetric 4×4 system that needs pivoting (zero leading entry); x = (1, −2, 3, 0.5)
        // recovered to 1e-13 (condition number O(10)).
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

    #[test]
    fn lu_factors_solve_manufactured_systems_and_pivot() {
        // Manufactured solution b = M x for a known x, on non-symmetric 5×5, 8×8 and 17×17 matrices
        // with a zero leading entry (forces a row exchange); x recovered to 1e-12 relative
        // (condition numbers O(10); observed ~1e-15).
        for &n in &[5usize, 8, 17] {
            let m0: Vec<f64> = (0..n * n)
                .map(|k| {
                    let (r, c) = (k / n, k % n);
                    if r == 0 && c == 0 {
                        0.0
                    } else {
                        ((r * 7 + c * 3) % 11) as f64 - 5.0
                            + if r == c { 3.0 * n as f64 } else { 0.0 }
                    }
                })
                .collect();
            let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.5).collect();
            let b: Vec<f64> = (0..n)
                .map(|r| (0..n).map(|c| m0[r * n + c] * x[c]).sum())
                .collect();
            let mut m1 = [[0.0; 17]; 17];
            for r in 0..n {
                m1[r][..n].copy_from_slice(&m0[r * n..r * n + n]);
            }
            let (mut invd, mut perm, mut r1) = ([0.0; 17], [0; 17], [0.0; 17]);
            r1[..n].copy_from_slice(&b);
            let pivoted = lu_factor::<Plain, 17>(n, &mut m1, &mut invd, &mut perm).unwrap();
            assert!(pivoted, "a zero leading entry needs a row exchange");
            let lu = |r: usize, k: usize| {
                if k > r {
                    m1[r][k] * invd[r]
                } else {
                    m1[r][k]
                }
            };
            lu_solve_factored::<Plain, 17>(n, lu, |k| invd[k], Some(&perm), &mut r1);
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
}
