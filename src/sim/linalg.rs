//! Dense linear algebra for the simulator: Gaussian elimination with partial pivoting, for square
//! systems of any size (`N` for one span, `2N + 1` for two spans and the sheave).
//!
//! Storage is row-major. Nothing here knows what the matrices mean.
//!
//! A family of matrices with a fixed sparsity pattern (two blocks that meet in one shared row and
//! column, say) is eliminated inside its [`Envelope`]: the rows and columns that elimination without
//! row exchanges can make non-zero, found once from the pattern by symbolic fill. Entries outside it
//! are exact zeros in every step, so skipping them changes no bit of the factors; the factorisation
//! returns to the dense loops from the first row exchange on.

// Index loops mirror the elimination formulas.
#![allow(clippy::needless_range_loop)]

/// Pivot magnitude below which a matrix is treated as singular, relative to its largest entry [-]
/// (a few hundred ulps of headroom over the rounding of an elimination of the sizes used here).
pub const SINGULAR_PIVOT_REL: f64 = 1e-14;

/// Threshold of the partial pivoting of the LU factorisation [-]: the diagonal entry stays the pivot while
/// its magnitude is at least this fraction of the column's largest below it. Threshold pivoting
/// (Duff, Erisman & Reid, *Direct Methods for Sparse Matrices*, 1986, §7.8; 0.1 is the default of
/// MA48 and UMFPACK) bounds each elimination step's element growth by `1 + 1/0.1 = 11` and keeps a
/// sparsity pattern intact: the sheave row of the two-span matrices outweighs the modal diagonals
/// (its mass carries both spans), and plain partial pivoting exchanged rows in about 80 % of the
/// coupled seed trip's steps.
pub const PIVOT_THRESHOLD: f64 = 0.1;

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

/// Where the LU factors of a sparsity pattern, eliminated in order without row exchanges, can be
/// non-zero (the symbolic fill of the pattern), as one range per column of `L` and per row of `U`.
///
/// Ranges, not index lists: for the block patterns of the simulator (one dense block; two blocks
/// sharing one row and column) the envelope is exact, and the loops stay contiguous.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Envelope {
    /// Per column `c`: one past the last row `r > c` with `L(r, c)` structurally non-zero (`≥ c + 1`).
    lower_end: Vec<usize>,
    /// Per row `c`: one past the last column `k > c` with `U(c, k)` structurally non-zero (`≥ c + 1`).
    upper_end: Vec<usize>,
    /// Per column `c`: the first row `r ≤ c` with `U(r, c)` structurally non-zero (`≤ c`).
    upper_start: Vec<usize>,
    /// Every range is the dense one.
    dense: bool,
    /// `Some(b)` when the envelope is that of two dense diagonal blocks, rows and columns `0 .. b`
    /// and `b − 1 .. n`, sharing index `b − 1` ([`Envelope::split`]).
    split: Option<usize>,
}

impl Envelope {
    /// The envelope of a dense `n × n` matrix.
    pub fn dense(n: usize) -> Envelope {
        Envelope {
            lower_end: vec![n; n],
            upper_end: vec![n; n],
            upper_start: vec![0; n],
            dense: true,
            split: None,
        }
    }

