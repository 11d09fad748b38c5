//! The drive at the traction sheave, in one place: what turns the sheave and how the rim moves
//! ([`DriveModel`]). Every consumer asks the drive model, never its variant: the trip loop
//! ([`super::trip::run_model`]) the sheave row's coefficients and the departure-point excitation,
//! the outputs ([`super::simulate_scheduled`]) whether there is a rim to record, the Campbell
//! diagram ([`super::modes`]) the frozen system's sheave row and the excitation lines, the reports
//! the words and the derived figures.
//!
//! # Models (docs/model.md §8)
//!
//! - [`DriveModel::Rigid`]: the sheave surface follows the commanded jerk-limited motion exactly;
//!   there is no rim unknown, each span is the one-span system of model.md §4 and the two sides are
//!   independent (no runout, no ripple, no drive compliance).
//! - [`DriveModel::SpeedLoop`]: the sheave and rotor inertia on an ideal PI speed loop with load and
//!   inertia feed-forward ([`PiDrive`], model.md §8.3), with the rim displacement `w` as the shared
//!   unknown of the coupled family (model.md §8.4). The sheave row, per rope:
//!
//! ```text
//! m_s ẅ + K_p ẇ + K_i w = F_ff − m_s a + F_r,
//! F_ff = m_s a − [M_c*(g − a) + F] + [M_w*(g − a_w) + F_w],   M* = m_e + rho l,
//! F_r = Σ A_k sin(k θ + φ_k),   δ = e sin(θ + φ_e),   θ = s / R
//! ```
//!
//! # Coordinates
//!
//! `w` \[m\] is the rim's displacement from the commanded rim travel, positive paying rope out to
//! the car (the car-side view `w_s = σ w`, `σ = +1` car side, `−1` counterweight side); `s` \[m\] is
//! the commanded travel, `θ = s / R` the sheave angle of pitch radius `R`; `δ` the departure point's
//! displacement by the runout (a base excitation of both spans).
//!
//! # Assumptions
//!
//! Every figure is per rope (`m_s = J / (n R²)`, forces divided by the rope count `n`); no current
//! loop, torque saturation, creep or slip on the sheave, no machine-frame compliance (model.md §8.7).
//! The parameters are built from the problem's machine by `assess::plant::drive_for`.
//!
//! Source: docs/model.md §8 (§8.1 coordinates, §8.3 the speed loop, §8.4 the coupled system, §8.9
//! the frozen system of the Campbell diagram).

use super::assembly::{
    quasi_static_load, span_coefficients, Excitation, SheaveSlot, SpanState, SPAN_SLOTS,
};
use super::{Coefficients, RopeSystem, SimError};

/// The coupled PI speed-loop drive per rope (model.md §8.1, §8.3).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PiDrive {
    /// Reflected sheave mass per rope `m_s = J / (n R²)` \[kg\].
    pub m_s: f64,
    /// Speed-loop proportional gain per rope `K_p` [N·s/m].
    pub k_p: f64,
    /// Speed-loop integral gain per rope `K_i` [N/m].
    pub k_i: f64,
    /// Sheave pitch radius `R` \[m\].
    pub radius: f64,
    /// Eccentricity `e` \[m\].
    pub eccentricity: f64,
    /// Eccentricity phase `φ_e` \[rad\].
    pub eccentricity_phase: f64,
    /// Torque-ripple harmonics as rim forces per rope.
    pub ripple: Vec<RippleForce>,
}

/// One torque-ripple harmonic `A sin(k θ + φ)` as a rim force per rope.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RippleForce {
    /// Order `k` per sheave revolution [-].
    pub order: f64,
    /// Amplitude `A = ripple T_rated / (R n)` \[N\].
    pub amplitude: f64,
    /// Phase `φ` \[rad\].
    pub phase: f64,
}

impl PiDrive {
    /// Departure-point excitation `δ, δ̇, δ̈` from the commanded travel `s` \[m\], speed `ṡ` [m/s]
    /// and acceleration `s̈` [m/s²]: `δ = e sin(θ + φ_e)`, `θ = s / R` (model.md §8.4), one sine and
    /// cosine for all three.
    pub fn excitation(&self, s: f64, sd: f64, sdd: f64) -> Excitation {
        if self.eccentricity == 0.0 {
            return Excitation::default();
        }
        let (sin, cos) = (s / self.radius + self.eccentricity_phase).sin_cos();
        let w = sd / self.radius;
        let e = self.eccentricity;
        Excitation {
            disp: e * sin,
            vel: e * cos * w,
            acc: -e * sin * w * w + e * cos * sdd / self.radius,
        }
    }

