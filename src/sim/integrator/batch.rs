//! The batched LU's data: groups of up to [`LANES`] factorised effective matrices (one lane per
//! step), the assembly program of the lane kernel, and the kernel variants (portable, AVX2 + FMA,
//! AVX-512) with their per-phase factorisation.

use super::factor::factor_step;
use super::family::{Coefficients, Family};
use super::Ctx;
use crate::sim::linalg::{Envelope, Layout, MulAdd, Plain};

/// A kernel variant: its multiply-add and how it factorises a group (by default one step per
/// phase with the scalar LU). `Token` proves the CPU features the variant needs.
pub(super) trait Variant: MulAdd + Sized {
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

/// A fused-multiply-add kernel variant (one rounding in `a b + c`); its [`Variant`] impl, whose
/// factorisations run in the lane kernel, is in `lanes.rs` (the lane kernel reads this file's data,
/// this file does not call the kernel).
macro_rules! fused_variant {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[cfg(target_arch = "x86_64")]
        pub(super) struct $name;

        #[cfg(target_arch = "x86_64")]
        impl MulAdd for $name {
            #[inline(always)]
            fn mul_add(a: f64, b: f64, c: f64) -> f64 {
                a.mul_add(b, c)
            }
        }

    };
}

fused_variant!(
    /// Fused `a b + c`, factorisations vectorised with AVX2 (two registers per eight lanes).
    FusedAvx2
);
fused_variant!(
    /// Fused `a b + c`, factorisations vectorised with AVX-512.
    FusedAvx512
);

/// Steps per group: factorised together, one per vector lane (eight f64: one AVX-512 register or
/// two AVX2 registers), while the previous group is applied.
pub(super) const LANES: usize = 8;

/// Phases of factorising one group, one after each step of the previous group is applied (so the
/// processor can overlap the independent factorisation with the state-dependent chain): assembly,
/// then the elimination in column ranges of about equal work, the last one with the final checks.
pub(super) const PHASES: usize = LANES;

/// Eight f64 (one per step of a group), aligned for vector loads.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
pub(super) struct Lane8(pub(super) [f64; LANES]);

/// The factorised effective matrices and right-hand-side coefficients of one group of up to
/// [`LANES`] steps (state-independent, see [`Solver::advance`]), lane `s` for step `s`.
#[derive(Debug, Clone)]
pub(super) struct Group {
    /// The entries of the envelope in its [`Layout`] (entry `(r, c)` at `r · stride + c`): `J = L U`
    /// with the multipliers of the unit lower triangle `L` below the diagonal, `U` on it and, once
    /// the group is complete, `U' = D⁻¹ U` (rows divided by their pivots) above it — what
    /// `lu_solve_factored` takes. A step whose rows were exchanged has dense factors: they are in
    /// `dense` instead.
    pub(super) lu: Vec<Lane8>,
    /// Storage of `lu`.
    pub(super) layout: Layout,
    /// Per step (`n × n` row-major each, as `lu`), the factors of a step whose rows were exchanged
    /// (`pivoted`); written only then.
    pub(super) dense: Vec<f64>,
    /// `1 / U_kk` (`n`).
    pub(super) invd: Vec<Lane8>,
    /// `|U_kk|` (`n`), kept between the phases of the vectorised kernel.
    pub(super) pivot: Vec<Lane8>,
    /// Singular-pivot threshold per step (vectorised kernel).
    pub(super) tiny: Lane8,
    /// Steps whose pivots have all passed the no-exchange test so far (bit `s`).
    pub(super) ok: u8,
    /// Per step (`n` each): row order of `P J` (row `j` is row `perm[j]` of `J`), when exchanged.
    pub(super) perm: Vec<usize>,
    /// Per step: rows were exchanged.
    pub(super) pivoted: [bool; LANES],
    /// Per term: the weight `μ + gp γ + bp κ` of each lane (vectorised kernel).
    pub(super) jw: Vec<Lane8>,
    /// Column boundaries of the elimination phases `1 ..`: phase `p` eliminates columns
    /// `bounds[p − 1] .. bounds[p]`, the last phase up to `n`.
    pub(super) bounds: [usize; PHASES],
    /// The first step (index in the group) whose effective matrix could not be factorised.
    pub(super) failed: Option<usize>,
    /// Where the factors can be non-zero (the family's pattern, symbolically eliminated).
    pub(super) env: Envelope,
}

impl Group {
    pub(super) fn new(env: &Envelope, terms: usize) -> Group {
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
    pub(super) fn factor(&self, s: usize, r: usize, c: usize) -> f64 {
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
    pub(super) fn factor_scalar<F: MulAdd, const CAP: usize>(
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

/// How the lane kernel assembles the effective matrices of a group: the entries that can be
/// non-zero (every entry a term stores, and the envelope, whose fill must start at zero), in classes
/// of entries that sum the same terms in the same order (the order of the scalar assembly in
/// [`factor_step`]: the full dense terms, then the others). Each entry is summed in registers from
/// `+0` and stored once, instead of clearing the whole matrix and adding one term after another to
/// it; the other entries are never read (see `lanes`).
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct Program {
    pub(super) classes: Vec<Class>,
}

/// Entries of the effective matrix that sum the same terms in the same order.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Class {
    /// The terms, in order.
    pub(super) terms: Vec<usize>,
    /// Index of each entry in the group's [`Layout`].
    pub(super) pos: Vec<usize>,
    /// Per entry, the terms' values (`terms.len()` each).
    pub(super) values: Vec<f64>,
}

impl Program {
    pub(super) fn new(fam: &Family, env: &Envelope) -> Program {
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
            // The envelope holds every entry a term stores as non-zero (`Family::envelope`); an
            // entry whose every term stores an exact zero (a Galerkin integral that vanishes by
            // symmetry at a small mode count) may lie outside it, is never read, and is skipped.
            let Some(pos) = layout.index(idx / n, idx % n) else {
                debug_assert!(list.iter().all(|e| e.1 == 0.0));
                continue;
            };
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
            classes[i].pos.push(pos);
            classes[i].values.extend(list.iter().map(|e| e.1));
        }
        Program { classes }
    }
}
