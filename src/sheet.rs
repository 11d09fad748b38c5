//! The calculation sheet of one installation: the figures every lift calculation carries besides the
//! rope safety factor and the traction ratios. Counterweight mass, static rope forces on both sides
//! of the traction sheave, shaft load, sheave speed, static and peak torque and power, and the
//! specific pressure of the ropes in the grooves. Physics layer: it takes the traction check's input
//! ([`TractionInput`]) and simulated responses ([`Response`]) and formats nothing.
//!
//! **Static rope forces** are those of [`TractionInput::static_forces`] (the traction check's own
//! force model, docs/model.md §8.1), with the car at rest at the bottom (`z = 0`) and the top
//! (`z = H`) landing, empty and with the rated load, the counterweight hanging. Forces are for the
//! whole rope set \[N\].
//!
//! **Shaft load** (rope forces only: the sheave's and the rotor's own weight are not included) is
//! the resultant of the two rope forces on the traction sheave. For a rope leaving the sheave
//! tangentially on each side of a wrap angle `α` the two directions enclose `π − α`, so
//!
//! ```text
//! F_shaft = sqrt(T_car² + T_cwt² − 2 T_car T_cwt cos α)      (= T_car + T_cwt at α = 180°)
//! ```
//!
//! **Torque at the sheave rim** is `M = R (T_car − T_cwt)`, positive in the sense that lifts the car,
//! `R = D_t / 2`. From simulated trips, `M(t) = R n (N_car(t) − N_cwt(t)) + J a(t) / R`: the simulated
//! sheave tensions per rope times the rope count, plus the inertia of the sheave and rotor `J`
//! accelerated at the commanded rim acceleration `a(t)` where the coupled drive is simulated (its
//! speed-loop correction `ẅ` is left out); with a rigid sheave the machine inertia is not modelled
//! and the rope term alone is given. Power `P = M ω = M v / R` with the commanded car speed `v`
//! (positive: motoring, negative: regenerating).
//!
//! **Specific pressure of the ropes in the grooves** (informative): the classical formulas of
//! EN 81-1 (9.3 of the 1985 edition; informative in the 1998 edition), with `T` the
//! static force of the car-side ropes, car at the bottom landing with the rated load, `n` ropes of
//! diameter `d` on a sheave of pitch diameter `D_t`:
//!
//! ```text
//! U and undercut U groove   p = T / (n d D_t) · 8 cos(β/2) / (π − β − sin β)     (β = 0 without undercut)
//! V groove                  p = T / (n d D_t) · 4.5 / sin(γ/2)
//! limit                     p ≤ (12.5 + 4 v_c) / (1 + v_c)   [N/mm²], v_c the rope speed [m/s]
//! ```
//!
//! EN 81-20/50 no longer prescribe the limit (the fatigue-based `S_f` of EN 81-50 5.12 replaced it);
//! rope makers still ask for it. An unhardened V groove with an undercut is taken at the larger of its
//! V value and its undercut value (hoistopt's choice, on the safe side: worn in, the rope bears on the
//! undercut's edges). Sources: the limit and its load case (car with the rated load at the lowest
//! floor, `v_c` the rope speed) as quoted from EN 81-1 in "Rope-Specific Pressure", Elevator World
//! (elevatorworld.com/article/rope-specific-pressure); the groove formulas as printed in the classical
//! lift-engineering texts on EN 81-1 (e.g. Janovský, *Elevator Mechanical Design*), no public
//! transcription of them having been found to cite; tests/reference/sheet.rs checks them against
//! hand calculations.

use crate::sim::Response;
use crate::traction::{Condition, Groove, TractionInput};
use serde::Serialize;
use std::f64::consts::PI;

/// Speed term of the groove-pressure limit `(12.5 + 4 v_c) / (1 + v_c)`: 12.5 N/mm² at rest [N/mm²].
pub const GROOVE_PRESSURE_AT_REST_MPA: f64 = 12.5;
/// Asymptote of the groove-pressure limit at high rope speed [N/mm²].
pub const GROOVE_PRESSURE_AT_SPEED_MPA: f64 = 4.0;
/// Relative difference below which two shaft loads tie (rounding) [-].
const TIE_REL: f64 = 1e-9;
/// Factor of the V-groove pressure `4.5 / sin(γ/2)` [-].
const V_GROOVE_PRESSURE_FACTOR: f64 = 4.5;
/// Factor of the U-groove pressure `8 cos(β/2) / (π − β − sin β)` [-].
const U_GROOVE_PRESSURE_FACTOR: f64 = 8.0;

