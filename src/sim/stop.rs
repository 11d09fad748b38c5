//! The emergency stop on the coupled two-span model with the rim's motion as an unknown
//! (docs/model.md §11).
//!
//! During a trip the coupled model linearises in the rim displacement `w` beyond the command
//! (§8). A stop takes the rim metres away from the command, so here the spans follow the rim
//! itself: with `r` the rope paid out to the car side since the departure (per rope),
//! `l = l_0 + r`, `v = ṙ`, `a = r̈` on the car side and `l_w = l_w0 − r`, `v_w = −ṙ`, `a_w = −r̈` on
//! the counterweight side. The unknowns are `(q, r, p)` in the order of
//! [`Galerkin::coupled_family`]; its matrices at span accelerations `a = a_w = 0` are exactly the
//! system of §11.1 once the shared unknown is read as `r` (the commanded acceleration moves into
//! `r̈`), plus two small corrections applied here:
//!
//! - the products of the rim acceleration with the elastic displacement (`rho a B` in each span's
//!   `K`, `rho a β1ᵀ q` in the sheave row), `a · ∂K/∂a`, with `a` from the latest iterate of the step;
//! - the car damper acts on the car's motion relative to the rim, `c_car q̇_1` (the `r` column of the
//!   family's `c_car e eᵀ`, which would damp the rim's whole speed, is removed).
//!
//! The motor force on the sheave row is the speed loop with feed-forward and ripple of §8.3 until the
//! command, then nothing; from the command plus the brake delay, the Coulomb brake of §11.2 with the
//! instantaneous brake force `F(t)`, rising linearly from 0 to `F_b = T_b / (n R)` over the brake
//! rise (at once without one): sliding `F_m = −F(t) sign(ṙ)`; a step in which `ṙ` changes sign ends
//! with the rim held (`ṙ = r̈ = 0`, the `r` row replaced by `r̈ = 0`), and a held rim is released
//! with `F_m = F(t) sign(F_hold)` when the force `F_hold` that holding needs exceeds `F(t)`.
//!
//! Time integration: generalised-α in the Arnold–Brüls form of §4.1 on the `2N + 1` unknowns, dense
//! Gaussian elimination, two passes per step (the matrices at the predicted rim state, then at the
//! first solution's). Steps are uniform within the trip up to the command, within the brake delay
//! and within the brake rise, so that the command, the brake's onset and the end of its rise fall
//! on a step.
//!
//! The run ends at the first rope slip (the sheave-tension ratio above `e^(f α)` at the rim's speed,
//! supplied by the caller) or slack rope (a tension at the sheave or at the end mass of either span at
//! or below zero), since the model assumes neither, or when the car passes a terminal landing; otherwise [`StopRun::hold_time`] after the rim is
//! first held, or at [`StopInput::max_duration`] after the command.

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

use super::assembly::{
    car_tension, sheave_tension, span_coefficients, Excitation, Galerkin, Rim, SheaveSlot,
    SpanState, SPAN_SLOTS,
};
use super::drive::{BrakedSheave, DriveModel};
use super::{Coefficients, GenAlpha, Model, RopeSystem, SimError};
use super::{TravelDirection, G};
use crate::motion::Profile;

/// Time the rim is followed after it is first held \[s\] (docs/model.md §11.3).
pub const HOLD_TIME_S: f64 = 3.0;

/// Longest simulated time after the command when the rim is never held \[s\].
pub const MAX_STOP_DURATION_S: f64 = 30.0;

/// What a stop run needs besides the model.
pub struct StopInput<'a> {
    /// The coupled model (the counterweight side and a drive with a sheave to brake,
    /// [`DriveModel::braked_sheave`], required).
    pub model: &'a Model,
    /// The trip's commanded profile.
    pub profile: &'a Profile,
    /// The trip's direction.
    pub direction: TravelDirection,
    /// Number of hoist ropes `n` [-].
    pub ropes: f64,
    /// Total braking torque at the sheave shaft `T_b` \[N m\].
    pub brake_torque: f64,
    /// Stop command to the start of the brake torque's rise `t_d` \[s\].
    pub brake_delay: f64,
    /// Time over which the brake torque rises linearly from 0 to `T_b` after the delay `t_r` \[s\]
    /// (0: the full torque at once).
    pub brake_rise: f64,
    /// Time of the stop command from the departure `t_c` \[s\].
    pub t_command: f64,
    /// Galerkin modes per span `N` [-].
    pub modes: usize,
    /// Largest time step \[s\] (the steps are this or slightly shorter).
    pub time_step: f64,
    /// Generalised-α spectral radius at infinite frequency [-].
    pub rho_inf: f64,
    /// Time followed after the rim is first held \[s\].
    pub hold_time: f64,
    /// Longest time followed after the command \[s\].
    pub max_duration: f64,
    /// The traction limit `e^(f α)` at a rope speed [m/s] (EN 81-50 5.11.2.2.2 friction at that speed).
    pub traction_limit: &'a dyn Fn(f64) -> f64,
}

/// Why a stop run ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopEnd {
    /// The rim was held and followed for the hold time.
    Held,
    /// The rope slipped on the sheave (ratio above `e^(f α)`): the model ends there.
    Slip,
    /// A span went slack: the model ends there.
    Slack,
    /// The rim was not held within the longest duration.
    NotHeld,
    /// The car passed a terminal landing before the rim was held (the car-side span left
    /// `[l_top, l_top + H]`): the run ends there.
    Overtravel,
}

/// Which span went slack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The car side.
    Car,
    /// The counterweight side.
    Counterweight,
}

