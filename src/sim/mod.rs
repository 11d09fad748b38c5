//! Longitudinal vibration of the variable-length hoist ropes, the car, the counterweight and the
//! traction drive (docs/model.md; seed paper "Modeling and parameters analysis of longitudinal
//! vibration of high-velocity elevator hoisting system").
//!
//! # Equation, coordinates, assumptions
//!
//! One rope of `n` carries `1/n` of the car (the per-rope system [`RopeSystem`], docs/model.md §1). `x`
//! points **down** from the sheave departure point (`x = 0`) to the car hitch (`x = l(t)`). Up trip
//! `l = l_top + H − s(t)`, down trip `l = l_top + s(t)`, `v = dl/dt`, `a = dv/dt` (x down). With
//! `N = EA (u_x + eta Du_x/Dt)`:
//!
//! ```text
//! rope:   rho (a + D²u/Dt²) = ∂N/∂x + rho g            (0 < x < l)
//! sheave: u = w + δ                                    (x = 0; w = δ = 0 for a rigid sheave)
//! car:    m_e (a + D²u/Dt²) = m_e g + F − N − c_car Du/Dt   (x = l)
//! ```
//!
//! Galerkin on `ξ = x / l` with `φ_1 = ξ`, `φ_{k+1} = sin(kπξ)` ([`basis`]) gives
//! `M q̈ + C q̇ + K q = f` with `M, C, K, f` scalar-weighted sums of constant arrays ([`assembly`],
//! the only place the equations are written), integrated once. Three models
//! ([`Model`], docs/model.md §8):
//!
//! - the car side alone with a rigid sheave (§§1–7);
//! - with a counterweight, its span as a second, independent system (`l_w = l_w0 − d s`, the same
//!   rope, end mass `m_w = M_cwt / n`, no damper), so both sheave tensions and their ratio exist;
//! - with a machine, the coupled drive (§8.4): the rim displacement `w` on a PI speed loop
//!   (`K_i = M_tot ω_b²`, `K_p = 2 ζ_b M_tot ω_b`) with load and inertia feed-forward, sheave inertia
//!   `m_s = J / (n R²)`, eccentricity `δ = e sin(s/R + φ_e)` moving both departure points, torque
//!   ripple `F_r`; one system of `2N + 1` unknowns.
//!
//! Each side's compensation pull is half the tension device's (it hangs in the loop). Time stepping
//! is generalised-α ([`integrator`], which documents the α convention: Chung–Hulbert parameters from
//! `rho_inf`, default [`DEFAULT_RHO_INF`], in the Arnold–Brüls form for time-varying matrices) with a
//! step that follows the spans ([`step`]) and one LU per step ([`linalg`]: threshold partial pivoting, inside the sparsity
//! envelope). The initial state is each side's static equilibrium, `q̇ = 0`, `w = ẇ = 0`; the trip
//! is followed by `tail` seconds at rest.
//!
//! # Outputs (docs/model.md §5, §8.6, z up)
//!
//! `a_car = −(a + ẅ + δ̈ + q̈_1)`, `a_vib = −(ẅ + δ̈ + q̈_1)`,
//! `δ_qs = [(m_e (g − a) + F) l + rho (g − a) l²/2] / EA`, `d_dyn = −(w + δ + q_1 − δ_qs)`. The
//! tensions at the sheave of both sides use the equilibrium form of §8.5 ([`assembly::sheave_tension`],
//! exact in statics; the series slope `EA u_x(0)` would be 2.5 % of `rho g l` low at `N = 8`), the
//! car-end tension the car condition. The rope is reported slack ([`Summary::slack`]) when a tension
//! at either end of either side drops below zero at any step.
//!
//! # Automatic step rule (applied by the assessment's `simulate`)
//!
//! The assessment's `simulate` keeps the requested modes (`N = 8` changes no peak by more than 0.01 % against
//! `N = 16..24` on spans 3–500 m) but may shorten the step ([`effective_settings`]): the first mode
//! at the shortest span `l_top` has the highest first-mode frequency `ω_1` of the trip, and the
//! generalised-α phase drift `ω_1³ h² T_ring / 12` over the time `T_ring` the vibration rings (the whole
//! trip if undamped, `3 / (ζ_1 ω_1)` if damped) is bounded by [`PHASE_TOL_RAD`]; at least
//! [`STEPS_PER_PERIOD`] steps per first period. Measured against converged runs (`N = 24`,
//! `h = 1.25e-4 s`): with a rope loss time of 3 ms the default `N = 8, h = 0.002 s` is within 0.25 % on
//! the peak vibration acceleration and the `d_dyn` history for spans 3–500 m and 6–10 m/s, and the rule
//! leaves the step alone; undamped up trips need the shorter step (seed: 8.7 % history error at 0.002 s).
//! On *undamped* up trips with long travel (≈ 500 m) the higher rope modes, excited at the bottom and
//! pumped by the shortening span, dominate the peak car acceleration near the top at hundreds of
//! hertz: when the rope barely damps the second mode (`ζ_2 < LIGHT_DAMPING_ZETA`) the rule also puts
//! [`SECOND_MODE_STEPS_PER_PERIOD`] steps in its period at `l_top` (500 m, 10 m/s: 4.2 % → 0.2 % against
//! the converged lumped-mass model).
//! Where this rule shortens the step, that `simulate` lets the step follow the spans instead
//! ([`step_schedule`]: the same limits per window of at most 0.5 s at the window's shortest span, the
//! phase budget shared over the trip; module [`step`]).
//! [`simulate_system`] and [`simulate_model`] use the settings exactly as given (for tests and
//! benchmarks).

