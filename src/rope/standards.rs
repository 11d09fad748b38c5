//! EN 81 rope safety: the actual safety factor of a rope set and the factor the standards require.
//!
//! **Actual factor** (1:1 roping). The largest static force in one rope occurs with the car at the bottom
//! landing carrying its rated load: the rope then hangs over its longest span `l_top + H` and the
//! compensation rope below the car is shortest (`l_pit`), but the car side carries the whole suspended
//! mass. Per rope
//!
//! ```text
//! T_static = g ((cabin + frame + rated_load) / n + rho_c l_pit) + F / (2 n) + rho g (l_top + H)  \[N\]
//! S        = MBL / T_static                                                                     [-]
//! ```
//!
//! with `rho_c = mass_ratio * rho` the compensation mass per metre per hoist rope and `F` the total pull of
//! the tension device, which hangs in the compensation loop so that each branch (car, counterweight)
//! carries half of it, as the simulator and the traction check take it (docs/model.md §1, §8). `T_static` is affine in the frame mass, so the largest admissible
//! frame mass for a (rope, count) pair follows exactly from `T_static <= MBL / S_required`
//! ([`max_frame_mass`]).
//!
//! **Required factor** (`limits.safety_factor = "en81"`): `max(S_min, S_f)` where
//! - `S_min` = 16 for two ropes, 12 for three or more (EN 81-20:2020 5.5.2.2 for traction drives);
//! - `S_f` is EN 81-50:2020 5.12 (the fatigue-based formula behind the standard's figure):
//!   `S_f = 10^(2.6834 − log10(695.85e6 N_equiv / (D_t/d)^8.567) / log10(77.09 (D_t/d)^−2.894))`,
//!   `N_equiv = N_equiv(t) + K_p (N_ps + 4 N_pr)`, `K_p = (D_t / D_p)^4`, and `N_equiv(t)` from the groove
//!   EN 81-50:2020 Table 2 (U groove 1; undercut 75–105°; V groove 35–50°, the EN 81-50 row, not the
//!   EN 81-1:1998 Annex N one; linear interpolation between table angles, as the standard allows).
//!
//! A number in `limits.safety_factor` replaces the rule by that minimum (`S_min` and `S_f` are still
//! reported). Independently of the factor, EN 81-20 requires at least two ropes and `D_t / d >= 40`, and
//! the ropes must never go slack (minimum simulated tension > 0), which [`assess`] checks.
//!
//! Sources: EN 81-20:2020 5.5.2.2 (rope count, `S_min`), 5.5.2.1 (`D_t/d`), EN 81-50:2020 5.12 and its
//! tables for `N_equiv(t)`; docs/model.md §1 for the static rope force.
//!
//! The module takes the installation ([`crate::installation::Installation`], the static rope force
//! is its own) and its own types ([`RopeSafety`], [`SafetyRule`], [`Groove`]); the validated problem
//! builds them (`Problem::rope_safety`).
//! The formula is valid for `D_t/d` above its pole `77.09^(1/2.894) ≈ 4.49`; below that [`s_f`] returns
//! `+∞` (the continuous extension: no factor is enough).

use crate::consts::G;
use crate::installation::Installation;
use crate::rope::Rope;
use serde::Serialize;

/// The traction-sheave groove: one definition for traction and for `N_equiv(t)` (its home is
/// [`crate::traction`]).
pub use crate::traction::Groove;

/// Required rope safety factor rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "rule", rename_all = "lowercase")]
pub enum SafetyRule {
    /// EN 81-20 5.5.2.2 minimum and EN 81-50 5.12 `S_f`, whichever is larger.
    En81,
    /// A fixed minimum safety factor [-].
    Minimum {
        /// Required minimum S [-].
        value: f64,
    },
}

/// The sheave and pulleys: their home is [`crate::installation`].
pub use crate::installation::Sheave;

/// Everything the rope safety of a (rope, count, frame mass) depends on besides them: the
/// installation (its static rope force, docs/model.md §1) and the required-factor rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RopeSafety {
    /// The installation.
    pub installation: Installation,
    /// Required safety-factor rule.
    pub rule: SafetyRule,
}