/// Time series of a stop run (one sample per step, the first at the departure).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StopSeries {
    /// Time from the departure \[s\].
    pub t: Vec<f64>,
    /// Rim travel in the trip's direction `±r` \[m\] (the commanded travel until the command).
    pub rim_travel: Vec<f64>,
    /// Rim speed in the trip's direction `±ṙ` [m/s].
    pub rim_speed: Vec<f64>,
    /// Car speed, z up [m/s].
    pub car_speed: Vec<f64>,
    /// Car acceleration `a_car`, z up [m/s²].
    pub car_accel: Vec<f64>,
    /// Car's elastic displacement relative to the departure point `q_1` (x down) \[m\].
    pub car_disp: Vec<f64>,
    /// Car-side rope force on the sheave, all ropes `T_car = n N_c(0)` \[N\].
    pub tension_car: Vec<f64>,
    /// Counterweight-side rope force on the sheave, all ropes `T_cwt = n N_w(0)` \[N\].
    pub tension_cwt: Vec<f64>,
    /// Car-side rope force at the car hitch, all ropes \[N\].
    pub tension_car_end: Vec<f64>,
    /// Counterweight-side rope force at the counterweight hitch, all ropes \[N\].
    pub tension_cwt_end: Vec<f64>,
    /// Traction ratio, larger over smaller sheave force [-].
    pub ratio: Vec<f64>,
    /// `e^(f α)` at the rim's speed [-].
    pub ratio_limit: Vec<f64>,
    /// Mechanical energy per rope \[J\]: kinetic (rim, both spans, end masses with the compensation
    /// they carry), gravity and tension device (depths below the sheave), strain ([`span_energy`]).
    pub energy: Vec<f64>,
}

/// Mechanical energy of one span per rope \[J\] (docs/model.md §11.3): span `st` (`l`, the rope's
/// speed `v` down the span), departure-point motion `exc`, elastic coordinates `q`, `q̇`. The rope's
/// velocity at `ξ` is `v + δ̇ + Σ φ_i q̇_i + (v / l) Σ (1 − ξ) φ_i' q_i` (the material derivative of
/// 8.2's field); the square of the last term (relative size `(v ε)² / v²`, 1e-6) is left out. The
/// end mass `m_e` (with the compensation it carries) is at depth `y = l + δ + q_1` under the weight
/// `m_e(y) g + F`, whose potential is `−g ∫ m_e dy − F y`; the rope's weight at depth `x + u`; the
/// strain energy `EA / (2 l) qᵀ S q`.
pub fn span_energy(
    g: &Galerkin,
    sys: &RopeSystem,
    st: SpanState,
    exc: Excitation,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    let n = g.n;
    let (l, v) = (st.l, st.v);
    let vp = v + exc.vel;
    let (mut bq, mut qaq, mut b1q, mut qbq, mut sq, mut bqpos) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for j in 0..n {
        bq += g.b_vec[j] * qd[j];
        b1q += g.beta1[j] * q[j];
        bqpos += g.b_vec[j] * q[j];
        for i in 0..n {
            qaq += qd[j] * g.a[j * n + i] * qd[i];
            qbq += qd[j] * g.b[j * n + i] * q[i];
            sq += q[j] * g.s[j * n + i] * q[i];
        }
    }
    let u2 = vp * vp + 2.0 * vp * bq + qaq + 2.0 * vp * (v / l) * b1q + 2.0 * (v / l) * qbq;
    let q1: f64 = g.e_vec.iter().zip(q).map(|(e, x)| e * x).sum();
    let q1d: f64 = g.e_vec.iter().zip(qd).map(|(e, x)| e * x).sum();
    let ue = vp + q1d;
    let y = l + exc.disp + q1;
    let l_ref = sys.l_pit + sys.l_top + sys.travel;
    let kinetic = 0.5 * sys.rho * l * u2 + 0.5 * sys.m_e(y) * ue * ue;
    let strain = 0.5 * sys.ea / l * sq;
    let rope_weight = -sys.rho * G * (0.5 * l * l + l * exc.disp + l * bqpos);
    let end_weight = -G * ((sys.m + sys.rho_c * l_ref) * y - 0.5 * sys.rho_c * y * y) - sys.f * y;
    kinetic + strain + rope_weight + end_weight
}

/// One simulated emergency stop.
#[derive(Debug, Clone, PartialEq)]
pub struct StopRun {
    /// Time series from the departure to the end of the run.
    pub series: StopSeries,
    /// Index of the command sample in the series [-].
    pub command_index: usize,
    /// Time of the command \[s\].
    pub t_command: f64,
    /// Time the rim was first held (zero crossing of its speed, interpolated in the step) \[s\].
    pub t_hold: Option<f64>,
    /// Why the run ended.
    pub end: StopEnd,
    /// Time of the first slip or slack \[s\].
    pub t_end_event: Option<f64>,
    /// The span that went slack.
    pub slack_side: Option<Side>,
    /// Upward speed of the mass on the slack span at that instant [m/s] (0 if it moved down).
    pub slack_speed: Option<f64>,
    /// Time followed after the hold \[s\].
    pub hold_time: f64,
    /// Brake force per rope at the rim `F_b = T_b / (n R)` \[N\].
    pub brake_force: f64,
    /// Work done by the brake on the rim per rope, `Σ F_b |Δr|` over the sliding steps \[J\].
    pub brake_work: f64,
    /// Rim stopping distance, command to hold (or to the end of the run) \[m\].
    pub rim_travel: f64,
    /// Number of steps [-].
    pub steps: usize,
    /// Uniform step within the brake delay and after \[s\].
    pub time_step: f64,
}

