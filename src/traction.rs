//! Traction on the sheave (EN 81-50 5.11, EN 81-20 5.5.3): the rope forces on both sides of the traction
//! sheave in the four standard conditions, their ratio against the groove's `e^(f α)`, and the exact
//! range of car-frame masses that passes all of them. Also home of the sheave-groove definition
//! ([`Groove`]), which the rope-safety rules of [`crate::rope::standards`] read too.
//!
//! **Coordinates.** `z` is the car's height above the bottom landing, `0 ≤ z ≤ H`. With `r` the roping
//! factor (the problem file is 1:1; 2:1 is here only for the published 2:1 example) and the machine above:
//!
//! ```text
//! hoist rope, car side          l_car  = l_top  + H − z        (one fall)
//! hoist rope, counterweight     l_cwt  = l_wtop + z
//! compensation below the car    l_cc   = l_pit  + z
//! compensation below the cwt    l_cw   = l_pit  + H − z
//! travelling cable on the car   M_trav = rho_t z / 2            (0 at the bottom, H/2 of cable at the top)
//! ```
//!
//! **Forces** (EN 81-50 5.11.3 a) with the compensation tension device of pull `W` hanging in the loop,
//! half of it on each branch; `s_car`, `s_cwt` the accelerations of the two sides):
//!
//! ```text
//! T_car = (P + L + rho_c l_cc + M_trav) (g + s_car) / r + W / (2 r) + n rho l_car (g + k_r s_car)
//! T_cwt = (M_cwt + rho_c l_cw)         (g + s_cwt) / r + W / (2 r) + n rho l_cwt (g + k_r s_cwt)
//! ```
//!
//! `rho_c` is the total compensation mass per metre, `k_r = (r² + 2) / 3` the rope-mass acceleration
//! factor (1 for 1:1, 2 for 2:1: the sheave-side fall moves `r` times faster).
//!
//! | condition | load `L` | car at | `s_car`, `s_cwt` | `mu` | rule |
//! | --- | --- | --- | --- | --- | --- |
//! | loading (5.11.2.2.1) | 1.25 Q | bottom | 0, 0 | 0.1 | larger / smaller ≤ `e^(f α)` |
//! | braking, loaded car down (5.11.2.2.2) | Q | bottom | +a, −a | 0.1 / (1 + v/10) | larger / smaller ≤ `e^(f α)` |
//! | braking, empty car up (5.11.2.2.2) | 0 | top | −a, +a | 0.1 / (1 + v/10) | larger / smaller ≤ `e^(f α)` |
//! | stalled (5.11.2.2.3) | 0 | top | 0, 0; counterweight on its buffers: `T_cwt = n rho l_cwt g` | 0.2 | `T_car / T_cwt ≥ e^(f α)` |
//!
//! `v` is the rope speed at the sheave (`r` times the rated car speed), `a` the emergency-braking
//! retardation (EN 81-50 5.11.2.2.2: at least 0.5 m/s², 0.8 m/s² with reduced-stroke buffers). The loading
//! and braking ratios are also evaluated at intermediate car positions ([`TractionInput::positions`] evenly
//! spaced over the travel, landings included) and the worst is kept: over-compensation or a heavy
//! travelling cable can move the worst case off the landing. With an electric safety device that stops
//! the machine when the counterweight is stalled (EN 81-20 5.5.3 c) 2)), the stalled check does not apply.
//!
//! **Groove friction factor** (EN 81-50 5.11.2.3.1; angles in radians inside the formulas):
//! U and undercut U `f = mu 4 (cos(γ/2) − sin(β/2)) / (π − β − γ − sin β + sin γ)` (β = 0 without
//! undercut, γ the seat angle); hardened V `f = mu / sin(γ/2)`; unhardened (undercut) V
//! `f = mu 4 (1 − sin(β/2)) / (π − β − sin β)` for loading and braking, `mu / sin(γ/2)` when stalled.
//!
//! **Frame-mass window.** Every force is affine in the frame mass `x` (the car carries it; a counterweight
//! given by a balance ratio carries it too, a fixed counterweight does not). Each rule at each position is
//! then one or two affine inequalities `u + w x ≤ 0`, i.e. a half-line in `x`, so the set of frame masses
//! that passes every condition is an interval found exactly in closed form ([`frame_window`]). With the
//! counterweight following the frame every check gets easier as the car gets heavier, and the interval
//! is `[min_frame_mass, ∞)`.
//!
//! **Outside this module** (the direction each omission errs in is stated in the README): machine below
//! the car, rope pulleys moving with car or counterweight and deflector inertias, well friction (it always
//! helps in braking, so leaving it out is conservative there), roping above 2:1.
//!
//! Sources: EN 81-50:2014 5.11 and EN 81-20:2014 5.5.3 as quoted by secondary sources; recomputed worked
//! examples of Kaczmarczyk & Andrew (2019) and of a commercial 2:1 calculation sheet (`tests/traction.rs`).
//! Symbols follow docs/model.md section 8.1.