/// Smallest admissible ratio of traction-sheave pitch diameter to rope diameter `D_t / d` (EN 81-20
/// 5.5.2.1) [-].
pub const MIN_D_RATIO: f64 = 40.0;

/// Smallest admissible number of ropes (EN 81-20 5.5.2.2) [-].
pub const MIN_ROPE_COUNT: u32 = 2;

/// `S_min` with exactly two ropes (EN 81-20 5.5.2.2, traction drive) [-].
pub const S_MIN_TWO_ROPES: f64 = 16.0;

/// `S_min` with three or more ropes (EN 81-20 5.5.2.2, traction drive) [-].
pub const S_MIN_THREE_OR_MORE: f64 = 12.0;

/// EN 81-50:2020 5.12.2.2 Table 2: `N_equiv(t)` of a semi-circular groove with undercut, by undercut
/// angle β `(β [deg], N_equiv(t) [-])`. The same row as EN 81-1:1998 Table N.1.
pub const UNDERCUT_TABLE: [(f64, f64); 7] = [
    (75.0, 2.5),
    (80.0, 3.0),
    (85.0, 3.8),
    (90.0, 5.0),
    (95.0, 6.7),
    (100.0, 10.0),
    (105.0, 15.2),
];

/// EN 81-50:2020 5.12.2.2 Table 2: `N_equiv(t)` of a V groove, by groove angle γ
/// `(γ [deg], N_equiv(t) [-])`.
///
/// This row is not the one of EN 81-1:1998 Table N.1 (36° 15.2, 38° 10.5, 40° 7.1, 42° 5.6, 45° 4.0,
/// ending at 45°): EN 81-50 raised the values between 36° and 45° and extended the row to 50°.
/// Sources: the row as transcribed from EN 81-50:2020 Table 2 by public lift-calculation code (an
/// EN 81-20/50 calculation tool's registry of clauses, "V: γ 35° 18,5; 36° 16,0; 38° 12,0; 40° 10,0;
/// 42° 8,0; 45° 6,5; 50° 5,0", noting that the V values differ from EN 81-1), and the published worked
/// example of Kaczmarczyk & Andrew (2019): 4 × 13 mm ropes on a V 40° hardened groove with one
/// deflector of the sheave's diameter print `N_equiv` = 11 = 10 + 1 and `S_f` = 17.18, which the old
/// row (7.1 + 1 = 8.1, `S_f` 15.43) does not give (tests/standards.rs).
pub const V_TABLE: [(f64, f64); 7] = [
    (35.0, 18.5),
    (36.0, 16.0),
    (38.0, 12.0),
    (40.0, 10.0),
    (42.0, 8.0),
    (45.0, 6.5),
    (50.0, 5.0),
];

/// `N_equiv(t)` of a U groove without undercut (EN 81-50 5.12) [-].
pub const U_GROOVE_N_EQUIV: f64 = 1.0;

/// Linear interpolation in an angle-sorted table, clamped to the end values outside its range
/// (validation refuses such angles, so clamping only guards against rounding at the ends).
fn interpolate(table: &[(f64, f64)], angle_deg: f64) -> f64 {
    let first = table[0];
    let last = table[table.len() - 1];
    if angle_deg <= first.0 {
        return first.1;
    }
    if angle_deg >= last.0 {
        return last.1;
    }
    for w in table.windows(2) {
        let (a0, n0) = w[0];
        let (a1, n1) = w[1];
        if angle_deg <= a1 {
            return n0 + (n1 - n0) * (angle_deg - a0) / (a1 - a0);
        }
    }
    last.1
}

/// `N_equiv(t)` of a traction-sheave groove [-]: EN 81-50 5.12 table with linear interpolation between
/// the tabulated angles. Angles outside the tables are refused by problem validation (here they clamp to
/// the nearest end of the table).
pub fn groove_n_equiv(groove: &Groove) -> f64 {
    match *groove {
        Groove::U { .. } => U_GROOVE_N_EQUIV,
        Groove::UUndercut { angle_deg, .. } => interpolate(&UNDERCUT_TABLE, angle_deg),
        // EN 81-50 Table 2 has no row for a V groove with an undercut: the larger of its V-row value
        // (by γ) and its undercut-row value (by β) is taken, the choice on the safe side.
        Groove::V {
            angle_deg,
            undercut_angle_deg,
            ..
        } => {
            let v = interpolate(&V_TABLE, angle_deg);
            match undercut_angle_deg {
                Some(beta) => v.max(interpolate(&UNDERCUT_TABLE, beta)),
                None => v,
            }
        }
    }
}