/// `p / (T / (n d D_t))` of a semi-circular groove with undercut angle `β` \[rad\] (`β = 0`: plain U
/// groove, `8 / π`) [-].
pub fn u_groove_pressure_factor(undercut_angle: f64) -> f64 {
    let b = undercut_angle;
    U_GROOVE_PRESSURE_FACTOR * (b / 2.0).cos() / (PI - b - b.sin())
}

/// `p / (T / (n d D_t))` of a V groove of angle `γ` \[rad\] [-].
pub fn v_groove_pressure_factor(v_angle: f64) -> f64 {
    V_GROOVE_PRESSURE_FACTOR / (v_angle / 2.0).sin()
}

/// The groove-pressure factor of a groove [-] and the formula used, in words.
pub fn groove_pressure_factor(groove: &Groove) -> (f64, &'static str) {
    match *groove {
        Groove::U { .. } => (u_groove_pressure_factor(0.0), "U groove: 8 / π"),
        Groove::UUndercut { angle_deg, .. } => (
            u_groove_pressure_factor(angle_deg.to_radians()),
            "undercut U groove: 8 cos(β/2) / (π − β − sin β)",
        ),
        Groove::V {
            angle_deg,
            hardened,
            undercut_angle_deg,
        } => {
            let v = v_groove_pressure_factor(angle_deg.to_radians());
            match (hardened, undercut_angle_deg) {
                (false, Some(b)) => {
                    let u = u_groove_pressure_factor(b.to_radians());
                    if u > v {
                        (u, "unhardened V groove with undercut, at its undercut: 8 cos(β/2) / (π − β − sin β)")
                    } else {
                        (
                            v,
                            "unhardened V groove with undercut, at its V: 4.5 / sin(γ/2)",
                        )
                    }
                }
                _ => (v, "V groove: 4.5 / sin(γ/2)"),
            }
        }
    }
}

/// Specific pressure of the ropes in the grooves \[Pa\]: `T / (n d D_t)` times the groove factor, with
/// `T` the force of all `n` car-side ropes \[N\], rope diameter `d` \[m\], sheave pitch diameter
/// `D_t` \[m\].
pub fn groove_pressure(groove: &Groove, t: f64, n: u32, d: f64, sheave_diameter: f64) -> f64 {
    t / (n as f64 * d * sheave_diameter) * groove_pressure_factor(groove).0
}

/// The classical limit of the groove pressure `(12.5 + 4 v_c) / (1 + v_c)` \[Pa\] at rope speed `v_c`
/// [m/s] (the formula is in N/mm² with `v_c` in m/s).
pub fn groove_pressure_limit(rope_speed: f64) -> f64 {
    let v = rope_speed;
    (GROOVE_PRESSURE_AT_REST_MPA + GROOVE_PRESSURE_AT_SPEED_MPA * v) / (1.0 + v) * 1e6
}

/// Resultant of two rope forces \[N\] leaving a sheave on both sides of the wrap angle `α` \[rad\]:
/// `sqrt(T1² + T2² − 2 T1 T2 cos α)`.
pub fn shaft_load(t1: f64, t2: f64, wrap_angle: f64) -> f64 {
    (t1 * t1 + t2 * t2 - 2.0 * t1 * t2 * wrap_angle.cos())
        .max(0.0)
        .sqrt()
}

/// A figure at the four static states: car at the bottom and the top landing, empty and with the
/// rated load (unit in the field's name).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Landings {
    /// Car at the bottom landing, empty.
    pub bottom_empty: f64,
    /// Car at the bottom landing with the rated load.
    pub bottom_rated: f64,
    /// Car at the top landing, empty.
    pub top_empty: f64,
    /// Car at the top landing with the rated load.
    pub top_rated: f64,
}