/// Motor/brake state of the sheave row.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Drum {
    /// Speed loop with feed-forward and ripple, commanded state `(r, ṙ, r̈, s)` \[m, m/s, m/s², m\].
    Driven { r: f64, rd: f64, rdd: f64, s: f64 },
    /// No torque on the sheave.
    Free,
    /// Brake sliding with this rim force per rope \[N\].
    Sliding(f64),
    /// Brake holding the rim.
    Held,
}

/// The system of one step: `M, C, K, f` (dense `dim × dim`).
struct Step {
    m: Vec<f64>,
    c: Vec<f64>,
    k: Vec<f64>,
    f: Vec<f64>,
}

struct Stepper<'a> {
    g: std::sync::Arc<Galerkin>,
    fam: super::Family,
    car: &'a RopeSystem,
    cwt: &'a RopeSystem,
    /// The drive (the runout, the ripple and the sheave row of the coupled family).
    drive: &'a DriveModel,
    /// What the stop needs of the drive: the sheave's mass, radius and loop gains.
    sheave: BrakedSheave,
    /// Sign of the car span's rate in the trip's direction (`+1` down, `−1` up).
    d: f64,
    l0: f64,
    lw0: f64,
    /// `∂K/∂a` (the rim acceleration's products with the elastic displacement).
    dk: Vec<f64>,
    dim: usize,
    ir: usize,
}

impl Stepper<'_> {
    fn spans(&self, r: f64, rd: f64) -> (SpanState, SpanState) {
        self.spans_at(r, rd, 0.0)
    }

    /// Car- and counterweight-side span states of the rim at travel `r` [m], speed `rd` [m/s] and
    /// acceleration `rdd` [m/s²]: the car span lengthens by `r`, the counterweight span shortens.
    fn spans_at(&self, r: f64, rd: f64, rdd: f64) -> (SpanState, SpanState) {
        (
            SpanState {
                l: self.l0 + r,
                v: rd,
                a: rdd,
            },
            SpanState {
                l: self.lw0 - r,
                v: -rd,
                a: -rdd,
            },
        )
    }

    /// Eccentricity excitation at the rim's actual travel.
    fn excitation(&self, r: f64, rd: f64, rdd: f64) -> Excitation {
        self.drive.excitation(self.d * r, self.d * rd, self.d * rdd)
    }

    fn assemble(&self, r: f64, rd: f64, rdd: f64, drum: Drum) -> Step {
        let (cst, wst) = self.spans(r, rd);
        let exc = self.excitation(r, rd, rdd);
        let mut co = Coefficients::default();
        coefficients(self.car, cst, self.cwt, wst, self.drive, exc, &mut co);
        let (kp, ki, load) = match drum {
            Drum::Driven { r, rd, rdd, s } => {
                // Feed-forward of §8.3 at the commanded state, loop error against the command.
                let (ccmd, wcmd) = self.spans_at(r, rd, rdd);
                let sh = &self.sheave;
                let ff = sh.m_s * rdd - super::assembly::quasi_static_load(self.car, ccmd)
                    + super::assembly::quasi_static_load(self.cwt, wcmd);
                let fr = self.drive.ripple_force(s);
                (sh.k_p, sh.k_i, ff + sh.k_p * rd + sh.k_i * r + fr)
            }
            Drum::Free | Drum::Held => (0.0, 0.0, 0.0),
            Drum::Sliding(f) => (0.0, 0.0, f),
        };
        co.0[SheaveSlot::Mass as usize] = self.sheave.m_s;
        co.0[SheaveSlot::Damp as usize] = kp;
        co.0[SheaveSlot::Stiff as usize] = ki;
        co.0[SheaveSlot::Load as usize] = load;
        let a = self.fam.assemble(&co);
        let (dim, ir) = (self.dim, self.ir);
        let mut st = Step {
            m: a.m,
            c: a.c,
            k: a.k,
            f: a.f,
        };
        // The car damper on the car's motion relative to the rim only.
        st.c[ir] -= self.car.c_car;
        st.c[ir * dim + ir] -= self.car.c_car;
        for (k, d) in st.k.iter_mut().zip(&self.dk) {
            *k += rdd * d;
        }
        st
    }
}