    /// Torque ripple as a rim force per rope `F_r = Σ A_k sin(k θ + φ_k)` \[N\] at travel `s` \[m\].
    pub fn ripple_force(&self, s: f64) -> f64 {
        let theta = s / self.radius;
        self.ripple
            .iter()
            .map(|r| r.amplitude * (r.order * theta + r.phase).sin())
            .sum()
    }

    /// The sheave row of the coupled family into `co`: mass `m_s`, damper `K_p`, spring `K_i` and
    /// the load `F_ff − m_s a + f_r` with the feed-forward
    /// `F_ff = m_s a − [M_c*(g − a) + F] + [M_w*(g − a_w) + F_w]` of the car side `car` at `cst` and
    /// the counterweight side `cwt` at `wst` (model.md §8.3) and the ripple force `f_r` \[N\].
    #[inline(always)]
    pub fn sheave_row(
        &self,
        car: &RopeSystem,
        cst: SpanState,
        cwt: &RopeSystem,
        wst: SpanState,
        f_r: f64,
        co: &mut Coefficients,
    ) {
        let ff = self.m_s * cst.a - quasi_static_load(car, cst) + quasi_static_load(cwt, wst);
        co.0[SheaveSlot::Mass as usize] = self.m_s;
        co.0[SheaveSlot::Damp as usize] = self.k_p;
        co.0[SheaveSlot::Stiff as usize] = self.k_i;
        co.0[SheaveSlot::Load as usize] = ff - self.m_s * cst.a + f_r;
    }

    /// The parameters checked: `m_s`, `K_i`, `R` positive, `K_p` and `e` non-negative, all finite,
    /// every ripple harmonic finite.
    pub fn validate(&self) -> Result<(), SimError> {
        let pos = [
            ("m_s", self.m_s),
            ("k_i", self.k_i),
            ("radius", self.radius),
        ];
        let nonneg = [("k_p", self.k_p), ("eccentricity", self.eccentricity)];
        for (name, x) in pos {
            if !(x.is_finite() && x > 0.0) {
                return Err(SimError::InvalidSystem(format!(
                    "drive {name} = {x}: must be positive and finite"
                )));
            }
        }
        for (name, x) in nonneg {
            if !(x.is_finite() && x >= 0.0) {
                return Err(SimError::InvalidSystem(format!(
                    "drive {name} = {x}: must be non-negative and finite"
                )));
            }
        }
        if self
            .ripple
            .iter()
            .any(|r| !(r.order.is_finite() && r.amplitude.is_finite() && r.phase.is_finite()))
        {
            return Err(SimError::InvalidSystem(
                "drive ripple: non-finite harmonic".into(),
            ));
        }
        Ok(())
    }
}

/// The coefficients of the coupled family ([`super::Galerkin::coupled_family`]): each side's §4
/// coefficients with the departure points excited by `exc`, and the drive's sheave row
/// ([`DriveModel::sheave_row`]: for the speed loop the feed-forward
/// `F_ff = m_s a − [M_c*(g − a) + F] + [M_w*(g − a_w) + F_w]` of model.md §8.3) with the ripple
/// force `f_r` \[N\].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn coupled_coefficients(
    car: &RopeSystem,
    cst: SpanState,
    cwt: &RopeSystem,
    wst: SpanState,
    drive: &DriveModel,
    exc: Excitation,
    f_r: f64,
    co: &mut Coefficients,
) {
    span_coefficients(car, cst, exc, 0, co);
    span_coefficients(cwt, wst, exc, SPAN_SLOTS, co);
    drive.sheave_row(car, cst, cwt, wst, f_r, co);
}

/// One excitation line of the Campbell diagram: a constant frequency at rated speed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ExcitationLine {
    /// Order per sheave revolution `k` [-] (1: the runout; a torque-ripple order otherwise).
    pub order: f64,
    /// What excites at this order: `"eccentricity"`, `"ripple"`, or `"rotation"` (order 1 without a
    /// runout in the model).
    pub source: &'static str,
    /// Frequency `k f_rot` \[Hz\].
    pub frequency_hz: f64,
}