/// Equivalent number of pulleys `N_equiv = N_equiv(t) + K_p (N_ps + 4 N_pr)` with
/// `K_p = (D_t / D_p)^4` (EN 81-50 5.12) [-].
pub fn n_equiv(drive: &Sheave) -> f64 {
    let k_p = (drive.sheave_diameter / drive.pulley_diameter).powi(4);
    let bends = drive.simple_bends as f64 + 4.0 * drive.reverse_bends as f64;
    groove_n_equiv(&drive.groove) + k_p * bends
}

/// The pole of the `S_f` formula: `77.09 (D_t/d)^−2.894 = 1` at `D_t/d = 77.09^(1/2.894)` [-].
fn s_f_pole() -> f64 {
    77.09_f64.powf(1.0 / 2.894)
}

/// EN 81-50 5.12 safety factor `S_f` for a sheave-to-rope diameter ratio `D_t/d` [-] and an equivalent
/// number of pulleys `N_equiv` [-]:
/// `S_f = 10^(2.6834 − log10(695.85e6 N_equiv / (D_t/d)^8.567) / log10(77.09 (D_t/d)^−2.894))`.
/// Returns `+∞` at or below the formula's pole `D_t/d ≈ 4.49`, or for a non-positive `N_equiv`.
pub fn s_f(d_ratio: f64, n_equiv: f64) -> f64 {
    let in_domain = d_ratio > s_f_pole() && n_equiv > 0.0;
    if !in_domain {
        return f64::INFINITY;
    }
    let num = (695.85e6 * n_equiv / d_ratio.powf(8.567)).log10();
    let den = (77.09 * d_ratio.powf(-2.894)).log10();
    10f64.powf(2.6834 - num / den)
}

/// EN 81-20 5.5.2.2 minimum safety factor for traction drives [-]: 16 with two ropes, 12 with three or
/// more. Fewer than two ropes are not allowed at all (checked by [`assess`]); they get the two-rope value.
pub fn s_min(rope_count: u32) -> f64 {
    if rope_count >= 3 {
        S_MIN_THREE_OR_MORE
    } else {
        S_MIN_TWO_ROPES
    }
}

/// Largest static force in one rope, car at the bottom landing with rated load \[N\]:
/// `T_static = g (m + rho_c l_pit) + F / (2 r n) + rho g (l_top + H)`, `m` the suspended mass per
/// fall ([`Installation::static_rope_force`]). `frame_mass` \[kg\]; `rope_count` `n` [-].
pub fn static_rope_force(inst: &RopeSafety, rope: &Rope, rope_count: u32, frame_mass: f64) -> f64 {
    inst.installation
        .static_rope_force(rope, rope_count, frame_mass)
}

/// `D_p / d` of the deflector pulleys [-] (EN 81-20 5.5.2.3 asks for at least 40, as for the sheave),
/// `None` when the drive has no pulleys (`simple_bends + reverse_bends = 0`).
pub fn pulley_d_ratio(sheave: &Sheave, rope: &Rope) -> Option<f64> {
    let d = sheave;
    (d.simple_bends + d.reverse_bends > 0).then(|| d.pulley_diameter / rope.diameter)
}

/// Actual safety factor `S = MBL / T_static` [-] (see [`static_rope_force`]); `frame_mass` \[kg\].
pub fn safety_factor(inst: &RopeSafety, rope: &Rope, rope_count: u32, frame_mass: f64) -> f64 {
    rope.breaking_load / static_rope_force(inst, rope, rope_count, frame_mass)
}

/// The required safety factor and the figures it is made of.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Requirement {
    /// Required safety factor [-]: `max(s_min, s_f)` under the EN 81 rule, else the fixed minimum.
    pub required: f64,
    /// EN 81-20 5.5.2.2 minimum for this rope count [-].
    pub s_min: f64,
    /// EN 81-50 5.12 fatigue-based factor [-].
    pub s_f: f64,
    /// Equivalent number of pulleys `N_equiv` [-].
    pub n_equiv: f64,
    /// Sheave-to-rope diameter ratio `D_t / d` [-].
    pub d_ratio: f64,
}