/// Dense Gaussian elimination with partial pivoting, `mat` destroyed, `rhs` becomes the solution;
/// `false` for a vanishing pivot.
pub(crate) fn solve_dense(n: usize, mat: &mut [f64], rhs: &mut [f64]) -> bool {
    let scale = mat.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if mat[r * n + col].abs() > mat[piv * n + col].abs() {
                piv = r;
            }
        }
        let p = mat[piv * n + col];
        if !p.is_finite() || p.abs() <= scale * 1e-14 {
            return false;
        }
        if piv != col {
            for c in 0..n {
                mat.swap(piv * n + c, col * n + c);
            }
            rhs.swap(piv, col);
        }
        for r in col + 1..n {
            let m = mat[r * n + col] / p;
            if m != 0.0 {
                for c in col..n {
                    mat[r * n + c] -= m * mat[col * n + c];
                }
                rhs[r] -= m * rhs[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = rhs[col];
        for c in col + 1..n {
            s -= mat[col * n + c] * rhs[c];
        }
        rhs[col] = s / mat[col * n + col];
    }
    true
}

/// Generalised-α state `(x, ẋ, ẍ, α_acc)`.
#[derive(Clone)]
struct State {
    x: Vec<f64>,
    xd: Vec<f64>,
    xdd: Vec<f64>,
    acc: Vec<f64>,
}

/// The per-rope figures at one instant: sheave and end tensions of both sides \[N\], car velocity
/// and acceleration z up [m/s, m/s²], counterweight velocity z up [m/s].
struct Instant {
    tc: f64,
    tw: f64,
    tc_end: f64,
    tw_end: f64,
    car_v: f64,
    car_a: f64,
    cwt_v: f64,
}

/// The generalised-α constants of a run: `α_m`, `α_f`, `γ`, `β` and `(1 − α_f) / (1 − α_m)` [-].
#[derive(Clone, Copy)]
struct Scheme {
    am: f64,
    af: f64,
    gamma: f64,
    beta: f64,
    cfac: f64,
}

/// The time grid of a stop run: uniform steps `h_cmd` up to the command (`n_cmd` of them), `h_stop`
/// within the brake delay (`n_delay`) and after the rise, `h_rise` within the rise (`n_rise`, 0
/// without one) \[s\].
#[derive(Clone, Copy)]
struct Grid {
    h_cmd: f64,
    n_cmd: usize,
    h_stop: f64,
    n_delay: usize,
    h_rise: f64,
    n_rise: usize,
    rise: f64,
}

impl Grid {
    fn new(input: &StopInput) -> Self {
        let h_cmd = input.t_command / (input.t_command / input.time_step).ceil();
        let h_stop = if input.brake_delay > 0.0 {
            input.brake_delay / (input.brake_delay / input.time_step).ceil()
        } else {
            input.time_step
        };
        let n_cmd = (input.t_command / h_cmd).round() as usize;
        let n_delay = (input.brake_delay / h_stop).round() as usize;
        // The rise in uniform steps of at most the time step, so that its end falls on a step.
        let rise = input.brake_rise;
        let n_rise = if rise > 0.0 {
            (rise / input.time_step).ceil() as usize
        } else {
            0
        };
        let h_rise = if n_rise > 0 {
            rise / n_rise as f64
        } else {
            h_stop
        };
        Grid {
            h_cmd,
            n_cmd,
            h_stop,
            n_delay,
            h_rise,
            n_rise,
            rise,
        }
    }

    /// Time of the end of stop step `k` (`k ≥ 1` after the command `t_command`) and that step's
    /// length \[s\]: the delay in steps of `h_stop`, the rise in steps of `h_rise`, then `h_stop`.
    fn step_end(&self, t_command: f64, k: usize) -> (f64, f64) {
        let t_onset = t_command + self.n_delay as f64 * self.h_stop;
        if self.n_rise == 0 || k <= self.n_delay {
            (t_command + k as f64 * self.h_stop, self.h_stop)
        } else if k <= self.n_delay + self.n_rise {
            (
                t_onset + (k - self.n_delay) as f64 * self.h_rise,
                self.h_rise,
            )
        } else {
            (
                t_onset + self.rise + (k - self.n_delay - self.n_rise) as f64 * self.h_stop,
                self.h_stop,
            )
        }
    }

    /// Brake force per rope at the rim at `t` \[N\] for the full force `brake_force`: linear from 0
    /// at the onset to `brake_force` over the rise (the full force at once without one).
    fn force_at(&self, t_command: f64, brake_force: f64, t: f64) -> f64 {
        let t_onset = t_command + self.n_delay as f64 * self.h_stop;
        if self.rise > 0.0 {
            brake_force * ((t - t_onset) / self.rise).clamp(0.0, 1.0)
        } else {
            brake_force
        }
    }
}

/// The coupled family's coefficients of the two sides at `cst`, `wst` (departure points excited by
/// `exc`) with the drive's sheave row ([`DriveModel::sheave_row`], no ripple); the stepper
/// replaces the sheave row's gains and load by the drum's.
fn coefficients(
    car: &RopeSystem,
    cst: SpanState,
    cwt: &RopeSystem,
    wst: SpanState,
    drive: &DriveModel,
    exc: Excitation,
    co: &mut Coefficients,
) {
    span_coefficients(car, cst, exc, 0, co);
    span_coefficients(cwt, wst, exc, SPAN_SLOTS, co);
    drive.sheave_row(car, cst, cwt, wst, 0.0, co);
}

/// The model's sides and the drive of a stop run, or the error that forbids one; the input's
/// settings checked (key, value with unit, rule).
fn check_input<'a>(
    input: &StopInput<'a>,
) -> Result<(&'a RopeSystem, BrakedSheave, GenAlpha), SimError> {
    let model = input.model;
    let cwt = model.cwt.as_ref().ok_or_else(|| {
        SimError::InvalidSystem(
            "counterweight: missing: an emergency stop is simulated on the coupled two-span model (add a [counterweight] table)"
                .into(),
        )
    })?;
    let sheave = model.drive.braked_sheave()?;
    model.car.validate()?;
    cwt.validate()?;
    let gen = GenAlpha::chung_hulbert(input.rho_inf).ok_or_else(|| {
        SimError::InvalidSettings(format!("rho_inf = {}: must be in [0, 1]", input.rho_inf))
    })?;
    if !(1..=super::MAX_MODES).contains(&input.modes) {
        return Err(SimError::InvalidSettings(format!(
            "modes = {}: must be between 1 and {}",
            input.modes,
            super::MAX_MODES
        )));
    }
    let checks = [
        ("time_step", input.time_step, "s"),
        ("brake_torque", input.brake_torque, "N m"),
        ("ropes", input.ropes, "-"),
    ];
    for (k, v, u) in checks {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::InvalidSettings(format!(
                "{k} = {v} {u}: must be positive and finite"
            )));
        }
    }
    let flight = input.profile.flight_time();
    if !(input.t_command > 0.0 && input.t_command < flight) {
        return Err(SimError::InvalidSettings(format!(
            "stop command at {} s: must lie inside the trip (0 to {flight} s)",
            input.t_command
        )));
    }
    for (k, v) in [
        ("brake_delay", input.brake_delay),
        ("brake_rise", input.brake_rise),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(SimError::InvalidSettings(format!(
                "{k} = {v} s: must be non-negative and finite"
            )));
        }
    }
    Ok((cwt, sheave, gen))
}