    /// The envelope of the `n × n` pattern `nz(row, column)` (the diagonal always counts as
    /// non-zero): symbolic Gaussian elimination in order, `O(n³)` booleans, for set-up.
    pub fn from_pattern(n: usize, nz: impl Fn(usize, usize) -> bool) -> Envelope {
        let mut f: Vec<bool> = (0..n * n)
            .map(|k| k / n == k % n || nz(k / n, k % n))
            .collect();
        for c in 0..n {
            for r in c + 1..n {
                if f[r * n + c] {
                    for k in c + 1..n {
                        if f[c * n + k] {
                            f[r * n + k] = true;
                        }
                    }
                }
            }
        }
        let lower_end: Vec<usize> = (0..n)
            .map(|c| {
                (c + 1..n)
                    .rev()
                    .find(|&r| f[r * n + c])
                    .map_or(c + 1, |r| r + 1)
            })
            .collect();
        let upper_end: Vec<usize> = (0..n)
            .map(|c| {
                (c + 1..n)
                    .rev()
                    .find(|&k| f[c * n + k])
                    .map_or(c + 1, |k| k + 1)
            })
            .collect();
        let upper_start: Vec<usize> = (0..n)
            .map(|c| (0..=c).find(|&r| f[r * n + c]).unwrap_or(c))
            .collect();
        let dense = (0..n)
            .all(|c| upper_start[c] == 0 && (c + 1 == n || lower_end[c] == n && upper_end[c] == n));
        let mut env = Envelope {
            lower_end,
            upper_end,
            upper_start,
            dense,
            split: None,
        };
        env.split = env.find_split();
        env
    }

    /// The block size `b` if the ranges are exactly those of two dense diagonal blocks `0 .. b` and
    /// `b − 1 .. n` sharing index `b − 1` (`2 ≤ b < n`; such a pattern has no fill outside the
    /// blocks), else `None`.
    fn find_split(&self) -> Option<usize> {
        let n = self.dim();
        if self.dense || n < 3 {
            return None;
        }
        let b = self.lower_end[0];
        if !(2..n).contains(&b) {
            return None;
        }
        let fits = (0..n).all(|c| {
            let (end, start) = if c + 1 < b {
                (b, 0)
            } else if c + 1 == b {
                (n, 0)
            } else {
                (n, b - 1)
            };
            self.lower_end[c] == end.max(c + 1)
                && self.upper_end[c] == end.max(c + 1)
                && self.upper_start[c] == start.min(c)
        });
        fits.then_some(b)
    }

    /// `Some(b)` when the envelope is that of two dense diagonal blocks, rows and columns `0 .. b`
    /// and `b − 1 .. n`, that share index `b − 1` (and nothing else): the triangular solves are then
    /// the dense solves of the two blocks, one after the other (the split solve of the time step).
    pub fn split(&self) -> Option<usize> {
        self.split
    }

    /// Size `n`.
    pub fn dim(&self) -> usize {
        self.lower_end.len()
    }

    /// Every range is the dense one (elimination inside the envelope is the dense elimination).
    pub fn is_dense(&self) -> bool {
        self.dense
    }

    /// One past the last row of column `c` of `L` that can be non-zero.
    #[inline(always)]
    pub fn lower_end(&self, c: usize) -> usize {
        self.lower_end[c]
    }

    /// One past the last column of row `c` of `U` that can be non-zero.
    #[inline(always)]
    pub fn upper_end(&self, c: usize) -> usize {
        self.upper_end[c]
    }

    /// The first row of column `c` of `U` that can be non-zero.
    #[inline(always)]
    pub fn upper_start(&self, c: usize) -> usize {
        self.upper_start[c]
    }

    /// Multiply-adds of eliminating column `c` inside the envelope [-].
    pub fn column_work(&self, c: usize) -> usize {
        (self.lower_end[c] - c - 1) * (self.upper_end[c] - c)
    }
}

/// Row-strided storage of the entries of an [`Envelope`]: entry `(r, c)` at `r · stride + c`, row `r`
/// holding the columns `first(r) .. end(r)` (from its first multiplier of `L` to the end of its row
/// of `U`). The stride is the smallest that keeps consecutive rows apart, `end(r) − first(r + 1)`
/// at most: `n` for a dense envelope (row-major), and for two blocks sharing an index only the
/// block width (two spans of 8 modes and the sheave: stride 9, 161 entries instead of 289), so the
/// factors of a batch of steps take little cache. Only entries inside the rows exist; the
/// elimination and the solves inside the envelope read no other.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Row stride [-].
    stride: usize,
    /// Entries stored (one past the last row's last entry) [-].
    len: usize,
    /// Per row: its first stored column.
    first: Vec<usize>,
    /// Per row: one past its last stored column.
    end: Vec<usize>,
}