impl Landings {
    /// The four states as (name, car height \[m\] for a travel `h` \[m\], load fraction [-]).
    fn states(h: f64) -> [(&'static str, f64, f64); 4] {
        [
            ("car at the bottom landing, empty", 0.0, 0.0),
            ("car at the bottom landing, rated load", 0.0, 1.0),
            ("car at the top landing, empty", h, 0.0),
            ("car at the top landing, rated load", h, 1.0),
        ]
    }

    fn from_fn(mut f: impl FnMut(f64, f64) -> f64, h: f64) -> Landings {
        let [a, b, c, d] = Landings::states(h).map(|(_, z, q)| f(z, q));
        Landings {
            bottom_empty: a,
            bottom_rated: b,
            top_empty: c,
            top_rated: d,
        }
    }

    /// The four values in the order of [`Landings::states`].
    fn values(&self) -> [f64; 4] {
        [
            self.bottom_empty,
            self.bottom_rated,
            self.top_empty,
            self.top_rated,
        ]
    }

    /// The largest value and its state's name.
    fn max_with_state(&self) -> (f64, &'static str) {
        let names = Landings::states(0.0).map(|s| s.0);
        self.values()
            .into_iter()
            .zip(names)
            .fold((f64::NEG_INFINITY, ""), |b, (v, n)| {
                if v > b.0 * (1.0 + TIE_REL) || b.1.is_empty() {
                    (v, n)
                } else {
                    b
                }
            })
    }
}

/// The shaft load of the traction sheave (rope forces only) \[N\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShaftLoad {
    /// At the four static states \[N\].
    #[serde(rename = "static")]
    pub static_n: Landings,
    /// Largest over the static states and the EN 81-50 5.11 loading (125 % of the rated load) and
    /// emergency-braking conditions at every evaluated car position \[N\].
    pub worst: f64,
    /// Where `worst` occurs.
    pub worst_condition: String,
    /// Largest over every simulated instant \[N\], when simulated with the counterweight side.
    pub simulated_max: Option<f64>,
    /// Case of `simulated_max`.
    pub simulated_case: Option<String>,
}

/// Simulated trips of one design, with their case labels.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// Case label.
    pub label: &'a str,
    /// The simulated response.
    pub response: &'a Response,
}

/// The calculation sheet of one design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sheet {
    /// Counterweight mass `M_cwt` \[kg\].
    pub counterweight_mass_kg: f64,
    /// Force of all car-side ropes at the sheave, at rest \[N\].
    pub static_tension_car_n: Landings,
    /// Force of all counterweight-side ropes at the sheave, at rest \[N\].
    pub static_tension_cwt_n: Landings,
    /// Shaft load of the traction sheave \[N\].
    pub shaft_load_n: ShaftLoad,
    /// Sheave speed at the rated speed `60 r v / (π D_t)` [r/min].
    pub sheave_speed_rpm: f64,
    /// Largest static unbalance at the sheave rim `R |T_car − T_cwt|` over the four static states
    /// \[N·m\].
    pub static_torque_nm: f64,
    /// State of `static_torque_nm`.
    pub static_torque_state: String,
    /// Static unbalance at the sheave rim `R (T_car − T_cwt)` at each static state, positive when the
    /// car side is the heavier \[N·m\].
    pub static_unbalance_nm: Landings,
    /// Largest |rim torque| over the simulated trips \[N·m\] (module docs), when simulated with the
    /// counterweight side.
    pub peak_torque_nm: Option<f64>,
    /// Case of `peak_torque_nm`.
    pub peak_torque_case: Option<String>,
    /// Largest |rim power| over the simulated trips \[kW\].
    pub peak_power_kw: Option<f64>,
    /// Case of `peak_power_kw`.
    pub peak_power_case: Option<String>,
    /// Whether the peak power is `motoring` or `regenerating`.
    pub peak_power_mode: Option<String>,
    /// What the peak torque and power include.
    pub peak_basis: Option<String>,
    /// `T` of the groove pressure: static force of the car-side ropes, car at the bottom landing with
    /// the rated load \[N\].
    pub groove_force_n: f64,
    /// Specific pressure of the ropes in the grooves [N/mm² = MPa] (informative, module docs).
    pub groove_pressure_mpa: f64,
    /// The groove formula used.
    pub groove_pressure_formula: String,
    /// `(12.5 + 4 v_c) / (1 + v_c)` at the rope speed [N/mm² = MPa] (EN 81-1:1998 9.3, informative).
    pub groove_pressure_limit_mpa: f64,
    /// `groove_pressure_mpa <= groove_pressure_limit_mpa`.
    pub groove_pressure_pass: bool,
}