// Index loops mirror the matrix formulas (j: row / weighting function, i: column / trial function).
#![allow(clippy::needless_range_loop)]

pub mod assembly;
pub mod basis;
pub mod drive;
pub mod input;
pub mod integrator;
pub mod linalg;
pub mod modes;
pub mod step;
pub mod stop;
pub mod trip;

pub use assembly::{modal_frequencies, Excitation, Galerkin, ModeCache, Rim, SpanState};
pub use drive::{DriveModel, PiDrive, RippleForce};
pub use input::{ModelSettings, TravelDirection};
pub use integrator::{
    AdvanceError, Assembled, Coefficients, Family, GenAlpha, Kernel, Solver, StepFailure,
};
pub use modes::{campbell, frozen_frequencies, Campbell, Crossing, ExcitationLine};
pub use step::{
    effective_model_settings, effective_settings, step_schedule, StepBlock, StepSchedule,
    StepSegment, LIGHT_DAMPING_ZETA, MIN_STEP_FRACTION, PHASE_TOL_RAD, RING_DECAYS,
    SECOND_MODE_STEPS_PER_PERIOD, STEPS_PER_PERIOD, STEP_WINDOW_S,
};
pub use trip::{run_model, run_trip, Model, ProfileCursor, StepView};

use crate::consts::G;
use crate::motion::{Kinematics, MotionError, Profile};
use trip::opposite;

/// Default spectral radius at infinite frequency of the generalised-α scheme [-].
pub const DEFAULT_RHO_INF: f64 = 0.9;

/// Highest supported number of Galerkin modes per span [-] (the problem file's limit).
pub const MAX_MODES: usize = 32;

// The coupled family (two spans and the sheave: 2 MAX_MODES + 1 unknowns) must fit the
// integrator's kernels.
const _: () = assert!(2 * MAX_MODES < integrator::MAX_DIM);

/// Per-rope physical parameters of model.md §1 (every car-side quantity divided by the rope count).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RopeSystem {
    /// Suspended car mass per rope `m` = (cabin + frame + load) / n \[kg\].
    pub m: f64,
    /// Rope linear density `rho` [kg/m].
    pub rho: f64,
    /// Rope axial stiffness `EA` \[N\].
    pub ea: f64,
    /// Kelvin–Voigt loss time `eta` \[s\].
    pub eta: f64,
    /// Compensation linear density per hoist rope `rho_c = mass_ratio · rho` [kg/m].
    pub rho_c: f64,
    /// Travel `H` \[m\].
    pub travel: f64,
    /// Unstretched span sheave → car with the car at the top landing `l_top` \[m\].
    pub l_top: f64,
    /// Compensation rope hanging below the car with the car at the bottom landing `l_pit` \[m\].
    pub l_pit: f64,
    /// Tension-device pull per rope `F` \[N\].
    pub f: f64,
    /// Car damper per rope `c_car` [N·s/m].
    pub c_car: f64,
}

impl RopeSystem {
    /// The counterweight side of `car` (model.md §8.1): end mass `m_w = M_cwt / n` \[kg\], the same
    /// rope and compensation, span `l_wtop` with the counterweight at its top, the other half of the
    /// compensation pull, no damper.
    pub fn counterweight_side(&self, m_w: f64, l_wtop: f64) -> RopeSystem {
        RopeSystem {
            m: m_w,
            l_top: l_wtop,
            c_car: 0.0,
            ..self.clone()
        }
    }

    /// Effective car mass per rope `m_e = m + rho_c (l_pit + l_top + H − l)` at span `l` \[m\], in \[kg\].
    pub fn m_e(&self, l: f64) -> f64 {
        self.m + self.rho_c * (self.l_pit + self.l_top + self.travel - l)
    }