use serde::Serialize;
use std::f64::consts::PI;

/// Friction coefficient `mu` of the car-loading condition (EN 81-50 5.11.2.3.2) [-].
pub const MU_LOADING: f64 = 0.1;
/// `mu` of emergency braking at rope speed 0 (EN 81-50 5.11.2.3.2: `0.1 / (1 + v/10)`) [-].
pub const MU_BRAKING_AT_REST: f64 = 0.1;
/// The speed scale `10 m/s` of the braking `mu = 0.1 / (1 + v / 10)` (EN 81-50 5.11.2.3.2) [m/s].
pub const MU_BRAKING_SPEED_SCALE: f64 = 10.0;
/// `mu` of the stalled condition (EN 81-50 5.11.2.3.2) [-].
pub const MU_STALLED: f64 = 0.2;
/// Load factor of the car-loading condition: 125 % of the rated load (EN 81-50 5.11.2.2.1) [-].
pub const LOADING_LOAD_FACTOR: f64 = 1.25;
/// Smallest emergency-braking retardation to consider (EN 81-50 5.11.2.2.2) [m/s²].
pub const MIN_BRAKING_DECELERATION: f64 = 0.5;
/// Smallest seat angle γ of a U groove (EN 81-50 5.11.2.3.1.1) \[deg\].
pub const MIN_SEAT_ANGLE_DEG: f64 = 25.0;
/// Largest undercut angle β (EN 81-50 5.11.2.3.1; some editions read 106°, 105° is the safe side) \[deg\].
pub const MAX_UNDERCUT_ANGLE_DEG: f64 = 105.0;
/// Margin difference below which another car position does not replace the standard's landing as the
/// worst one [-]: ties to rounding (full compensation makes every position equal).
const POSITION_TIE_TOL: f64 = 1e-12;
/// Fewest car positions at which loading and braking are evaluated (landings included) [-].
pub const MIN_POSITIONS: usize = 11;

/// A traction-sheave groove. One definition for traction ([`friction_factor`]) and for the rope
/// safety factor's `N_equiv(t)` ([`crate::rope::standards::groove_n_equiv`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Groove {
    /// Semi-circular groove without undercut.
    U {
        /// Seat angle γ \[deg\]; needed by the traction check only.
        seat_angle_deg: Option<f64>,
    },
    /// Semi-circular groove with an undercut.
    UUndercut {
        /// Undercut angle β \[deg\].
        angle_deg: f64,
        /// Seat angle γ \[deg\]; needed by the traction check only.
        seat_angle_deg: Option<f64>,
    },
    /// V groove.
    V {
        /// V angle γ \[deg\].
        angle_deg: f64,
        /// Hardened groove (no undercut needed).
        hardened: bool,
        /// Undercut angle β of an unhardened V groove \[deg\]; needed by the traction check only.
        undercut_angle_deg: Option<f64>,
    },
}