/// What the sheet needs besides the traction input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SheetInput<'a> {
    /// The traction check's input of the design (masses, ropes, spans, groove, wrap, speed).
    pub traction: &'a TractionInput,
    /// Rope diameter `d` \[m\].
    pub rope_diameter: f64,
    /// Traction-sheave pitch diameter `D_t` \[m\].
    pub sheave_diameter: f64,
    /// `T` of the groove pressure \[N\] (the rope-safety module's static force, times the rope count).
    pub groove_force: f64,
}

/// The calculation sheet of a design from its static forces and, where given, its simulated trips.
pub fn sheet(input: &SheetInput, runs: &[Run]) -> Sheet {
    let t = input.traction;
    let h = t.travel;
    let r_sheave = input.sheave_diameter / 2.0;
    let alpha = t.wrap_angle;
    let car = Landings::from_fn(|z, q| t.static_forces(q, z).t_car, h);
    let cwt = Landings::from_fn(|z, q| t.static_forces(q, z).t_cwt, h);
    let shaft_static = Landings::from_fn(
        |z, q| {
            let f = t.static_forces(q, z);
            shaft_load(f.t_car, f.t_cwt, alpha)
        },
        h,
    );
    let unbalance = Landings::from_fn(
        |z, q| {
            let f = t.static_forces(q, z);
            r_sheave * (f.t_car - f.t_cwt)
        },
        h,
    );
    let magnitude = Landings::from_fn(
        |z, q| {
            let f = t.static_forces(q, z);
            r_sheave * (f.t_car - f.t_cwt).abs()
        },
        h,
    );
    let (static_torque, torque_state) = magnitude.max_with_state();

    // Worst static shaft load: the static states and the loading and braking conditions.
    let (mut worst, mut worst_condition) = {
        let (v, s) = shaft_static.max_with_state();
        (v, s.to_string())
    };
    for c in [
        Condition::Loading,
        Condition::BrakingLoadedDown,
        Condition::BrakingEmptyUp,
    ] {
        for z in t.heights() {
            let f = t.forces(c, z);
            let s = shaft_load(f.t_car, f.t_cwt, alpha);
            // Another state replaces the one found first only when larger by more than rounding
            // (with full compensation every car position ties).
            if s > worst * (1.0 + TIE_REL) {
                worst = s;
                let what = match c {
                    Condition::Loading => "car loading with 125 % of the rated load",
                    Condition::BrakingLoadedDown => {
                        "emergency braking of the loaded car going down"
                    }
                    _ => "emergency braking of the empty car going up",
                };
                let at = if z == 0.0 {
                    "car at the bottom landing".to_string()
                } else if z == h {
                    "car at the top landing".to_string()
                } else {
                    format!("car {z:.1} m above the bottom landing")
                };
                worst_condition = format!("EN 81-50 5.11 {what}, {at}");
            }
        }
    }

    let sim = simulated(runs, t.rope_count, r_sheave, alpha);
    let rope_speed = t.rope_speed();
    let (factor, formula) = groove_pressure_factor(&t.groove);
    let p = input.groove_force
        / (t.rope_count as f64 * input.rope_diameter * input.sheave_diameter)
        * factor;
    let p_lim = groove_pressure_limit(rope_speed);
    Sheet {
        counterweight_mass_kg: t.counterweight_mass,
        static_tension_car_n: car,
        static_tension_cwt_n: cwt,
        shaft_load_n: ShaftLoad {
            static_n: shaft_static,
            worst,
            worst_condition,
            simulated_max: sim.as_ref().map(|s| s.shaft.0),
            simulated_case: sim.as_ref().map(|s| s.shaft.1.clone()),
        },
        sheave_speed_rpm: 60.0 * rope_speed / (PI * input.sheave_diameter),
        static_torque_nm: static_torque,
        static_torque_state: torque_state.to_string(),
        static_unbalance_nm: unbalance,
        peak_torque_nm: sim.as_ref().map(|s| s.torque.0),
        peak_torque_case: sim.as_ref().map(|s| s.torque.1.clone()),
        peak_power_kw: sim.as_ref().map(|s| s.power.0 * 1e-3),
        peak_power_case: sim.as_ref().map(|s| s.power.1.clone()),
        peak_power_mode: sim.as_ref().map(|s| {
            if s.power_sign >= 0.0 {
                "motoring".to_string()
            } else {
                "regenerating".to_string()
            }
        }),
        peak_basis: sim.as_ref().map(|s| s.basis.to_string()),
        groove_force_n: input.groove_force,
        groove_pressure_mpa: p * 1e-6,
        groove_pressure_formula: formula.to_string(),
        groove_pressure_limit_mpa: p_lim * 1e-6,
        groove_pressure_pass: p <= p_lim,
    }
}