    /// Longest span `l_top + H` (car at the bottom landing) \[m\].
    pub fn l_bottom(&self) -> f64 {
        self.l_top + self.travel
    }

    /// Check that every parameter is finite and physically possible.
    pub fn validate(&self) -> Result<(), SimError> {
        let pos = [
            ("m", self.m),
            ("rho", self.rho),
            ("ea", self.ea),
            ("travel", self.travel),
            ("l_top", self.l_top),
        ];
        let nonneg = [
            ("eta", self.eta),
            ("rho_c", self.rho_c),
            ("l_pit", self.l_pit),
            ("f", self.f),
            ("c_car", self.c_car),
        ];
        for (name, x) in pos {
            if !(x.is_finite() && x > 0.0) {
                return Err(SimError::InvalidSystem(format!(
                    "{name} = {x}: must be positive and finite"
                )));
            }
        }
        for (name, x) in nonneg {
            if !(x.is_finite() && x >= 0.0) {
                return Err(SimError::InvalidSystem(format!(
                    "{name} = {x}: must be non-negative and finite"
                )));
            }
        }
        Ok(())
    }

    /// Span kinematics (x down, model.md §2) from the commanded travel kinematics of a trip.
    pub fn span_state(&self, k: &Kinematics, direction: TravelDirection) -> SpanState {
        match direction {
            TravelDirection::Up => SpanState {
                l: self.l_top + self.travel - k.s,
                v: -k.v,
                a: -k.a,
            },
            TravelDirection::Down => SpanState {
                l: self.l_top + k.s,
                v: k.v,
                a: k.a,
            },
        }
    }

    /// Quasi-static stretch `δ_qs = [(m_e (g − a) + F) l + rho (g − a) l²/2] / EA` \[m\] (model.md §5).
    pub fn quasi_static_stretch(&self, st: SpanState) -> f64 {
        let SpanState { l, a, .. } = st;
        ((self.m_e(l) * (G - a) + self.f) * l + self.rho * (G - a) * l * l / 2.0) / self.ea
    }
}

/// One span with a rigid sheave: the family of model.md §4 ([`Galerkin::single_family`]) and its
/// [`Solver`], driven by span states (for tests, benchmarks and diagnostics; [`run_trip`] drives the
/// solver directly).
#[derive(Debug, Clone)]
pub struct Integrator {
    sys: RopeSystem,
    g: Galerkin,
    solver: Solver,
    buf: Vec<Coefficients>,
}

impl Integrator {
    /// A new integrator at `q = q̇ = q̈ = 0`, `n` modes, step `h > 0` \[s\].
    ///
    /// # Panics
    /// If `n` is not in `1 ..= MAX_MODES` (callers validate `model.modes` first).
    pub fn new(sys: &RopeSystem, n: usize, h: f64, p: GenAlpha) -> Integrator {
        assert!(
            (1..=MAX_MODES).contains(&n),
            "modes = {n}: the integrator supports 1 to {MAX_MODES}"
        );
        let g = Galerkin::new(n);
        let solver = Solver::new(g.single_family(), h, p);
        Integrator {
            sys: sys.clone(),
            g,
            solver,
            buf: Vec::new(),
        }
    }

    fn coeffs(&self, st: SpanState) -> Coefficients {
        let mut co = Coefficients::default();
        assembly::span_coefficients(&self.sys, st, Excitation::default(), 0, &mut co);
        co
    }

    /// The kernel variant in use.
    pub fn kernel(&self) -> Kernel {
        self.solver.kernel()
    }

    /// Select the kernel variant; `false` (and no change) if the CPU does not support it.
    pub fn set_kernel(&mut self, k: Kernel) -> bool {
        self.solver.set_kernel(k)
    }

    /// Number of modes `N`.
    pub fn modes(&self) -> usize {
        self.g.n
    }

    /// The constant Galerkin arrays.
    pub fn galerkin(&self) -> &Galerkin {
        &self.g
    }

    /// The per-rope system.
    pub fn system(&self) -> &RopeSystem {
        &self.sys
    }

    /// The solver.
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// Generalised coordinates `q` \[m\] (`q_1` is the car's elastic displacement, x down).
    pub fn q(&self) -> &[f64] {
        self.solver.q()
    }

    /// `q̇` [m/s].
    pub fn qd(&self) -> &[f64] {
        self.solver.qd()
    }

    /// `q̈` [m/s²].
    pub fn qdd(&self) -> &[f64] {
        self.solver.qdd()
    }

    /// Static equilibrium at span state `st` (model.md §4 initial state).
    pub fn set_static(&mut self, st: SpanState) -> Result<(), StepFailure> {
        let co = self.coeffs(st);
        self.solver.set_static(&co)
    }