/// The four traction conditions of EN 81-50 5.11.2.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// Car loading with 125 % of the rated load at the bottom landing.
    Loading,
    /// Emergency braking of the loaded car travelling down, at the bottom landing.
    BrakingLoadedDown,
    /// Emergency braking of the empty car travelling up, at the top landing.
    BrakingEmptyUp,
    /// Empty car at the top, counterweight stalled on its buffers, machine turning up.
    Stalled,
}

impl Condition {
    /// All four, in report order.
    pub const ALL: [Condition; 4] = [
        Condition::Loading,
        Condition::BrakingLoadedDown,
        Condition::BrakingEmptyUp,
        Condition::Stalled,
    ];

    /// `loading`, `braking-loaded-down`, `braking-empty-up`, `stalled`.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Loading => "loading",
            Condition::BrakingLoadedDown => "braking-loaded-down",
            Condition::BrakingEmptyUp => "braking-empty-up",
            Condition::Stalled => "stalled",
        }
    }

    /// Fraction of the rated load in the car [-].
    pub fn load_fraction(self) -> f64 {
        match self {
            Condition::Loading => LOADING_LOAD_FACTOR,
            Condition::BrakingLoadedDown => 1.0,
            Condition::BrakingEmptyUp | Condition::Stalled => 0.0,
        }
    }

    /// The landing the standard names for this condition.
    pub fn landing(self) -> Landing {
        match self {
            Condition::Loading | Condition::BrakingLoadedDown => Landing::Bottom,
            Condition::BrakingEmptyUp | Condition::Stalled => Landing::Top,
        }
    }

    /// Friction coefficient `mu` at rope speed `v_rope` [m/s] (EN 81-50 5.11.2.3.2) [-].
    pub fn mu(self, v_rope: f64) -> f64 {
        match self {
            Condition::Loading => MU_LOADING,
            Condition::BrakingLoadedDown | Condition::BrakingEmptyUp => {
                MU_BRAKING_AT_REST / (1.0 + v_rope / MU_BRAKING_SPEED_SCALE)
            }
            Condition::Stalled => MU_STALLED,
        }
    }

    /// The rule's sense.
    pub fn sense(self) -> Rule {
        match self {
            Condition::Stalled => Rule::AtLeast,
            _ => Rule::AtMost,
        }
    }
}

/// A landing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Landing {
    /// Bottom landing (`z = 0`).
    Bottom,
    /// Top landing (`z = H`).
    Top,
}

/// Sense of a traction rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Rule {
    /// `larger / smaller ≤ e^(f α)`: the ropes must not slip.
    #[serde(rename = "<=")]
    AtMost,
    /// `T_car / T_cwt ≥ e^(f α)`: the ropes must slip.
    #[serde(rename = ">=")]
    AtLeast,
}

/// How a stalled counterweight is made safe (EN 81-20 5.5.3 c)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StallProtection {
    /// The ropes slip on the sheave: the stalled check applies.
    RopeSlip,
    /// An electric safety device stops the machine: the stalled check does not apply.
    SafetyDevice,
}

/// Roping factor `r` (car and counterweight travel over rope travel at the sheave).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Roping {
    /// 1:1 (the problem file's only roping).
    #[serde(rename = "1:1")]
    OneToOne,
    /// 2:1 (for published 2:1 worked examples).
    #[serde(rename = "2:1")]
    TwoToOne,
}

impl std::fmt::Display for Roping {
    /// The roping as written in the standards and the report: `1:1`, `2:1`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Roping::OneToOne => "1:1",
            Roping::TwoToOne => "2:1",
        })
    }
}

impl Roping {
    /// `r` [-].
    pub fn factor(self) -> f64 {
        match self {
            Roping::OneToOne => 1.0,
            Roping::TwoToOne => 2.0,
        }
    }