/// The stepper of a stop run: the spans of the trip's direction at the departure, the coupled
/// family and `∂K/∂a`.
fn stepper<'a>(input: &StopInput<'a>, cwt: &'a RopeSystem, sheave: BrakedSheave) -> Stepper<'a> {
    let car = &input.model.car;
    let drive = &input.model.drive;
    let d = match input.direction {
        TravelDirection::Down => 1.0,
        TravelDirection::Up => -1.0,
    };
    let (l0, lw0) = match input.direction {
        TravelDirection::Up => (car.l_bottom(), cwt.l_top),
        TravelDirection::Down => (car.l_top, cwt.l_bottom()),
    };
    let g = super::ModeCache::new().get(input.modes);
    let fam = g.coupled_family();
    let n = input.modes;
    // ∂K/∂a: K at span accelerations (1, −1) minus K at (0, 0), same spans and speeds.
    let dk = {
        let k_at = |a: f64| {
            let mut co = Coefficients::default();
            let cst = SpanState { l: l0, v: 0.0, a };
            let wst = SpanState {
                l: lw0,
                v: 0.0,
                a: -a,
            };
            coefficients(car, cst, cwt, wst, drive, Excitation::default(), &mut co);
            fam.assemble(&co).k
        };
        let (k1, k0) = (k_at(1.0), k_at(0.0));
        k1.iter().zip(&k0).map(|(a, b)| a - b).collect::<Vec<_>>()
    };
    Stepper {
        g,
        fam,
        car,
        cwt,
        drive,
        sheave,
        d,
        l0,
        lw0,
        dk,
        dim: 2 * n + 1,
        ir: n,
    }
}

/// Static equilibrium at the departure: `K x = f` with the loop holding `r = 0`.
fn static_state(sp: &Stepper) -> Result<State, SimError> {
    let (dim, ir) = (sp.dim, sp.ir);
    let mut state = State {
        x: vec![0.0; dim],
        xd: vec![0.0; dim],
        xdd: vec![0.0; dim],
        acc: vec![0.0; dim],
    };
    let st = sp.assemble(
        0.0,
        0.0,
        0.0,
        Drum::Driven {
            r: 0.0,
            rd: 0.0,
            rdd: 0.0,
            s: 0.0,
        },
    );
    let mut k = st.k.clone();
    let mut f = st.f.clone();
    // Without a loop spring the static rim is fixed by the departure: r = 0.
    if sp.sheave.k_i == 0.0 {
        for c in 0..dim {
            k[ir * dim + c] = 0.0;
        }
        k[ir * dim + ir] = 1.0;
        f[ir] = 0.0;
    }
    if !solve_dense(dim, &mut k, &mut f) {
        return Err(SimError::NonFinite {
            t: 0.0,
            quantity: "static equilibrium",
        });
    }
    state.x = f;
    Ok(state)
}

/// The per-rope figures of `s`.
fn instant(sp: &Stepper, s: &State) -> Instant {
    let (n, ir) = (sp.g.n, sp.ir);
    let (r, rd, rdd) = (s.x[ir], s.xd[ir], s.xdd[ir]);
    let exc = sp.excitation(r, rd, rdd);
    let (cst, wst) = sp.spans_at(r, rd, rdd);
    let rim = Rim::default();
    let (q, qd, qdd) = (&s.x[..n], &s.xd[..n], &s.xdd[..n]);
    let (p, pd, pdd) = (&s.x[n + 1..], &s.xd[n + 1..], &s.xdd[n + 1..]);
    Instant {
        tc: sheave_tension(&sp.g, sp.car, cst, exc, rim, q, qd, qdd),
        tw: sheave_tension(&sp.g, sp.cwt, wst, exc, rim, p, pd, pdd),
        tc_end: car_tension(sp.car, cst, exc, rim, qd, qdd),
        tw_end: car_tension(sp.cwt, wst, exc, rim, pd, pdd),
        car_v: -(rd + exc.vel + qd[0]),
        car_a: -(rdd + exc.acc + qdd[0]),
        cwt_v: rd - exc.vel - pd[0],
    }
}

/// Append the sample of `s` at `t` to `series` (all ropes, in the trip's sense); its per-rope
/// figures.
fn record(input: &StopInput, sp: &Stepper, t: f64, s: &State, series: &mut StopSeries) -> Instant {
    let (n, ir, d, nr) = (sp.g.n, sp.ir, sp.d, input.ropes);
    let i = instant(sp, s);
    let speed = s.xd[ir].abs();
    let (tc, tw) = (nr * i.tc, nr * i.tw);
    series.t.push(t);
    series.rim_travel.push(d * s.x[ir]);
    series.rim_speed.push(d * s.xd[ir]);
    series.car_speed.push(i.car_v);
    series.car_accel.push(i.car_a);
    series.car_disp.push(s.x[0]);
    series.tension_car.push(tc);
    series.tension_cwt.push(tw);
    series.tension_car_end.push(nr * i.tc_end);
    series.tension_cwt_end.push(nr * i.tw_end);
    series.ratio.push(if tc > 0.0 && tw > 0.0 {
        tc.max(tw) / tc.min(tw)
    } else {
        f64::INFINITY
    });
    series.ratio_limit.push((input.traction_limit)(speed));
    let (cst, wst) = sp.spans(s.x[ir], s.xd[ir]);
    let exc = sp.excitation(s.x[ir], s.xd[ir], s.xdd[ir]);
    series.energy.push(
        0.5 * sp.sheave.m_s * s.xd[ir] * s.xd[ir]
            + span_energy(&sp.g, sp.car, cst, exc, &s.x[..n], &s.xd[..n])
            + span_energy(&sp.g, sp.cwt, wst, exc, &s.x[n + 1..], &s.xd[n + 1..]),
    );
    i
}