impl Layout {
    /// The storage of the envelope `env`.
    pub fn of(env: &Envelope) -> Layout {
        let n = env.dim();
        let first: Vec<usize> = (0..n)
            .map(|r| (0..r).find(|&c| env.lower_end(c) > r).unwrap_or(r))
            .collect();
        let end: Vec<usize> = (0..n).map(|r| env.upper_end(r).max(r + 1)).collect();
        let stride = (1..n)
            .map(|r| end[r - 1].saturating_sub(first[r]))
            .max()
            .unwrap_or(1)
            .clamp(1, n.max(1));
        let len = if n == 0 {
            0
        } else {
            stride * (n - 1) + end[n - 1]
        };
        Layout {
            stride,
            len,
            first,
            end,
        }
    }

    /// Row stride [-].
    #[inline(always)]
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Entries stored [-].
    pub fn len(&self) -> usize {
        self.len
    }

    /// No entries (`n = 0`).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The stored columns of row `r`.
    pub fn row(&self, r: usize) -> std::ops::Range<usize> {
        self.first[r]..self.end[r]
    }

    /// Where entry `(r, c)` is stored, if it is.
    pub fn index(&self, r: usize, c: usize) -> Option<usize> {
        self.row(r).contains(&c).then(|| r * self.stride + c)
    }
}

/// The bounds of elimination column `c`: `(one past the last row of L, one past the last column of
/// U)`, the envelope's when `ENV` (a compile-time choice, so the dense instance has constant bounds).
#[inline(always)]
pub(crate) fn column_bounds<const ENV: bool>(env: &Envelope, n: usize, c: usize) -> (usize, usize) {
    if ENV {
        (env.lower_end(c), env.upper_end(c))
    } else {
        (n, n)
    }
}

/// The matrix was singular (a vanishing or NaN pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular;

/// Factorise the leading `n × n` block of `lu` in place (`CAP ≥ n`): Gaussian elimination with
/// threshold partial pivoting ([`PIVOT_THRESHOLD`]), `P J = L U`, the multipliers of the unit lower triangle `L` below the diagonal
/// and `U` on and above it; `invd = 1 / diag(U)`, `perm` the row order of `P J` (row `j` is row
/// `perm[j]` of `J`). Returns whether rows were exchanged; `Err` for a vanishing or NaN pivot
/// (relative to the largest entry, [`SINGULAR_PIVOT_REL`]).
///
/// Row updates start at the vector-aligned column `col & !3` instead of `col + 1`: entries left of the
/// pivot column are never read again, and whole 4-wide chunks vectorise cleanly; the multipliers are
/// kept apart in `lower` (rows exchanged along) and merged at the end.
///
/// `env` is the envelope of `lu`'s pattern ([`Envelope`], `None`: dense): the elimination stays inside
/// it until the first row exchange and is dense from there on; the factors are those of the dense
/// elimination, bit for bit.
#[inline(always)]
pub(crate) fn lu_factor<F: MulAdd, const CAP: usize>(
    n: usize,
    lu: &mut [[f64; CAP]; CAP],
    invd: &mut [f64; CAP],
    perm: &mut [usize; CAP],
    env: Option<&Envelope>,
) -> Result<bool, Singular> {
    match env {
        Some(e) if !e.is_dense() => lu_factor_in::<F, CAP, true>(n, lu, invd, perm, e),
        _ => lu_factor_in::<F, CAP, false>(n, lu, invd, perm, &Envelope::dense(0)),
    }
}