    /// Rope-mass acceleration factor `k_r = (r² + 2) / 3` [-]: 1 for 1:1, 2 for 2:1.
    pub fn rope_acceleration_factor(self) -> f64 {
        let r = self.factor();
        (r * r + 2.0) / 3.0
    }
}

/// Everything the traction check needs, SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TractionInput {
    /// Empty car `P` (cabin + frame and everything it carries except cable and compensation) \[kg\].
    pub car_mass: f64,
    /// Rated load `Q` \[kg\].
    pub rated_load: f64,
    /// Counterweight `M_cwt` \[kg\].
    pub counterweight_mass: f64,
    /// Counterweight mass added per kg of frame [-]: 1 when the counterweight follows the car through a
    /// balance ratio, 0 for a fixed counterweight (used by [`frame_window`]).
    pub counterweight_per_frame: f64,
    /// Number of hoist ropes `n` [-].
    pub rope_count: u32,
    /// Hoist-rope mass per metre, one rope `rho` [kg/m].
    pub rope_density: f64,
    /// Total compensation mass per metre `rho_c` (all compensation ropes or chains) [kg/m].
    pub compensation_density: f64,
    /// The compensation tension device's pull on each branch, `W / (2 r)` of its total pull `W`
    /// (`Installation::branch_pull`) \[N\].
    pub branch_pull: f64,
    /// Travelling-cable mass per metre `rho_t`, carried by the car [kg/m].
    pub travelling_cable_density: f64,
    /// Travel `H` \[m\].
    pub travel: f64,
    /// `l_top`: hoist rope sheave → car hitch with the car at the top landing \[m\].
    pub car_top_span: f64,
    /// `l_wtop`: hoist rope sheave → counterweight hitch with the counterweight at its top \[m\].
    pub counterweight_top_span: f64,
    /// `l_pit`: compensation below the car with the car at the bottom landing \[m\].
    pub pit_loop: f64,
    /// Rated car speed \[m/s\].
    pub rated_speed: f64,
    /// Roping factor.
    pub roping: Roping,
    /// Sheave groove.
    pub groove: Groove,
    /// Wrap angle `α` on the traction sheave \[rad\].
    pub wrap_angle: f64,
    /// Emergency-braking retardation `a` [m/s²].
    pub braking_deceleration: f64,
    /// Stalled-counterweight protection.
    pub stall_protection: StallProtection,
    /// Car positions evaluated for loading and braking, evenly spaced, landings included (at least
    /// [`MIN_POSITIONS`]) [-].
    pub positions: usize,
    /// Gravity `g` [m/s²].
    pub gravity: f64,
}

/// Why a traction check cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TractionError {
    /// The groove lacks an angle that the friction factor needs.
    #[error("the {0} is needed for the traction check")]
    MissingGrooveAngle(&'static str),
    /// The groove's angles give no positive friction factor.
    #[error("groove angles give a friction factor of {0} (must be positive)")]
    NonPositiveFactor(f64),
}

fn rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// U / undercut-U groove factor `f = mu 4 (cos(γ/2) − sin(β/2)) / (π − β − γ − sin β + sin γ)`,
/// angles \[rad\] [-].
pub fn u_groove_factor(mu: f64, seat_angle: f64, undercut_angle: f64) -> f64 {
    let (g, b) = (seat_angle, undercut_angle);
    mu * 4.0 * ((g / 2.0).cos() - (b / 2.0).sin()) / (PI - b - g - b.sin() + g.sin())
}

/// Hardened V groove factor (and any V groove when stalled) `f = mu / sin(γ/2)`, `γ` \[rad\] [-].
pub fn v_groove_factor(mu: f64, v_angle: f64) -> f64 {
    mu / (v_angle / 2.0).sin()
}