/// One generalised-α step of length `h` from `s` with the sheave row in `drum`; `held` replaces the
/// rim row by `r̈ = 0`. The new state and the force the brake must supply to hold the rim there
/// (the rim row's residual without `F_m`); `None` for a singular or non-finite step.
fn alpha_step(
    sp: &Stepper,
    sc: Scheme,
    s: &State,
    h: f64,
    drum: Drum,
    held: bool,
) -> Option<(State, f64)> {
    let (dim, ir) = (sp.dim, sp.ir);
    let (am, af, gamma, beta, cfac) = (sc.am, sc.af, sc.gamma, sc.beta, sc.cfac);
    let mut xs = vec![0.0; dim];
    let mut xds = vec![0.0; dim];
    for i in 0..dim {
        let corr = (af * s.xdd[i] - am * s.acc[i]) / (1.0 - am);
        xs[i] = s.x[i] + h * s.xd[i] + h * h * (0.5 - beta) * s.acc[i] + h * h * beta * corr;
        xds[i] = s.xd[i] + h * (1.0 - gamma) * s.acc[i] + h * gamma * corr;
    }
    let (mut r, mut rd, mut rdd) = (xs[ir], xds[ir], s.xdd[ir]);
    let mut out = None;
    for _pass in 0..2 {
        let st = sp.assemble(r, rd, rdd, drum);
        let mut j = vec![0.0; dim * dim];
        for k in 0..dim * dim {
            j[k] = st.m[k] + h * gamma * cfac * st.c[k] + h * h * beta * cfac * st.k[k];
        }
        let mut rhs = st.f.clone();
        for row in 0..dim {
            let mut acc = 0.0;
            for c in 0..dim {
                acc += st.c[row * dim + c] * xds[c] + st.k[row * dim + c] * xs[c];
            }
            rhs[row] -= acc;
        }
        if held {
            for c in 0..dim {
                j[ir * dim + c] = 0.0;
            }
            j[ir * dim + ir] = 1.0;
            rhs[ir] = 0.0;
        }
        if !solve_dense(dim, &mut j, &mut rhs) {
            return None;
        }
        let xdd1 = rhs;
        let mut n1 = State {
            x: vec![0.0; dim],
            xd: vec![0.0; dim],
            xdd: xdd1.clone(),
            acc: vec![0.0; dim],
        };
        for i in 0..dim {
            n1.x[i] = xs[i] + h * h * beta * cfac * xdd1[i];
            n1.xd[i] = xds[i] + h * gamma * cfac * xdd1[i];
            n1.acc[i] = ((1.0 - af) * xdd1[i] + af * s.xdd[i] - am * s.acc[i]) / (1.0 - am);
        }
        // Force the brake must supply to hold (the rim row's residual without F_m).
        let mut hold = -st.f[ir];
        for c in 0..dim {
            hold += st.m[ir * dim + c] * n1.xdd[c]
                + st.c[ir * dim + c] * n1.xd[c]
                + st.k[ir * dim + c] * n1.x[c];
        }
        r = n1.x[ir];
        rd = n1.xd[ir];
        rdd = n1.xdd[ir];
        out = Some((n1, hold));
    }
    out.filter(|(s, _)| s.x.iter().chain(&s.xd).all(|v| v.is_finite()))
}

/// The brake and its hold over one stop step.
struct Brake {
    /// The brake holds the rim.
    held: bool,
    /// Time the rim was first held \[s\].
    t_hold: Option<f64>,
    /// Rim travel at that instant \[m\].
    r_hold: Option<f64>,
    /// Work of the brake per rope so far \[J\].
    work: f64,
}