/// [`lu_factor`] inside the envelope (`ENV`) or dense.
#[inline(always)]
fn lu_factor_in<F: MulAdd, const CAP: usize, const ENV: bool>(
    n: usize,
    lu: &mut [[f64; CAP]; CAP],
    invd: &mut [f64; CAP],
    perm: &mut [usize; CAP],
    env: &Envelope,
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
        let diag = lu[col][col].abs();
        if diag > tiny && PIVOT_THRESHOLD * best <= diag {
            piv = col;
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
        // Inside the envelope until the first exchange (which breaks the pattern), dense after.
        let (r_end, k_end) = if pivoted {
            (n, n)
        } else {
            column_bounds::<ENV>(env, n, col)
        };
        for r in col + 1..r_end {
            let factor = lu[r][col] * inv;
            for k in c0..k_end {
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
///
/// `env`: the envelope the factors were computed in ([`lu_factor`]), used when no rows were
/// exchanged (`perm` is `None`); `None` or an exchange: dense loops. Skipped entries are exact zeros,
/// so the result is that of the dense loops, bit for bit.
#[inline(always)]
pub(crate) fn lu_solve_factored<F: MulAdd, const CAP: usize>(
    n: usize,
    lu: impl Fn(usize, usize) -> f64,
    invd: impl Fn(usize) -> f64,
    perm: Option<&[usize]>,
    env: Option<&Envelope>,
    rhs: &mut [f64; CAP],
) {
    match (perm, env) {
        (None, Some(e)) if !e.is_dense() => match (n, e.split()) {
            // The two-block sizes of the compile-time kernels: two spans of 8 modes and the sheave.
            (17, Some(9)) if CAP == 17 => lu_solve_split::<F, CAP, 9, 9>(lu, invd, rhs),
            _ => lu_solve_in::<F, CAP, true>(n, lu, invd, None, e, rhs),
        },
        _ => lu_solve_in::<F, CAP, false>(n, lu, invd, perm, &Envelope::dense(0), rhs),
    }
}

/// Forward substitution with the unit lower triangle of an `M × M` dense block, `l(r, k)` its
/// multipliers: compile-time bounds, so the loops unroll and `x` stays in registers.
#[inline(always)]
fn forward_block<F: MulAdd, const M: usize>(x: &mut [f64; M], l: impl Fn(usize, usize) -> f64) {
    for col in 0..M {
        let rc = x[col];
        for r in col + 1..M {
            x[r] = F::mul_add(-l(r, col), rc, x[r]);
        }
    }
}

/// Backward substitution with the unit upper triangle `U'` of an `M × M` dense block, `u(r, k)` its
/// entries above the diagonal (as [`forward_block`]).
#[inline(always)]
fn backward_block<F: MulAdd, const M: usize>(x: &mut [f64; M], u: impl Fn(usize, usize) -> f64) {
    for col in (1..M).rev() {
        let xc = x[col];
        for r in 0..col {
            x[r] = F::mul_add(-u(r, col), xc, x[r]);
        }
    }
}

/// [`lu_solve_in`] inside a split envelope ([`Envelope::split`]: blocks `0 .. B` and `B − 1 .. N`,
/// `B2 = N − B + 1`), no row exchanges: forward through the first block, then through the second
/// (its first column is the shared one), the pivots, backward through the second block, then the
/// first. Every entry of the right-hand side receives the updates of the envelope loops in the same
/// order (forward: by increasing column, backward: by decreasing column), so the result is theirs
/// bit for bit; with compile-time block sizes the right-hand side stays in registers.
// The closures around `lu` are deliberate: passing `&lu` instead measured 28 % more instructions in
// the coupled step (callgrind), the solves no longer unrolled into registers.
#[allow(clippy::redundant_closure)]
#[inline(always)]
fn lu_solve_split<F: MulAdd, const N: usize, const B: usize, const B2: usize>(
    lu: impl Fn(usize, usize) -> f64,
    invd: impl Fn(usize) -> f64,
    rhs: &mut [f64; N],
) {
    debug_assert!(B >= 2 && B + B2 == N + 1);
    let o = B - 1;
    let mut a: [f64; B] = rhs[..B].try_into().expect("B ≤ N");
    forward_block::<F, B>(&mut a, |r, k| lu(r, k));
    rhs[..B].copy_from_slice(&a);
    let mut b: [f64; B2] = rhs[o..].try_into().expect("B2 = N − B + 1");
    forward_block::<F, B2>(&mut b, |r, k| lu(o + r, o + k));
    rhs[o..].copy_from_slice(&b);
    for (k, x) in rhs.iter_mut().enumerate() {
        *x *= invd(k);
    }
    let mut b: [f64; B2] = rhs[o..].try_into().expect("B2 = N − B + 1");
    backward_block::<F, B2>(&mut b, |r, k| lu(o + r, o + k));
    rhs[o..].copy_from_slice(&b);
    let mut a: [f64; B] = rhs[..B].try_into().expect("B ≤ N");
    backward_block::<F, B>(&mut a, |r, k| lu(r, k));
    rhs[..B].copy_from_slice(&a);
}

/// [`lu_solve_factored`] inside the envelope (`ENV`) or dense.
#[inline(always)]
fn lu_solve_in<F: MulAdd, const CAP: usize, const ENV: bool>(
    n: usize,
    lu: impl Fn(usize, usize) -> f64,
    invd: impl Fn(usize) -> f64,
    perm: Option<&[usize]>,
    env: &Envelope,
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
        let r_end = column_bounds::<ENV>(env, n, col).0;
        for r in col + 1..r_end {
            rhs[r] = F::mul_add(-lu(r, col), rc, rhs[r]);
        }
    }
    for (k, x) in rhs[..n].iter_mut().enumerate() {
        *x *= invd(k);
    }
    for col in (1..n).rev() {
        let x = rhs[col];
        let r0 = if ENV { env.upper_start(col) } else { 0 };
        for r in r0..col {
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
            let pivoted = lu_factor::<Plain, 17>(n, &mut m1, &mut invd, &mut perm, None).unwrap();
            assert!(pivoted, "a zero leading entry needs a row exchange");
            let lu = |r: usize, k: usize| {
                if k > r {
                    m1[r][k] * invd[r]
                } else {
                    m1[r][k]
                }
            };
            lu_solve_factored::<Plain, 17>(n, lu, |k| invd[k], Some(&perm), None, &mut r1);
            for i in 0..n {
                assert!((r1[i] - x[i]).abs() < 1e-12 * x[i].abs(), "n={n} i={i}");
            }
        }
        let (mut invd, mut perm) = ([0.0; 2], [0; 2]);
        let mut sing = [[1.0, 2.0], [2.0, 4.0]];
        assert!(lu_factor::<Plain, 2>(2, &mut sing, &mut invd, &mut perm, None).is_err());
        let mut nan = [[f64::NAN, 1.0], [1.0, 1.0]];
        assert!(lu_factor::<Plain, 2>(2, &mut nan, &mut invd, &mut perm, None).is_err());
    }

    #[test]
    fn envelope_of_two_blocks_sharing_a_row_and_column() {
        // Blocks A = rows/columns 0..=3 and B = 3..=6 share index 3 (the sheave row and column of
        // the two-span model). Elimination in order fills nothing outside the blocks (hand
        // elimination: column c < 3 touches rows/columns c..=3 only; column 3 touches B), so
        // L's columns end at 4 for c < 3 and at 7 after, U's columns of B start at row 3.
        let n = 7;
        let inside = |r: usize, c: usize| (r <= 3 && c <= 3) || (r >= 3 && c >= 3);
        let e = Envelope::from_pattern(n, inside);
        assert!(!e.is_dense());
        for c in 0..n {
            let end = if c < 3 { 4 } else { 7 };
            assert_eq!((e.lower_end(c), e.upper_end(c)), (end, end), "column {c}");
            assert_eq!(e.upper_start(c), if c <= 3 { 0 } else { 3 }, "column {c}");
        }
        // Work: Σ (end − c − 1)(end − c) = 3·4 + 2·3 + 1·2 (A) + 3·4 + 2·3 + 1·2 + 0 (B) = 40,
        // against Σ m(m + 1), m < 7, = 112 dense.
        assert_eq!((0..n).map(|c| e.column_work(c)).sum::<usize>(), 40);
        let d = Envelope::dense(n);
        assert_eq!((0..n).map(|c| d.column_work(c)).sum::<usize>(), 112);
        assert!(Envelope::from_pattern(n, |_, _| true).is_dense());
        // Two blocks sharing index 3: split at b = 4; the dense envelope and the tridiagonal one
        // (below) are no split, nor are two blocks that share two indices.
        assert_eq!(e.split(), Some(4));
        assert_eq!(d.split(), None);
        assert_eq!(Envelope::from_pattern(n, |_, _| true).split(), None);
        let two = |r: usize, c: usize| (r <= 3 && c <= 3) || (r >= 2 && c >= 2);
        assert_eq!(Envelope::from_pattern(n, two).split(), None);
        // A tridiagonal pattern has no fill: bandwidth one.
        let t = Envelope::from_pattern(5, |r, c| r.abs_diff(c) <= 1);
        assert!((0..4).all(|c| t.lower_end(c) == c + 2 && t.upper_end(c) == c + 2));
        assert_eq!(t.split(), None);

        // The factors inside the envelope are the dense factors bit for bit, with and without a row
        // exchange (a zero leading entry forces one at column 0; from then on it runs dense).
        for lead in [9.0, 0.0] {
            let mut m = [[0.0f64; 7]; 7];
            for r in 0..n {
                for c in 0..n {
                    if inside(r, c) {
                        m[r][c] =
                            ((r * 5 + c * 3) % 7) as f64 - 3.0 + if r == c { 9.0 } else { 0.0 };
                    }
                }
            }
            m[0][0] = lead;
            let (mut a, mut b) = (m, m);
            let (mut ia, mut pa, mut ib, mut pb) = ([0.0; 7], [0; 7], [0.0; 7], [0; 7]);
            let xa = lu_factor::<Plain, 7>(n, &mut a, &mut ia, &mut pa, Some(&e)).unwrap();
            let xb = lu_factor::<Plain, 7>(n, &mut b, &mut ib, &mut pb, None).unwrap();
            assert_eq!(xa, lead == 0.0);
            assert_eq!((xa, pa), (xb, pb));
            let bits =
                |m: &[[f64; 7]; 7]| m.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b));
            assert_eq!(ia.map(f64::to_bits), ib.map(f64::to_bits));
            let mut ra = [1.0, -2.0, 0.5, 3.0, -1.0, 2.0, 0.25];
            let mut rb = ra;
            let lu = |m: [[f64; 7]; 7], inv: [f64; 7]| {
                move |r: usize, k: usize| if k > r { m[r][k] * inv[r] } else { m[r][k] }
            };
            let perm = xa.then_some(&pa[..]);
            lu_solve_factored::<Plain, 7>(n, lu(a, ia), |k| ia[k], perm, Some(&e), &mut ra);
            lu_solve_factored::<Plain, 7>(n, lu(b, ib), |k| ib[k], perm, None, &mut rb);
            assert_eq!(ra.map(f64::to_bits), rb.map(f64::to_bits));
        }
    }

    #[test]
    fn layout_keeps_every_envelope_entry_apart_in_little_storage() {
        // Counting by hand: two spans of 8 modes and the sheave are blocks 0..=8 and 8..=16; rows
        // 0..8 hold columns 0..=8 (9 entries), row 8 all 17, rows 9..=16 columns 8..=16 (9): 161
        // entries at stride 9 (rows 0..8 and 9..=16 end where the next begins; row 8 spans
        // 72..=88). A dense envelope is row-major: stride n, n² entries.
        let n = 17;
        let inside = |r: usize, c: usize| (r <= 8 && c <= 8) || (r >= 8 && c >= 8);
        let e = Envelope::from_pattern(n, inside);
        let l = Layout::of(&e);
        assert_eq!((l.stride(), l.len()), (9, 161));
        let d = Layout::of(&Envelope::dense(8));
        assert_eq!((d.stride(), d.len()), (8, 64));
        assert!((0..8).all(|r| (0..8).all(|c| d.index(r, c) == Some(r * 8 + c))));
        // Every entry the elimination or the solves can touch (the envelope: inside a block, the
        // blocks being closed under fill) has its own index below `len`; outside: none. The same on
        // a tridiagonal pattern (stride 2: rows of three entries overlap no neighbour).
        let tri = |r: usize, c: usize| r.abs_diff(c) <= 1;
        for (m, nz) in [(n, &inside as &dyn Fn(usize, usize) -> bool), (6, &tri)] {
            let l = Layout::of(&Envelope::from_pattern(m, nz));
            let mut seen = std::collections::BTreeSet::new();
            for r in 0..m {
                for c in 0..m {
                    match l.index(r, c) {
                        Some(i) => {
                            assert!(nz(r, c) || r == c, "({r}, {c}) stored outside the pattern");
                            assert!(i < l.len() && seen.insert(i), "({r}, {c}) at {i}");
                        }
                        None => assert!(!nz(r, c), "({r}, {c}) of the pattern not stored"),
                    }
                }
            }
        }
        assert_eq!(Layout::of(&Envelope::from_pattern(6, tri)).stride(), 2);
    }

    #[test]
    fn split_solve_is_bitwise_the_envelope_solve() {
        // `lu_solve_split` claims the envelope loops' operations in their order for each entry of
        // the right-hand side: factor a two-block matrix (blocks 0..9 and 8..17, the pattern of two
        // 8-mode spans sharing the sheave) and solve with both, and with the dense loops (skipped
        // entries are exact zeros), for a unit lower / U' pair from `lu_factor`; the bits must agree,
        // and the solution must reproduce the manufactured x to 1e-12 (condition number O(10)).
        const N: usize = 17;
        let inside = |r: usize, c: usize| (r < 9 && c < 9) || (r >= 8 && c >= 8);
        let e = Envelope::from_pattern(N, inside);
        assert_eq!(e.split(), Some(9));
        let mut m = [[0.0f64; N]; N];
        for r in 0..N {
            for c in 0..N {
                if inside(r, c) {
                    m[r][c] = ((r * 5 + c * 3) % 7) as f64 - 3.0 + if r == c { 12.0 } else { 0.0 };
                }
            }
        }
        let x: Vec<f64> = (0..N).map(|i| 1.0 - 0.3 * i as f64).collect();
        let mut b = [0.0; N];
        for r in 0..N {
            b[r] = (0..N).map(|c| m[r][c] * x[c]).sum();
        }
        let (mut invd, mut perm) = ([0.0; N], [0; N]);
        let pivoted = lu_factor::<Plain, N>(N, &mut m, &mut invd, &mut perm, Some(&e)).unwrap();
        assert!(!pivoted, "a dominant diagonal keeps its pivots");
        let lu = |r: usize, k: usize| if k > r { m[r][k] * invd[r] } else { m[r][k] };
        let (mut s1, mut s2, mut s3) = (b, b, b);
        lu_solve_split::<Plain, N, 9, 9>(lu, |k| invd[k], &mut s1);
        lu_solve_in::<Plain, N, true>(N, lu, |k| invd[k], None, &e, &mut s2);
        lu_solve_in::<Plain, N, false>(N, lu, |k| invd[k], None, &e, &mut s3);
        assert_eq!(s1.map(f64::to_bits), s2.map(f64::to_bits));
        assert_eq!(s1.map(f64::to_bits), s3.map(f64::to_bits));
        // The dispatch takes the split path for this size.
        let mut s4 = b;
        lu_solve_factored::<Plain, N>(N, lu, |k| invd[k], None, Some(&e), &mut s4);
        assert_eq!(s1.map(f64::to_bits), s4.map(f64::to_bits));
        for i in 0..N {
            assert!((s1[i] - x[i]).abs() < 1e-12 * x.iter().fold(0.0f64, |a, v| a.max(v.abs())));
        }
    }
}