/// The required safety factor for this rope and count under `limits.safety_factor`.
pub fn requirement(inst: &RopeSafety, rope: &Rope, rope_count: u32) -> Requirement {
    let d_ratio = inst.installation.sheave.sheave_diameter / rope.diameter;
    let n_eq = n_equiv(&inst.installation.sheave);
    let sf = s_f(d_ratio, n_eq);
    let smin = s_min(rope_count);
    let required = match inst.rule {
        SafetyRule::En81 => smin.max(sf),
        SafetyRule::Minimum { value } => value,
    };
    Requirement {
        required,
        s_min: smin,
        s_f: sf,
        n_equiv: n_eq,
        d_ratio,
    }
}

/// Exact largest frame mass \[kg\] with `S >= required`: from `T_static(frame) = MBL / required`, since
/// `T_static` grows by `g / n` per kg of frame. May be negative or outside the design bounds (the caller
/// decides); `-∞` when the requirement is infinite.
pub fn max_frame_mass(inst: &RopeSafety, rope: &Rope, rope_count: u32) -> f64 {
    let req = requirement(inst, rope, rope_count).required;
    let t_allowed = rope.breaking_load / req;
    let t_at_zero = static_rope_force(inst, rope, rope_count, 0.0);
    (t_allowed - t_at_zero) * inst.installation.falls(rope_count) / G
}

/// Rope-safety figures of one design, as reported per design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SafetyReport {
    /// Actual static safety factor `S = MBL / T_static` [-].
    pub factor: f64,
    /// Required safety factor [-].
    pub required: f64,
    /// EN 81-20 5.5.2.2 minimum for this rope count [-].
    pub s_min: f64,
    /// EN 81-50 5.12 factor [-].
    pub s_f: f64,
    /// Equivalent number of pulleys [-].
    pub n_equiv: f64,
    /// `D_t / d` [-].
    pub d_ratio: f64,
    /// `D_p / d` of the deflector pulleys [-], when the drive has any (`simple_bends + reverse_bends > 0`).
    pub pulley_d_ratio: Option<f64>,
    /// Dynamic margin `MBL / max simulated tension in one rope` [-], when a simulation was given.
    pub dynamic_factor: Option<f64>,
    /// Largest frame mass meeting the required factor \[kg\] (see [`max_frame_mass`]).
    pub max_frame_mass_kg: f64,
    /// Smallest simulated tension in one rope over all cases \[N\], when given.
    pub min_tension_n: Option<f64>,
    /// All rules met.
    pub pass: bool,
    /// One message per broken rule (empty when `pass`).
    pub failures: Vec<String>,
}