impl Brake {
    /// One stop step of length `h` ending at `tn` from `state`: the free sheave before the onset
    /// (`braking` false), else the Coulomb brake at the force `f_now` of the step's end (`f_prev`
    /// at its start, for the work): held while the holding force stays within `f_now`, released in
    /// the holding sense otherwise, sliding against the rim's speed, and held at a step whose rim
    /// speed changes sign. The new state, or `None` for a failed step.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        sp: &Stepper,
        k: Scheme,
        state: &State,
        tn: f64,
        h: f64,
        braking: bool,
        f_prev: f64,
        f_now: f64,
    ) -> Option<State> {
        let ir = sp.ir;
        let rd0 = state.xd[ir];
        let (mut s1, _) = if !braking {
            alpha_step(sp, k, state, h, Drum::Free, false)?
        } else if self.held {
            let (mut s1, hold) = alpha_step(sp, k, state, h, Drum::Held, true)?;
            if hold.abs() <= f_now {
                // Held exactly: the elimination leaves the rim's rates at rounding level
                // (1e-18 m/s), which a later release step would read as a sign change.
                s1.x[ir] = state.x[ir];
                s1.xd[ir] = 0.0;
                s1.xdd[ir] = 0.0;
                s1.acc[ir] = 0.0;
                (s1, hold)
            } else {
                self.held = false;
                alpha_step(sp, k, state, h, Drum::Sliding(f_now * hold.signum()), false)?
            }
        } else {
            let u = if rd0 != 0.0 { rd0.signum() } else { 1.0 };
            alpha_step(sp, k, state, h, Drum::Sliding(-f_now * u), false)?
        };
        if braking && !self.held {
            // The step's mean force (the trapezoidal rule's impulse over a step of the rise).
            self.work += 0.5 * (f_prev + f_now) * (s1.x[ir] - state.x[ir]).abs();
            let rd1 = s1.xd[ir];
            // Speed through zero (or a release that did not move): the brake holds.
            if rd0 != 0.0 && rd1 * rd0 <= 0.0 || rd0 == 0.0 && rd1 == 0.0 {
                let frac = if rd0 != rd1 { rd0 / (rd0 - rd1) } else { 1.0 };
                if self.t_hold.is_none() {
                    self.t_hold = Some(tn - h + frac.clamp(0.0, 1.0) * h);
                    self.r_hold = Some(s1.x[ir]);
                }
                self.held = true;
                s1.xd[ir] = 0.0;
                s1.xdd[ir] = 0.0;
                s1.acc[ir] = 0.0;
            }
        }
        Some(s1)
    }
}

/// Why the run ends after the sample `i` at `tn` (the series' last), if it does: a slack span (the
/// side and the upward speed of its mass), the car past a terminal landing, a slip, or the hold
/// followed for the hold time (or, past the longest duration after the command at `t_command`, not
/// held).
#[allow(clippy::too_many_arguments)]
fn end_of_run(
    input: &StopInput,
    t_command: f64,
    sp: &Stepper,
    state: &State,
    i: &Instant,
    series: &StopSeries,
    tn: f64,
    brake: &Brake,
) -> Option<(StopEnd, Option<(Side, f64)>)> {
    let last = series.ratio.len() - 1;
    if i.tc <= 0.0 || i.tc_end <= 0.0 || i.tw <= 0.0 || i.tw_end <= 0.0 {
        let car_side = i.tc <= 0.0 || i.tc_end <= 0.0;
        let side = if car_side {
            Side::Car
        } else {
            Side::Counterweight
        };
        let up = if car_side { i.car_v } else { i.cwt_v };
        return Some((StopEnd::Slack, Some((side, up.max(0.0)))));
    }
    let l_now = sp.l0 + state.x[sp.ir];
    if l_now < sp.car.l_top || l_now > sp.car.l_bottom() {
        return Some((StopEnd::Overtravel, None));
    }
    if series.ratio[last] > series.ratio_limit[last] {
        return Some((StopEnd::Slip, None));
    }
    if let Some(th) = brake.t_hold {
        if tn >= th + input.hold_time {
            let end = if brake.held {
                StopEnd::Held
            } else {
                StopEnd::NotHeld
            };
            return Some((end, None));
        }
    }
    (tn >= t_command + input.max_duration).then_some((StopEnd::NotHeld, None))
}

/// Simulate one emergency stop (docs/model.md §11): the trip from the departure under the speed loop,
/// the command at `input.t_command`, the free sheave for the brake delay, then the Coulomb brake with
/// its torque rising over `input.brake_rise`.
pub fn simulate_stop(input: &StopInput) -> Result<StopRun, SimError> {
    let (cwt, sheave, gen) = check_input(input)?;
    let sp = stepper(input, cwt, sheave);
    let (d, ir) = (sp.d, sp.ir);
    let brake_force = input.brake_torque / (input.ropes * sheave.radius);
    let mut state = static_state(&sp)?;
    let scheme = Scheme {
        am: gen.alpha_m,
        af: gen.alpha_f,
        gamma: gen.gamma,
        beta: gen.beta,
        cfac: (1.0 - gen.alpha_f) / (1.0 - gen.alpha_m),
    };
    let grid = Grid::new(input);
    let mut series = StopSeries::default();
    record(input, &sp, 0.0, &state, &mut series);
    let nonfinite = |t: f64| SimError::NonFinite {
        t,
        quantity: "emergency stop state",
    };

    // The trip up to the command, on the speed loop.
    let mut t = 0.0;
    for k in 1..=grid.n_cmd {
        let tn = k as f64 * grid.h_cmd;
        let kin = input.profile.state(tn);
        let drum = Drum::Driven {
            r: d * kin.s,
            rd: d * kin.v,
            rdd: d * kin.a,
            s: kin.s,
        };
        let (s1, _) = alpha_step(&sp, scheme, &state, grid.h_cmd, drum, false)
            .ok_or_else(|| nonfinite(tn))?;
        state = s1;
        t = tn;
        record(input, &sp, t, &state, &mut series);
    }
    let command_index = series.t.len() - 1;
    let t_command = t;
    let r_command = state.x[ir];
    let mut steps = grid.n_cmd;

    // The stop.
    let mut brake = Brake {
        held: false,
        t_hold: None,
        r_hold: None,
        work: 0.0,
    };
    let mut t_prev = t_command;
    let mut k = 0usize;
    let (end, t_event, slack) = loop {
        k += 1;
        let (tn, h) = grid.step_end(t_command, k);
        let f_now = grid.force_at(t_command, brake_force, tn);
        let f_prev = grid.force_at(t_command, brake_force, t_prev);
        t_prev = tn;
        let braking = k > grid.n_delay;
        state = brake
            .step(&sp, scheme, &state, tn, h, braking, f_prev, f_now)
            .ok_or_else(|| nonfinite(tn))?;
        steps += 1;
        let i = record(input, &sp, tn, &state, &mut series);
        if let Some((end, slack)) =
            end_of_run(input, t_command, &sp, &state, &i, &series, tn, &brake)
        {
            let event = matches!(end, StopEnd::Slack | StopEnd::Overtravel | StopEnd::Slip);
            break (end, event.then_some(tn), slack);
        }
    };
    let rim_travel = (brake.r_hold.unwrap_or(state.x[ir]) - r_command).abs();
    Ok(StopRun {
        series,
        command_index,
        t_command,
        t_hold: brake.t_hold,
        end,
        t_end_event: t_event,
        slack_side: slack.map(|(s, _)| s),
        slack_speed: slack.map(|(_, u)| u),
        hold_time: input.hold_time,
        brake_force,
        brake_work: brake.work,
        rim_travel,
        steps,
        time_step: grid.h_stop,
    })
}