/// Unhardened (undercut) V groove factor for loading and braking
/// `f = mu 4 (1 − sin(β/2)) / (π − β − sin β)`, `β` \[rad\] [-].
pub fn undercut_v_groove_factor(mu: f64, undercut_angle: f64) -> f64 {
    let b = undercut_angle;
    mu * 4.0 * (1.0 - (b / 2.0).sin()) / (PI - b - b.sin())
}

/// Friction factor `f` of a groove for one condition at friction coefficient `mu` [-] (EN 81-50
/// 5.11.2.3.1).
pub fn friction_factor(
    groove: &Groove,
    mu: f64,
    condition: Condition,
) -> Result<f64, TractionError> {
    let f = match *groove {
        Groove::U { seat_angle_deg } => {
            let g = seat_angle_deg.ok_or(TractionError::MissingGrooveAngle("seat angle"))?;
            u_groove_factor(mu, rad(g), 0.0)
        }
        Groove::UUndercut {
            angle_deg,
            seat_angle_deg,
        } => {
            let g = seat_angle_deg.ok_or(TractionError::MissingGrooveAngle("seat angle"))?;
            u_groove_factor(mu, rad(g), rad(angle_deg))
        }
        Groove::V {
            angle_deg,
            hardened,
            undercut_angle_deg,
        } => {
            if hardened || condition == Condition::Stalled {
                v_groove_factor(mu, rad(angle_deg))
            } else {
                let b = undercut_angle_deg
                    .ok_or(TractionError::MissingGrooveAngle("undercut angle"))?;
                undercut_v_groove_factor(mu, rad(b))
            }
        }
    };
    if !(f > 0.0 && f.is_finite()) {
        return Err(TractionError::NonPositiveFactor(f));
    }
    Ok(f)
}

/// The two sheave forces at one car position, and how they grow with the frame mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Forces {
    /// Car side \[N\].
    pub t_car: f64,
    /// Counterweight side \[N\].
    pub t_cwt: f64,
    /// `dT_car / d(frame mass)` \[N/kg\].
    pub dt_car: f64,
    /// `dT_cwt / d(frame mass)` \[N/kg\].
    pub dt_cwt: f64,
}

impl TractionInput {
    /// Rope speed at the sheave `r v` [m/s].
    pub fn rope_speed(&self) -> f64 {
        self.roping.factor() * self.rated_speed
    }

    /// Car heights `z` evaluated for loading and braking \[m\], bottom to top.
    pub fn heights(&self) -> Vec<f64> {
        let k = self.positions.max(MIN_POSITIONS);
        (0..k)
            .map(|i| self.travel * i as f64 / (k - 1) as f64)
            .collect()
    }

    /// The sheave forces for `condition` with the car at height `z` above the bottom landing \[m\].
    pub fn forces(&self, condition: Condition, z: f64) -> Forces {
        let a = self.braking_deceleration;
        let (s_car, s_cwt) = match condition {
            Condition::Loading | Condition::Stalled => (0.0, 0.0),
            Condition::BrakingLoadedDown => (a, -a),
            Condition::BrakingEmptyUp => (-a, a),
        };
        let load = condition.load_fraction() * self.rated_load;
        self.forces_with(load, s_car, s_cwt, condition == Condition::Stalled, z)
    }

    /// The sheave forces at rest with the car carrying `load_fraction` of the rated load [-] at height
    /// `z` above the bottom landing \[m\] (both sides hanging, no condition of EN 81-50: the static
    /// rope forces of a calculation sheet).
    pub fn static_forces(&self, load_fraction: f64, z: f64) -> Forces {
        self.forces_with(load_fraction * self.rated_load, 0.0, 0.0, false, z)
    }