/// What an emergency stop (`super::stop`, docs/model.md §11) needs of the drive: the rim as an
/// unknown with the sheave's reflected mass, the pitch radius that turns the brake torque into a rim
/// force, and the loop that drives the rim up to the command (its gains; the stepper writes the
/// loop's load at the commanded state itself, and the runout and ripple come from
/// [`DriveModel::excitation`] and [`DriveModel::ripple_force`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakedSheave {
    /// Reflected sheave mass per rope `m_s = J / (n R²)` \[kg\].
    pub m_s: f64,
    /// Sheave pitch radius `R` \[m\].
    pub radius: f64,
    /// Proportional gain of the loop before the command, per rope `K_p` [N·s/m].
    pub k_p: f64,
    /// Integral gain of the loop before the command, per rope `K_i` [N/m] (0: the rim is fixed by
    /// the departure at rest).
    pub k_i: f64,
}

/// What turns the sheave (see the module doc).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum DriveModel {
    /// The sheave follows the commanded motion exactly: no rim unknown.
    #[default]
    Rigid,
    /// The sheave and rotor on the PI speed loop: the rim displacement `w` is an unknown.
    SpeedLoop(PiDrive),
}

impl DriveModel {
    /// The PI speed-loop parameters, `None` for a rigid sheave (the calculation sheet's machine
    /// torque reads the sheave's reflected mass and radius; the emergency stop asks
    /// [`DriveModel::braked_sheave`]).
    pub fn speed_loop(&self) -> Option<&PiDrive> {
        match self {
            DriveModel::Rigid => None,
            DriveModel::SpeedLoop(d) => Some(d),
        }
    }

    /// What an emergency stop needs of the drive ([`BrakedSheave`]), or the error that forbids the
    /// stop: a rigid sheave has no inertia to brake and no rim unknown, so a stop on it is refused
    /// (the key `machine.inertia` and the rule) rather than run on a sheave that stops at once.
    pub fn braked_sheave(&self) -> Result<BrakedSheave, SimError> {
        match self {
            DriveModel::Rigid => Err(SimError::InvalidSystem(
                "machine.inertia: missing: an emergency stop brakes the sheave and rotor inertia on the rim; a rigid sheave has none (give [machine] inertia [kg m^2])"
                    .into(),
            )),
            DriveModel::SpeedLoop(d) => Ok(BrakedSheave {
                m_s: d.m_s,
                radius: d.radius,
                k_p: d.k_p,
                k_i: d.k_i,
            }),
        }
    }

    /// Whether the rim displacement `w` is an unknown (the coupled family of `2N + 1` unknowns is
    /// solved); `false`: the sides are independent one-span systems.
    pub fn has_rim(&self) -> bool {
        matches!(self, DriveModel::SpeedLoop(_))
    }

    /// The parameters checked ([`PiDrive::validate`]); a rigid sheave has none.
    pub fn validate(&self) -> Result<(), SimError> {
        match self {
            DriveModel::Rigid => Ok(()),
            DriveModel::SpeedLoop(d) => d.validate(),
        }
    }

    /// Departure-point excitation `δ, δ̇, δ̈` at the commanded travel `s` \[m\], speed [m/s] and
    /// acceleration [m/s²] ([`PiDrive::excitation`]; zero for a rigid sheave, which has no runout).
    #[inline(always)]
    pub fn excitation(&self, s: f64, sd: f64, sdd: f64) -> Excitation {
        match self {
            DriveModel::Rigid => Excitation::default(),
            DriveModel::SpeedLoop(d) => d.excitation(s, sd, sdd),
        }
    }

    /// Torque ripple as a rim force per rope \[N\] at travel `s` \[m\] ([`PiDrive::ripple_force`];
    /// zero for a rigid sheave).
    #[inline(always)]
    pub fn ripple_force(&self, s: f64) -> f64 {
        match self {
            DriveModel::Rigid => 0.0,
            DriveModel::SpeedLoop(d) => d.ripple_force(s),
        }
    }

    /// The sheave row of the coupled family into `co` ([`PiDrive::sheave_row`]). A rigid sheave has
    /// no rim unknown and writes nothing (the coupled family is assembled only where
    /// [`DriveModel::has_rim`]).
    #[inline(always)]
    pub fn sheave_row(
        &self,
        car: &RopeSystem,
        cst: SpanState,
        cwt: &RopeSystem,
        wst: SpanState,
        f_r: f64,
        co: &mut Coefficients,
    ) {
        if let DriveModel::SpeedLoop(d) = self {
            d.sheave_row(car, cst, cwt, wst, f_r, co);
        }
    }