/// The instant the car passes `position` \[m\] above the bottom landing on a trip of `profile` in
/// `direction` (bisection on the monotone travel) \[s\]; `None` outside the travel.
pub fn passing_time(profile: &Profile, direction: TravelDirection, position: f64) -> Option<f64> {
    let h = profile.travel();
    let s_target = match direction {
        TravelDirection::Up => position,
        TravelDirection::Down => h - position,
    };
    if !(s_target > 0.0 && s_target < h) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, profile.flight_time());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if profile.state(mid).s < s_target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The lowest and highest car positions above the bottom landing at which a trip of `profile` is at
/// rated speed (the cruise phase's ends) \[m\]; `None` without a cruise phase.
pub fn cruise_positions(profile: &Profile, direction: TravelDirection) -> Option<[f64; 2]> {
    let ph = profile.phases()[3];
    if ph.duration <= 0.0 {
        return None;
    }
    let (s0, s1) = (
        profile.state(ph.start).s,
        profile.state(ph.start + ph.duration).s,
    );
    let h = profile.travel();
    Some(match direction {
        TravelDirection::Up => [s0, s1],
        TravelDirection::Down => [h - s1, h - s0],
    })
}

/// Ballistic rise `u² / (2 g)` of a mass leaving its slack rope at upward speed `u` [m/s] \[m\] (an
/// estimate, docs/model.md §11.3).
pub fn jump_height(up_speed: f64) -> f64 {
    let u = up_speed.max(0.0);
    u * u / (2.0 * G)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_solve_matches_a_hand_solved_system() {
        // 2x + y = 5, x + 3y = 10 → x = 1, y = 3 (by hand).
        let mut m = vec![2.0, 1.0, 1.0, 3.0];
        let mut r = vec![5.0, 10.0];
        assert!(solve_dense(2, &mut m, &mut r));
        assert!((r[0] - 1.0).abs() < 1e-12 && (r[1] - 3.0).abs() < 1e-12);
        let mut s = vec![1.0, 2.0, 2.0, 4.0];
        let mut r = vec![1.0, 2.0];
        assert!(!solve_dense(2, &mut s, &mut r), "singular");
    }

    #[test]
    fn jump_is_the_ballistic_rise() {
        // u²/(2g) at 6 m/s: 36 / 19.62 = 1.8349 m (closed form).
        assert!((jump_height(6.0) - 36.0 / (2.0 * G)).abs() < 1e-12);
        assert_eq!(jump_height(-1.0), 0.0);
    }
}

/// The verdict figures of one stop (the `emergency_stop` entries of `simulation.json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StopResult {
    /// `<direction>-<load fraction>-z<position>`, e.g. `down-1.25-z20.0`.
    pub label: String,
    /// Trip direction.
    pub direction: TravelDirection,
    /// Fraction of the rated load [-].
    pub load_fraction: f64,
    /// Car position above the bottom landing at the command \[m\].
    pub position_m: f64,
    /// Time of the command from the departure \[s\].
    pub t_command_s: f64,
    /// Time the rim was first held \[s\] (`None`: not held before the run ended).
    pub t_hold_s: Option<f64>,
    /// Rim travel from the command to the hold (or to the end of the run) \[m\].
    pub rim_travel_m: f64,
    /// Car travel from the command to the hold (or to the end of the run) \[m\].
    pub car_travel_m: f64,
    /// Largest car retardation after the command [m/s²].
    pub peak_car_deceleration_mps2: f64,
    /// Smallest car-side rope force (sheave or car end, all ropes) after the command \[N\].
    pub min_tension_car_n: f64,
    /// Smallest counterweight-side rope force (sheave or counterweight end, all ropes) after the
    /// command \[N\].
    pub min_tension_cwt_n: f64,
    /// Largest rope force on the sheave (either side, all ropes) after the command \[N\].
    pub max_tension_n: f64,
    /// Largest sheave-tension ratio after the command [-].
    pub max_traction_ratio: f64,
    /// `e^(f α)` at the instant the ratio came closest to it [-].
    pub e_f_alpha_at_worst: f64,
    /// `1 − ratio / e^(f α)` at that instant [-] (negative: slip).
    pub traction_margin: f64,
    /// The rope slipped on the sheave (the run ends there).
    pub slip: bool,
    /// A span went slack (the run ends there).
    pub slack: bool,
    /// Estimated ballistic rise of the mass on the slack span, `u² / (2 g)` \[m\].
    pub jump_m: Option<f64>,
    /// The brake held the rim to the end of the run.
    pub held: bool,
    /// Held, and within every stop limit that applies.
    pub pass: bool,
    /// Why the run ended.
    pub end: StopEnd,
}