/// Assess one design: actual and required factors, the EN 81-20 rope-count and `D_t/d` rules and (when
/// simulated tensions are given, [N per rope]) the dynamic margin and the no-slack rule.
/// `frame_mass` \[kg\].
pub fn assess(
    inst: &RopeSafety,
    rope: &Rope,
    rope_count: u32,
    frame_mass: f64,
    max_sim_tension: Option<f64>,
    min_sim_tension: Option<f64>,
) -> SafetyReport {
    let req = requirement(inst, rope, rope_count);
    let factor = safety_factor(inst, rope, rope_count, frame_mass);
    let mut failures = Vec::new();
    let factor_ok = factor >= req.required;
    if !factor_ok {
        let rule = match inst.rule {
            SafetyRule::En81 => "EN 81-20 5.5.2.2 / EN 81-50 5.12",
            SafetyRule::Minimum { .. } => "limits.safety_factor",
        };
        failures.push(format!(
            "safety factor {factor:.3} below the required {:.3} ({rule})",
            req.required
        ));
    }
    if rope_count < MIN_ROPE_COUNT {
        failures.push(format!(
            "{rope_count} rope(s): at least {MIN_ROPE_COUNT} are required (EN 81-20 5.5.2.2)"
        ));
    }
    let d_ratio_ok = req.d_ratio >= MIN_D_RATIO;
    if !d_ratio_ok {
        failures.push(format!(
            "D_t/d = {:.2} below {MIN_D_RATIO} (EN 81-20 5.5.2.1)",
            req.d_ratio
        ));
    }
    let p_ratio = pulley_d_ratio(&inst.installation.sheave, rope);
    if let Some(r) = p_ratio.filter(|&r| r < MIN_D_RATIO) {
        failures.push(format!(
            "D_p/d = {r:.2} of the deflector pulleys below {MIN_D_RATIO} (EN 81-20 5.5.2.3)"
        ));
    }
    if let Some(t_min) = min_sim_tension {
        let taut = t_min > 0.0;
        if !taut {
            failures.push(format!(
                "slack rope: minimum simulated tension {t_min:.1} N is not positive"
            ));
        }
    }
    SafetyReport {
        factor,
        required: req.required,
        s_min: req.s_min,
        s_f: req.s_f,
        n_equiv: req.n_equiv,
        d_ratio: req.d_ratio,
        pulley_d_ratio: p_ratio,
        dynamic_factor: max_sim_tension.map(|t| rope.breaking_load / t),
        max_frame_mass_kg: max_frame_mass(inst, rope, rope_count),
        min_tension_n: min_sim_tension,
        pass: failures.is_empty(),
        failures,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative tolerance of the S_f reference values: they are printed to 6+ digits from Python's
    /// double-precision evaluation of the same formula, so agreement to 1e-9 is expected.
    const SF_REL_TOL: f64 = 1e-9;

    #[test]
    fn s_f_matches_python_reference_values() {
        // Reference values: Python 3 `10**(2.6834 - log10(695.85e6*N/r**8.567)/log10(77.09*r**-2.894))`.
        // (40, 1) -> 8.083425832330814 (EN 81-50 figure: about 8.1);
        // (25, 10) -> 49.543100111494965 (figure: about 49.5).
        for (r, n, want) in [
            (40.0, 1.0, 8.083425832330814),
            (25.0, 10.0, 49.543100111494965),
            (30.0, 5.0, 23.970627018806304),
            (26.0, 1.0, 15.777845989460046),
        ] {
            let got = s_f(r, n);
            assert!(
                (got - want).abs() / want < SF_REL_TOL,
                "S_f({r}, {n}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn s_f_is_infinite_at_and_below_the_pole() {
        // 77.09 r^-2.894 = 1 at r = 77.09^(1/2.894); the formula's denominator vanishes there.
        assert!(s_f(4.0, 1.0).is_infinite());
        assert!(s_f(s_f_pole(), 1.0).is_infinite());
        assert!(s_f(40.0, 0.0).is_infinite());
        // Just above the pole S_f is huge (the formula's limit is +inf).
        assert!(s_f(s_f_pole() * 1.001, 1.0) > 1e6);
    }

    #[test]
    fn interpolation_hits_table_points_and_midpoints() {
        // Table points exactly; midpoints are the average of the neighbours (linear interpolation).
        for &(a, n) in UNDERCUT_TABLE.iter() {
            assert_eq!(interpolate(&UNDERCUT_TABLE, a), n);
        }
        for &(a, n) in V_TABLE.iter() {
            assert_eq!(interpolate(&V_TABLE, a), n);
        }
        assert!((interpolate(&UNDERCUT_TABLE, 97.5) - 8.35).abs() < 1e-12);
        // V 37° halfway between 36° (16.0) and 38° (12.0): 14.0; 43.5° halfway between 42° (8.0) and
        // 45° (6.5): 7.25; 47.5° halfway between 45° and 50° (5.0): 5.75.
        assert!((interpolate(&V_TABLE, 37.0) - 14.0).abs() < 1e-12);
        assert!((interpolate(&V_TABLE, 43.5) - 7.25).abs() < 1e-12);
        assert!((interpolate(&V_TABLE, 47.5) - 5.75).abs() < 1e-12);
    }

    #[test]
    fn s_min_follows_rope_count() {
        // EN 81-20 5.5.2.2: 16 for two ropes, 12 for three or more.
        assert_eq!(s_min(2), 16.0);
        assert_eq!(s_min(3), 12.0);
        assert_eq!(s_min(12), 12.0);
    }
}