    /// The drive of the frozen, undamped system of the Campbell diagram (model.md §8.9): the
    /// proportional gain `K_p` multiplies `ẇ`, a damper, and is dropped; the integral gain `K_i` is
    /// the loop spring from the rim to the commanded position and is kept.
    pub fn frozen(&self) -> DriveModel {
        match self {
            DriveModel::Rigid => DriveModel::Rigid,
            DriveModel::SpeedLoop(d) => DriveModel::SpeedLoop(PiDrive {
                k_p: 0.0,
                ..d.clone()
            }),
        }
    }

    /// Rigid-body modes the frozen coupled system has [-]: one for a free sheave (`K_i = 0`: both
    /// spans and the rim shift together with no strain), none on a loop spring.
    pub fn rigid_body_modes(&self) -> usize {
        match self {
            DriveModel::Rigid => 0,
            DriveModel::SpeedLoop(d) => usize::from(d.k_i == 0.0),
        }
    }

    /// The excitation lines at the sheave rotation frequency `rotation_hz` \[Hz\]: order 1 (the
    /// runout, `"eccentricity"`, or `"rotation"` where the model has none), then every positive
    /// torque-ripple order `k` once, at `k f_rot`.
    pub fn excitation_lines(&self, rotation_hz: f64) -> Vec<ExcitationLine> {
        let drive = self.speed_loop();
        let eccentric = drive.is_some_and(|d| d.eccentricity > 0.0);
        let mut excitations = vec![ExcitationLine {
            order: 1.0,
            source: if eccentric {
                "eccentricity"
            } else {
                "rotation"
            },
            frequency_hz: rotation_hz,
        }];
        if let Some(d) = drive {
            for r in &d.ripple {
                if !excitations.iter().any(|e| e.order == r.order) && r.order > 0.0 {
                    excitations.push(ExcitationLine {
                        order: r.order,
                        source: "ripple",
                        frequency_hz: r.order * rotation_hz,
                    });
                }
            }
        }
        excitations
    }

    /// The drive's name in `simulation.json`: `"rigid"` or `"coupled"`.
    pub fn kind(&self) -> &'static str {
        match self {
            DriveModel::Rigid => "rigid",
            DriveModel::SpeedLoop(_) => "coupled",
        }
    }

    /// The frozen two-span system in words (the Campbell diagram's model with the counterweight
    /// side).
    pub fn frozen_system(&self) -> &'static str {
        match self {
            DriveModel::Rigid => "both spans, rigid sheave",
            DriveModel::SpeedLoop(_) => "both spans and the sheave on its speed loop",
        }
    }

    /// How the drive enters the frozen system, in words (`None` for a rigid sheave, which does not).
    pub fn frozen_note(&self) -> Option<&'static str> {
        match self {
            DriveModel::Rigid => None,
            DriveModel::SpeedLoop(_) => Some(
                "the speed loop's integral gain is the loop spring, its proportional gain a damper that drops out",
            ),
        }
    }

    /// The model assumption of the drive, one sentence for the report.
    pub fn assumption(&self) -> &'static str {
        match self {
            DriveModel::Rigid => {
                "Rigid sheave whose surface follows the commanded jerk-limited profile exactly (no creep, slip or drive compliance)."
            }
            DriveModel::SpeedLoop(_) => {
                "Coupled drive (docs/model.md section 8): sheave + rotor inertia on an ideal PI speed loop with load and inertia feed-forward, sheave runout and torque-ripple harmonics; no current loop, torque saturation, creep or slip on the sheave, no machine-frame compliance."
            }
        }
    }

    /// The derived per-rope figures of the drive as `(name with unit, value)`: `m_s` \[kg\], `K_p`
    /// [N·s/m], `K_i` [N/m]; none for a rigid sheave.
    pub fn derived(&self) -> Vec<(&'static str, f64)> {
        match self {
            DriveModel::Rigid => Vec::new(),
            DriveModel::SpeedLoop(d) => vec![
                ("m_s_kg", d.m_s),
                ("K_p_n_s_per_m", d.k_p),
                ("K_i_n_per_m", d.k_i),
            ],
        }
    }
}