    /// Set `q`, `q̇` at span state `st` with the consistent `q̈`.
    pub fn set_state(&mut self, st: SpanState, q: &[f64], qd: &[f64]) -> Result<(), StepFailure> {
        let co = self.coeffs(st);
        self.solver.set_state(&co, q, qd)
    }

    /// Advance one step to span state `st`.
    pub fn step(&mut self, st: SpanState) -> Result<(), StepFailure> {
        let co = self.coeffs(st);
        self.solver.step(&co)
    }

    /// Advance one step per span state ([`Solver::advance`]).
    pub fn advance<E>(
        &mut self,
        sts: &[SpanState],
        after: impl FnMut(usize, &Solver) -> Result<(), E>,
    ) -> Result<(), AdvanceError<E>> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        buf.extend(sts.iter().map(|&st| self.coeffs(st)));
        let r = self.solver.advance(&buf, after);
        self.buf = buf;
        r
    }

    /// Rope tension at the sheave per rope \[N\] at span state `st`, by the equilibrium form of
    /// model.md §8.5 ([`assembly::sheave_tension`]).
    pub fn sheave_tension(&self, st: SpanState) -> f64 {
        let s = &self.solver;
        assembly::sheave_tension(
            &self.g,
            &self.sys,
            st,
            Excitation::default(),
            assembly::Rim::default(),
            s.q(),
            s.qd(),
            s.qdd(),
        )
    }

    /// Rope tension at the car per rope \[N\] from the car condition of model.md §3.
    pub fn car_tension(&self, st: SpanState) -> f64 {
        let s = &self.solver;
        assembly::car_tension(
            &self.sys,
            st,
            Excitation::default(),
            assembly::Rim::default(),
            s.qd(),
            s.qdd(),
        )
    }
}

/// Time series of one simulated case, sampled every step (index 0 is the initial static state).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Series {
    /// Time from departure `t` \[s\].
    pub t: Vec<f64>,
    /// Commanded travel from the start landing `s` \[m\].
    pub travel: Vec<f64>,
    /// Unstretched span sheave → car `l` \[m\].
    pub span: Vec<f64>,
    /// Commanded car velocity, z up [m/s].
    pub velocity: Vec<f64>,
    /// Commanded car acceleration `a_cmd = −a`, z up [m/s²].
    pub accel_cmd: Vec<f64>,
    /// Car acceleration `a_car = −(a + q̈_1)`, z up [m/s²].
    pub car_accel: Vec<f64>,
    /// Car vibration acceleration `a_vib = −q̈_1`, z up [m/s²].
    pub car_accel_vib: Vec<f64>,
    /// Dynamic displacement `d_dyn = −(q_1 − δ_qs)`, z up \[m\].
    pub disp_dyn: Vec<f64>,
    /// Rope tension at the sheave `N(0, t)` per rope, car side, equilibrium form of model.md §8.5
    /// \[N\].
    pub tension_sheave: Vec<f64>,
    /// Rim displacement beyond the command `w` (rope paid out to the car side) \[m\]; empty with a
    /// rigid sheave.
    pub rim_disp: Vec<f64>,
    /// Counterweight-side rope tension at the sheave `N_w(0, t)` per rope \[N\]; empty without a
    /// counterweight.
    pub tension_cwt: Vec<f64>,
    /// Traction ratio: the larger over the smaller of the two sheave tensions [-] (infinite if the
    /// smaller is not positive); empty without a counterweight.
    pub traction_ratio: Vec<f64>,
}