    /// The sheave forces with `load` \[kg\] in the car, side accelerations `s_car`, `s_cwt` [m/s²], the
    /// counterweight on its buffers when `stalled`, car at `z` \[m\] (module docs).
    fn forces_with(&self, load: f64, s_car: f64, s_cwt: f64, stalled: bool, z: f64) -> Forces {
        let g = self.gravity;
        let r = self.roping.factor();
        let kr = self.roping.rope_acceleration_factor();
        let h = self.travel;
        let n_rho = self.rope_count as f64 * self.rope_density;
        let l_car = self.car_top_span + h - z;
        let l_cwt = self.counterweight_top_span + z;
        let l_comp_car = self.pit_loop + z;
        let l_comp_cwt = self.pit_loop + h - z;
        let m_trav = self.travelling_cable_density * z / 2.0;
        let half_pull = self.branch_pull;
        let car_body = self.car_mass + load + self.compensation_density * l_comp_car + m_trav;
        let t_car = car_body * (g + s_car) / r + half_pull + n_rho * l_car * (g + kr * s_car);
        let dt_car = (g + s_car) / r;
        let (t_cwt, dt_cwt) = if stalled {
            // Counterweight on its buffers: only the hoist rope above it pulls on the sheave.
            (n_rho * l_cwt * g, 0.0)
        } else {
            let body = self.counterweight_mass + self.compensation_density * l_comp_cwt;
            (
                body * (g + s_cwt) / r + half_pull + n_rho * l_cwt * (g + kr * s_cwt),
                self.counterweight_per_frame * (g + s_cwt) / r,
            )
        };
        Forces {
            t_car,
            t_cwt,
            dt_car,
            dt_cwt,
        }
    }

    /// Heights at which `condition` is evaluated \[m\].
    fn condition_heights(&self, condition: Condition) -> Vec<f64> {
        match condition {
            Condition::Stalled => vec![self.travel],
            _ => self.heights(),
        }
    }
}

/// The ratio a rule compares with `e^(f α)`: larger / smaller for `≤`, `T_car / T_cwt` for `≥`
/// (`+∞` when the smaller force is not positive: a slack rope has no traction).
fn ratio(rule: Rule, t_car: f64, t_cwt: f64) -> f64 {
    match rule {
        Rule::AtMost => {
            let (hi, lo) = if t_car >= t_cwt {
                (t_car, t_cwt)
            } else {
                (t_cwt, t_car)
            };
            if lo > 0.0 {
                hi / lo
            } else {
                f64::INFINITY
            }
        }
        Rule::AtLeast => {
            if t_cwt > 0.0 {
                t_car / t_cwt
            } else {
                f64::INFINITY
            }
        }
    }
}

/// Margin of a rule: `e^(f α) / ratio − 1` for `≤`, `ratio / e^(f α) − 1` for `≥` (negative = fails) [-].
fn margin(rule: Rule, ratio: f64, limit: f64) -> f64 {
    match rule {
        Rule::AtMost => limit / ratio - 1.0,
        Rule::AtLeast => ratio / limit - 1.0,
    }
}

/// One condition, at its worst position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionResult {
    /// `loading`, `braking-loaded-down`, `braking-empty-up` or `stalled`.
    pub name: &'static str,
    /// Car load over rated load [-].
    pub load_fraction: f64,
    /// The landing the standard names.
    pub position: Landing,
    /// Braking retardation of the condition (0 for loading and stalled) [m/s²].
    pub deceleration_mps2: f64,
    /// Friction coefficient `mu` [-].
    pub mu: f64,
    /// Groove friction factor `f` [-].
    pub f: f64,
    /// Wrap angle `α` \[deg\].
    pub wrap_angle_deg: f64,
    /// `e^(f α)` [-].
    pub e_f_alpha: f64,
    /// Car-side sheave force at the worst position \[N\].
    pub t_car_n: f64,
    /// Counterweight-side sheave force at the worst position \[N\].
    pub t_cwt_n: f64,
    /// The ratio the rule compares at the worst position [-].
    pub ratio: f64,
    /// `<=` or `>=`.
    pub sense: Rule,
    /// Margin, negative when the rule fails [-].
    pub margin: f64,
    /// Whether the rule holds (always true when not applicable).
    pub pass: bool,
    /// Car height above the bottom landing of the worst position \[m\].
    pub worst_position_m: f64,
    /// False for the stalled check when a safety device protects the stalled case.
    pub applicable: bool,
}