/// Peaks of the simulated trips: (value, case) of the shaft load \[N\], |torque| \[N·m\], |power|
/// \[W\], the sign of the peak power and what the torque includes.
struct Simulated {
    shaft: (f64, String),
    torque: (f64, String),
    power: (f64, String),
    power_sign: f64,
    basis: &'static str,
}

/// Rope term plus inertia: with the coupled drive.
const BASIS_COUPLED: &str = "rope-force difference at the sheave times the pitch radius, plus the sheave and rotor inertia J at the commanded rim acceleration (coupled drive)";
/// Rope term only: rigid sheave.
const BASIS_RIGID: &str = "rope-force difference at the sheave times the pitch radius only (rigid sheave: the machine inertia is not modelled)";

fn simulated(runs: &[Run], rope_count: u32, radius: f64, alpha: f64) -> Option<Simulated> {
    let n = rope_count as f64;
    let mut out: Option<Simulated> = None;
    for run in runs {
        let s = &run.response.series;
        if s.tension_cwt.len() != s.tension_sheave.len() || s.tension_cwt.is_empty() {
            continue;
        }
        // J a / R = m_s n R a with the reflected sheave mass per rope m_s = J / (n R²).
        let inertia = run
            .response
            .drive
            .speed_loop()
            .map(|d| d.m_s * n * d.radius);
        let o = out.get_or_insert_with(|| Simulated {
            shaft: (f64::NEG_INFINITY, String::new()),
            torque: (f64::NEG_INFINITY, String::new()),
            power: (f64::NEG_INFINITY, String::new()),
            power_sign: 1.0,
            basis: if inertia.is_some() {
                BASIS_COUPLED
            } else {
                BASIS_RIGID
            },
        });
        for i in 0..s.len() {
            let (tc, tw) = (n * s.tension_sheave[i], n * s.tension_cwt[i]);
            let shaft = shaft_load(tc, tw, alpha);
            if shaft > o.shaft.0 {
                o.shaft = (shaft, run.label.to_string());
            }
            let m = radius * (tc - tw) + inertia.map_or(0.0, |k| k * s.accel_cmd[i]);
            if m.abs() > o.torque.0 {
                o.torque = (m.abs(), run.label.to_string());
            }
            let p = m * s.velocity[i] / radius;
            if p.abs() > o.power.0 {
                o.power = (p.abs(), run.label.to_string());
                o.power_sign = p.signum();
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_u_factor_is_eight_over_pi() {
        // β = 0: 8 cos 0 / (π − 0 − sin 0) = 8 / π (closed form).
        assert!((u_groove_pressure_factor(0.0) - 8.0 / PI).abs() < 1e-15);
    }

    #[test]
    fn shaft_load_adds_at_half_a_turn_and_is_the_difference_at_none() {
        // α = π: the ropes hang parallel, the forces add; α → 0: they pull opposite ways.
        assert!((shaft_load(3.0, 2.0, PI) - 5.0).abs() < 1e-12);
        assert!((shaft_load(3.0, 2.0, 0.0) - 1.0).abs() < 1e-12);
        // α = π/2: at right angles, sqrt(9 + 4).
        assert!((shaft_load(3.0, 2.0, PI / 2.0) - 13f64.sqrt()).abs() < 1e-12);
    }
}