impl Series {
    /// Empty series with room for exactly `len` samples (filled by `push` in the step loop, which then
    /// never reallocates).
    fn with_capacity(len: usize) -> Series {
        let z = || Vec::with_capacity(len);
        Series {
            t: z(),
            travel: z(),
            span: z(),
            velocity: z(),
            accel_cmd: z(),
            car_accel: z(),
            car_accel_vib: z(),
            disp_dyn: z(),
            tension_sheave: z(),
            rim_disp: Vec::new(),
            tension_cwt: Vec::new(),
            traction_ratio: Vec::new(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Summary figures of one case.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// Flight time of the profile `T` \[s\] (the tail is not included).
    pub flight_time: f64,
    /// Peak |car vibration acceleration| [m/s²].
    pub peak_accel_vib: f64,
    /// Peak |dynamic displacement| \[m\].
    pub peak_disp_dyn: f64,
    /// Maximum rope tension at the sheave per rope \[N\].
    pub max_tension: f64,
    /// Minimum rope tension at the sheave per rope \[N\].
    pub min_tension: f64,
    /// Minimum rope tension at the car per rope \[N\].
    pub min_car_tension: f64,
    /// The rope went slack (sheave or car-end tension below zero) at some step.
    pub slack: bool,
    /// Number of time steps taken [-].
    pub steps: usize,
    /// Smallest time step of the trip \[s\] (the step where it is uniform).
    pub time_step: f64,
    /// Largest time step of the trip \[s\] (equal to [`Summary::time_step`] where it is uniform).
    pub max_time_step: f64,
    /// Peak |rim displacement| `w` \[m\] (coupled drive only).
    pub peak_rim_disp: Option<f64>,
    /// Maximum counterweight-side tension at the sheave per rope \[N\] (with a counterweight).
    pub max_tension_cwt: Option<f64>,
    /// Minimum counterweight-side tension at the sheave per rope \[N\] (with a counterweight).
    pub min_tension_cwt: Option<f64>,
    /// Maximum traction ratio over the trip, larger over smaller sheave tension [-] (with a
    /// counterweight), over the instants where both sheave tensions are positive (the ratio is
    /// undefined, infinite in [`Series::traction_ratio`], while a span is slack at the sheave).
    pub max_traction_ratio: Option<f64>,
}

/// The result of one simulated case.
#[derive(Debug, Clone)]
pub struct Response {
    /// Travel direction.
    pub direction: TravelDirection,
    /// The per-rope system simulated (car side).
    pub system: RopeSystem,
    /// The counterweight side, when simulated.
    pub counterweight: Option<RopeSystem>,
    /// The drive simulated ([`DriveModel::Rigid`] or the coupled speed loop).
    pub drive: DriveModel,
    /// The motion profile.
    pub profile: Profile,
    /// Time series.
    pub series: Series,
    /// Summary figures.
    pub summary: Summary,
}

/// Why a simulation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A quantity became NaN or infinite (or the effective matrix singular) at time `t` \[s\].
    #[error("simulation became non-finite at t = {t} s ({quantity})")]
    NonFinite {
        /// Time \[s\].
        t: f64,
        /// What became non-finite.
        quantity: &'static str,
    },
    /// The design's rope id is not in the catalogue.
    #[error("unknown rope id `{0}`")]
    UnknownRope(String),
    /// The motion profile could not be built.
    #[error("motion profile: {0}")]
    Motion(MotionError),
    /// Bad numerical settings (modes, step, tail, rho_inf).
    #[error("invalid model settings: {0}")]
    InvalidSettings(String),
    /// Bad physical parameters of the per-rope system.
    #[error("invalid rope system: {0}")]
    InvalidSystem(String),
}

impl From<MotionError> for SimError {
    fn from(e: MotionError) -> SimError {
        SimError::Motion(e)
    }
}

/// Relative mismatch allowed between the profile's travel and the system's `H` (rounding only).
const TRAVEL_MATCH_REL: f64 = 1e-9;

fn check_inputs(
    sys: &RopeSystem,
    profile: &Profile,
    settings: &ModelSettings,
    rho_inf: f64,
) -> Result<GenAlpha, SimError> {
    sys.validate()?;
    if !(1..=MAX_MODES).contains(&settings.modes) {
        return Err(SimError::InvalidSettings(format!(
            "modes = {}: must be between 1 and {MAX_MODES}",
            settings.modes
        )));
    }
    if !(settings.time_step.is_finite() && settings.time_step > 0.0) {
        return Err(SimError::InvalidSettings(format!(
            "time_step = {} s: must be positive and finite",
            settings.time_step
        )));
    }
    if !(settings.tail.is_finite() && settings.tail >= 0.0) {
        return Err(SimError::InvalidSettings(format!(
            "tail = {} s: must be non-negative and finite",
            settings.tail
        )));
    }
    if (profile.travel() - sys.travel).abs() > TRAVEL_MATCH_REL * sys.travel {
        return Err(SimError::InvalidSettings(format!(
            "profile travel {} m differs from the system travel {} m",
            profile.travel(),
            sys.travel
        )));
    }
    GenAlpha::chung_hulbert(rho_inf)
        .ok_or_else(|| SimError::InvalidSettings(format!("rho_inf = {rho_inf}: must be in [0, 1]")))
}

/// Simulate one trip of the per-rope car side alone with exactly the given settings and spectral
/// radius `rho_inf` ([`simulate_model`] of [`Model::car_only`]).
pub fn simulate_system(
    cache: &ModeCache,
    sys: &RopeSystem,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    rho_inf: f64,
) -> Result<Response, SimError> {
    simulate_model(
        cache,
        &Model::car_only(sys),
        profile,
        direction,
        settings,
        rho_inf,
    )
}

/// Simulate one trip of `model` with exactly the given settings and spectral radius `rho_inf`,
/// recording every step (model.md §5 and §8.6 outputs) and the summary.
///
/// Outputs (z up): `a_car = −(a + ẅ + δ̈ + q̈_1)`, `a_vib = −(ẅ + δ̈ + q̈_1)`,
/// `d_dyn = −(w + δ + q_1 − δ_qs)` (the car's displacement relative to the commanded motion less the
/// quasi-static stretch), both sheave tensions by the equilibrium form (model.md §8.5).
pub fn simulate_model(
    cache: &ModeCache,
    model: &Model,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    rho_inf: f64,
) -> Result<Response, SimError> {
    let schedule = StepSchedule::uniform(profile.flight_time() + settings.tail, settings.time_step);
    simulate_scheduled(
        cache, model, profile, direction, settings, &schedule, rho_inf,
    )
}

/// [`simulate_model`] with the steps of `schedule` ([`step_schedule`]) instead of the uniform
/// `settings.time_step` (the settings give the modes and the tail).
pub fn simulate_scheduled(
    cache: &ModeCache,
    model: &Model,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    schedule: &StepSchedule,
    rho_inf: f64,
) -> Result<Response, SimError> {
    let sys = &model.car;
    check_inputs(sys, profile, settings, rho_inf)?;
    let steps = schedule.steps();
    let mut s = Series::with_capacity(steps + 1);
    if model.cwt.is_some() {
        s.tension_cwt.reserve_exact(steps + 1);
        s.traction_ratio.reserve_exact(steps + 1);
    }
    let coupled = model.drive.has_rim();
    if coupled {
        s.rim_disp.reserve_exact(steps + 1);
    }
    // Running extrema (the same folds as over the finished series, done while the data is hot).
    let mut peak_vib = 0.0f64;
    let mut peak_dyn = 0.0f64;
    let mut max_t = f64::MIN;
    let mut min_t = f64::MAX;
    let mut min_car = f64::INFINITY;
    let (mut peak_w, mut max_tw, mut min_tw, mut max_ratio) = (0.0f64, f64::MIN, f64::MAX, 0.0f64);
    let mut min_cwt_end = f64::INFINITY;
    let g = cache.get(settings.modes);
    let steps = run_model(
        cache,
        model,
        profile,
        direction,
        settings,
        schedule,
        rho_inf,
        #[inline(always)]
        |_, t, kin, v| {
            let st = v.cst;
            let (q1, qdd1) = (v.q[0], v.qdd[0]);
            let a_vib = -(v.rim.wdd + v.exc.acc + qdd1);
            let d_dyn = -(v.rim.w + v.exc.disp + q1 - sys.quasi_static_stretch(st));
            let n0 = assembly::sheave_tension(&g, sys, st, v.exc, v.rim, v.q, v.qd, v.qdd);
            let nl = assembly::car_tension(sys, st, v.exc, v.rim, v.qd, v.qdd);
            if !(a_vib + d_dyn + n0 + nl).is_finite() {
                return Err(SimError::NonFinite {
                    t,
                    quantity: "car acceleration, displacement or tension",
                });
            }
            s.t.push(t);
            s.travel.push(kin.s);
            s.span.push(st.l);
            s.velocity.push(-st.v);
            s.accel_cmd.push(-st.a);
            s.car_accel.push(a_vib - st.a);
            s.car_accel_vib.push(a_vib);
            s.disp_dyn.push(d_dyn);
            s.tension_sheave.push(n0);
            peak_vib = peak_vib.max(a_vib.abs());
            peak_dyn = peak_dyn.max(d_dyn.abs());
            max_t = max_t.max(n0);
            min_t = min_t.min(n0);
            min_car = min_car.min(nl);
            if coupled {
                s.rim_disp.push(v.rim.w);
                peak_w = peak_w.max(v.rim.w.abs());
            }
            if let Some((nw, nwl)) = v.cwt {
                if !(nw + nwl).is_finite() {
                    return Err(SimError::NonFinite {
                        t,
                        quantity: "counterweight-side tension",
                    });
                }
                let (lo, hi) = (n0.min(nw), n0.max(nw));
                let ratio = if lo > 0.0 { hi / lo } else { f64::INFINITY };
                s.tension_cwt.push(nw);
                s.traction_ratio.push(ratio);
                max_tw = max_tw.max(nw);
                min_tw = min_tw.min(nw);
                // Over the instants where the ratio is defined (both sheave tensions positive).
                if ratio.is_finite() {
                    max_ratio = max_ratio.max(ratio);
                }
                min_cwt_end = min_cwt_end.min(nwl);
            }
            Ok(())
        },
    )?;
    let has_cwt = model.cwt.is_some();
    let summary = Summary {
        flight_time: profile.flight_time(),
        peak_accel_vib: peak_vib,
        peak_disp_dyn: peak_dyn,
        max_tension: max_t,
        min_tension: min_t,
        min_car_tension: min_car,
        slack: min_t < 0.0 || min_car < 0.0 || (has_cwt && (min_tw < 0.0 || min_cwt_end < 0.0)),
        steps,
        time_step: schedule.min_step(),
        max_time_step: schedule.max_step(),
        peak_rim_disp: coupled.then_some(peak_w),
        max_tension_cwt: has_cwt.then_some(max_tw),
        min_tension_cwt: has_cwt.then_some(min_tw),
        max_traction_ratio: has_cwt.then_some(max_ratio),
    };
    Ok(Response {
        direction,
        system: sys.clone(),
        counterweight: model.cwt.clone(),
        drive: model.drive.clone(),
        profile: profile.clone(),
        series: s,
        summary,
    })
}

/// Free-vibration energy \[J\] of the state `(q, q̇)` about a reference motion `(q_ref, q̇_ref)` at span
/// state `st`: `½ (q̇ − q̇_ref)ᵀ M (q̇ − q̇_ref) + ½ (q − q_ref)ᵀ (EA / l) S (q − q_ref)` — kinetic energy of
/// the elastic motion plus strain energy of the deviation (with the quasi-static solution as reference
/// this is the energy of the vibration alone).
pub fn vibration_energy(
    g: &Galerkin,
    sys: &RopeSystem,
    st: SpanState,
    q: &[f64],
    qd: &[f64],
    q_ref: &[f64],
    qd_ref: &[f64],
) -> f64 {
    let n = g.n;
    let m_e = sys.m_e(st.l);
    let mut e = 0.0;
    for j in 0..n {
        let (wj, dj) = (qd[j] - qd_ref[j], q[j] - q_ref[j]);
        for i in 0..n {
            let (wi, di) = (qd[i] - qd_ref[i], q[i] - q_ref[i]);
            let idx = j * n + i;
            let m = sys.rho * st.l * g.a[idx] + m_e * g.e_vec[j] * g.e_vec[i];
            e += 0.5 * wj * m * wi + 0.5 * dj * (sys.ea / st.l * g.s[idx]) * di;
        }
    }
    e
}

/// Quasi-static coordinates at span state `st`: the solution of `K q = f` (model.md §4 matrices with
/// the current `l, v, a`) \[m\]. `None` if `K` is singular.
pub fn quasi_static(g: &Galerkin, sys: &RopeSystem, st: SpanState) -> Option<Vec<f64>> {
    let asm = g.assemble(sys, st);
    let mut k = asm.k;
    let mut q = asm.f;
    linalg::solve_in_place(g.n, &mut k, &mut q).then_some(q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Jerks;

    fn seed() -> RopeSystem {
        RopeSystem {
            m: 390.0,
            rho: 0.58,
            ea: 6e6,
            eta: 0.0,
            rho_c: 0.0,
            travel: 108.0,
            l_top: 5.0,
            l_pit: 5.0,
            f: 0.0,
            c_car: 0.0,
        }
    }

    #[test]
    fn span_kinematics_follow_model_md() {
        // model.md §2: up trip l = l_top + H − s, v = dl/dt = −ds/dt; down trip l = l_top + s.
        let sys = seed();
        let k = Kinematics {
            s: 30.0,
            v: 4.0,
            a: 0.5,
            j: 0.0,
        };
        let up = sys.span_state(&k, TravelDirection::Up);
        assert_eq!((up.l, up.v, up.a), (83.0, -4.0, -0.5));
        let dn = sys.span_state(&k, TravelDirection::Down);
        assert_eq!((dn.l, dn.v, dn.a), (35.0, 4.0, 0.5));
    }

    #[test]
    fn profile_cursor_is_bitwise_profile_state() {
        // The cursor must return exactly Profile::state (it replaces it in the step loop): uniform and
        // corner jerks, trips with and without cruise / constant acceleration, sampled at every step of
        // a 1 ms grid past the end, then at decreasing and out-of-range times (restart, rest states).
        let profiles = [
            Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap(),
            Profile::new(500.0, 10.0, 1.2, Jerks([0.7, 1.3, 0.4, 0.9])).unwrap(),
            Profile::new(3.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap(),
            Profile::new(20.0, 6.0, 1.0, Jerks([0.3, 1.5, 1.5, 0.3])).unwrap(),
        ];
        for p in &profiles {
            let mut c = ProfileCursor::new(p);
            let steps = ((p.flight_time() + 1.0) / 1e-3) as usize;
            for k in 0..=steps {
                let t = k as f64 * 1e-3;
                assert_eq!(c.state(t), p.state(t), "t = {t}");
            }
            for &t in &[
                p.flight_time() * 0.3,
                0.0,
                -1.0,
                f64::NAN,
                1e9,
                p.flight_time() * 0.9,
            ] {
                let (a, b) = (c.state(t), p.state(t));
                assert!(a == b || (a.s.is_nan() && b.s.is_nan()), "t = {t}");
            }
        }
    }

    #[test]
    fn simulation_is_bitwise_deterministic() {
        // Same inputs, same machine: every sample of every series must be identical (no threads, no
        // uninitialised memory, no order-dependent reductions in the step loop).
        let sys = RopeSystem {
            eta: 0.003,
            rho_c: 0.58,
            f: 500.0,
            ..seed()
        };
        let p = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
        let set = ModelSettings::default();
        let a = simulate_system(
            &ModeCache::new(),
            &sys,
            &p,
            TravelDirection::Up,
            &set,
            DEFAULT_RHO_INF,
        )
        .unwrap();
        let b = simulate_system(
            &ModeCache::new(),
            &sys,
            &p,
            TravelDirection::Up,
            &set,
            DEFAULT_RHO_INF,
        )
        .unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let (sa, sb) = (&a.series, &b.series);
        assert_eq!(bits(&sa.car_accel_vib), bits(&sb.car_accel_vib));
        assert_eq!(bits(&sa.disp_dyn), bits(&sb.disp_dyn));
        assert_eq!(bits(&sa.tension_sheave), bits(&sb.tension_sheave));
        assert_eq!(bits(&sa.car_accel), bits(&sb.car_accel));
        assert_eq!(sa.len(), 14001);
        assert_eq!(
            sa.t.capacity(),
            14001,
            "series must be allocated exactly once"
        );
        assert_eq!(
            a.summary.peak_accel_vib.to_bits(),
            b.summary.peak_accel_vib.to_bits()
        );
        // The running extrema equal the folds over the finished series.
        let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert_eq!(a.summary.peak_accel_vib, peak(&sa.car_accel_vib));
        assert_eq!(a.summary.peak_disp_dyn, peak(&sa.disp_dyn));
        let max_t = sa.tension_sheave.iter().cloned().fold(f64::MIN, f64::max);
        let min_t = sa.tension_sheave.iter().cloned().fold(f64::MAX, f64::min);
        assert_eq!(
            (a.summary.max_tension, a.summary.min_tension),
            (max_t, min_t)
        );
    }

    #[test]
    fn static_state_is_preserved_at_rest_and_its_tensions_are_exact() {
        // At rest the static solution is an equilibrium: stepping must not move it (1e-12 of q_1,
        // observed ~1e-15). Car-end tension = m_e g + F and, by the equilibrium form of model.md
        // §8.5, sheave tension = (m_e + rho l) g + F (model.md §8.7 check 3), both to 1e-9
        // relative (observed ~1e-16: exact in statics).
        let s = RopeSystem {
            f: 333.0,
            rho_c: 0.58,
            ..seed()
        };
        let st = SpanState::at_rest(50.0);
        let mut it = Integrator::new(&s, 8, 0.002, GenAlpha::chung_hulbert(0.9).unwrap());
        it.set_static(st).unwrap();
        let q0 = it.q().to_vec();
        for _ in 0..1000 {
            it.step(st).unwrap();
        }
        for (a, b) in q0.iter().zip(it.q()) {
            assert!((a - b).abs() < 1e-12 * q0[0].abs());
        }
        let m_e = s.m_e(50.0);
        let nl = it.car_tension(st);
        assert!((nl - (m_e * G + 333.0)).abs() < 1e-9 * nl);
        let n0 = it.sheave_tension(st);
        let exact = (m_e + 0.58 * 50.0) * G + 333.0;
        assert!((n0 - exact).abs() < 1e-9 * n0, "{n0} vs {exact}");
    }

    #[test]
    fn trip_series_starts_static_and_has_expected_length() {
        // The initial state is static: d_dyn(0) = 0 (to rounding of q_1 ≈ 7e-2 m), a_vib(0) = 0, and the
        // series covers T + tail with one sample per step plus the initial one.
        let sys = seed();
        let p = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
        let set = ModelSettings {
            modes: 4,
            time_step: 0.01,
            tail: 1.0,
        };
        let r =
            simulate_system(&ModeCache::new(), &sys, &p, TravelDirection::Up, &set, 0.9).unwrap();
        assert_eq!(r.series.len(), 2701);
        assert_eq!(r.summary.steps, 2700);
        assert!(r.series.disp_dyn[0].abs() < 1e-15);
        assert!(r.series.car_accel_vib[0].abs() < 1e-12);
        assert!((r.series.t[2700] - 27.0).abs() < 1e-9);
        assert!(!r.summary.slack);
    }
}