/// The static traction check of one design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TractionCheck {
    /// The four conditions.
    pub conditions: Vec<ConditionResult>,
    /// Every applicable condition holds.
    pub pass: bool,
}

/// Evaluate the four conditions for the masses in `input`.
pub fn check(input: &TractionInput) -> Result<TractionCheck, TractionError> {
    let mut conditions = Vec::with_capacity(4);
    for c in Condition::ALL {
        conditions.push(evaluate_condition(input, c)?);
    }
    let pass = conditions.iter().all(|c| c.pass);
    Ok(TractionCheck { conditions, pass })
}

/// `e^(f α)` of a condition and its `mu` and `f`.
fn limit(input: &TractionInput, condition: Condition) -> Result<(f64, f64, f64), TractionError> {
    let mu = condition.mu(input.rope_speed());
    let f = friction_factor(&input.groove, mu, condition)?;
    Ok((mu, f, (f * input.wrap_angle).exp()))
}

fn evaluate_condition(
    input: &TractionInput,
    condition: Condition,
) -> Result<ConditionResult, TractionError> {
    let (mu, f, e_fa) = limit(input, condition)?;
    let rule = condition.sense();
    // The landing the standard names first; another position replaces it only when it is worse by more
    // than rounding (with full compensation the rope terms cancel and every position ties).
    let landing_z = match condition.landing() {
        Landing::Bottom => 0.0,
        Landing::Top => input.travel,
    };
    let mut heights = input.condition_heights(condition);
    heights.sort_by_key(|&z| (z != landing_z) as u8);
    let mut worst: Option<(f64, Forces, f64)> = None;
    for z in heights {
        let fz = input.forces(condition, z);
        let q = ratio(rule, fz.t_car, fz.t_cwt);
        let m = margin(rule, q, e_fa);
        if worst
            .as_ref()
            .is_none_or(|w| m < w.2 - POSITION_TIE_TOL * (1.0 + w.2.abs()))
        {
            worst = Some((z, fz, m));
        }
    }
    let (z, fz, m) = worst.expect("at least one position");
    let applicable = !(condition == Condition::Stalled
        && input.stall_protection == StallProtection::SafetyDevice);
    let deceleration = match condition {
        Condition::BrakingLoadedDown | Condition::BrakingEmptyUp => input.braking_deceleration,
        _ => 0.0,
    };
    Ok(ConditionResult {
        name: condition.name(),
        load_fraction: condition.load_fraction(),
        position: condition.landing(),
        deceleration_mps2: deceleration,
        mu,
        f,
        wrap_angle_deg: input.wrap_angle.to_degrees(),
        e_f_alpha: e_fa,
        t_car_n: fz.t_car,
        t_cwt_n: fz.t_cwt,
        ratio: ratio(rule, fz.t_car, fz.t_cwt),
        sense: rule,
        margin: m,
        pass: !applicable || m >= 0.0,
        worst_position_m: z,
        applicable,
    })
}

/// The exact range of added frame mass `x` \[kg\] (relative to the masses in the input) over which every
/// applicable traction condition holds at every evaluated position, with the condition that sets each
/// end. `lo = −∞` / `hi = +∞` when that side is open; `lo > hi` when no frame mass passes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameWindow {
    /// Smallest passing added frame mass \[kg\].
    pub lo: f64,
    /// Condition setting `lo`.
    pub lo_condition: Option<&'static str>,
    /// Largest passing added frame mass \[kg\].
    pub hi: f64,
    /// Condition setting `hi`.
    pub hi_condition: Option<&'static str>,
}

/// The frame-mass window of [`FrameWindow`], in closed form: the forces are affine in `x`
/// (`T = T0 + T' x`), so each rule `T_a ≤ E T_b` (both orders for `≤` rules) or `T_car ≥ E T_cwt` is one
/// half-line `u + w x ≤ 0`, and the window is their intersection.
pub fn frame_window(input: &TractionInput) -> Result<FrameWindow, TractionError> {
    let mut win = FrameWindow {
        lo: f64::NEG_INFINITY,
        lo_condition: None,
        hi: f64::INFINITY,
        hi_condition: None,
    };
    // `u + w x <= 0`.
    let mut add = |u: f64, w: f64, name: &'static str| {
        if w > 0.0 {
            let x = -u / w;
            if x < win.hi {
                win.hi = x;
                win.hi_condition = Some(name);
            }
        } else if w < 0.0 {
            let x = -u / w;
            if x > win.lo {
                win.lo = x;
                win.lo_condition = Some(name);
            }
        } else if u > 0.0 {
            // Independent of the frame mass and failing: no frame mass passes.
            win.lo = f64::INFINITY;
            win.lo_condition = Some(name);
            win.hi = f64::NEG_INFINITY;
            win.hi_condition = Some(name);
        }
    };
    for c in Condition::ALL {
        if c == Condition::Stalled && input.stall_protection == StallProtection::SafetyDevice {
            continue;
        }
        let (_, _, e) = limit(input, c)?;
        for z in input.condition_heights(c) {
            let fz = input.forces(c, z);
            match c.sense() {
                Rule::AtMost => {
                    // T_car - E T_cwt <= 0 and T_cwt - E T_car <= 0.
                    add(fz.t_car - e * fz.t_cwt, fz.dt_car - e * fz.dt_cwt, c.name());
                    add(fz.t_cwt - e * fz.t_car, fz.dt_cwt - e * fz.dt_car, c.name());
                }
                Rule::AtLeast => {
                    // E T_cwt - T_car <= 0.
                    add(e * fz.t_cwt - fz.t_car, e * fz.dt_cwt - fz.dt_car, c.name());
                }
            }
        }
    }
    Ok(win)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The groove formulas are closed forms; double precision agrees with the hand values to 1e-5.
    const GROOVE_TOL: f64 = 1e-5;

    #[test]
    fn u_groove_without_undercut_or_seat_is_four_over_pi() {
        // β = γ = 0: f = 4 mu / π (closed form).
        assert!((u_groove_factor(0.1, 0.0, 0.0) - 0.4 / PI).abs() < 1e-15);
    }

    #[test]
    fn v_stalled_uses_the_hardened_formula_even_unhardened() {
        // EN 81-50 5.11.2.3.1.2: stalled f = mu / sin(γ/2) for any V groove; γ = 40°, mu = 0.2: 0.58476.
        let g = Groove::V {
            angle_deg: 40.0,
            hardened: false,
            undercut_angle_deg: Some(90.0),
        };
        let f = friction_factor(&g, 0.2, Condition::Stalled).unwrap();
        assert!((f - 0.2 / rad(20.0).sin()).abs() < GROOVE_TOL);
        let f = friction_factor(&g, 0.1, Condition::Loading).unwrap();
        assert!((f - 0.20525).abs() < GROOVE_TOL, "{f}");
    }

    #[test]
    fn missing_seat_angle_is_an_error() {
        let g = Groove::U {
            seat_angle_deg: None,
        };
        assert!(friction_factor(&g, 0.1, Condition::Loading).is_err());
    }

    #[test]
    fn k_r_is_one_and_two() {
        // (r² + 2) / 3: 1 for 1:1 and 2 for 2:1 (EN 81-50 Annex D writes (g + 2a) for 2:1 rope mass).
        assert_eq!(Roping::OneToOne.rope_acceleration_factor(), 1.0);
        assert_eq!(Roping::TwoToOne.rope_acceleration_factor(), 2.0);
    }
}
