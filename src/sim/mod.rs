//! Longitudinal vibration of the variable-length hoist rope and car (model.md, seed paper
//! "Modeling and parameters analysis of longitudinal vibration of high-velocity elevator hoisting
//! system").
//!
//! # Equation, coordinates, assumptions
//!
//! One rope of `n` carries `1/n` of the car (the per-rope system [`RopeSystem`], model.md §1). `x`
//! points **down** from the sheave departure point (`x = 0`) to the car hitch (`x = l(t)`); the sheave
//! surface follows the commanded motion exactly. Up trip `l = l_top + H − s(t)`, down trip
//! `l = l_top + s(t)`, `v = dl/dt`, `a = dv/dt` (x down). With `N = EA (u_x + eta Du_x/Dt)`:
//!
//! ```text
//! rope:   rho (a + D²u/Dt²) = ∂N/∂x + rho g            (0 < x < l)
//! sheave: u = 0                                        (x = 0)
//! car:    m_e (a + D²u/Dt²) = m_e g + F − N − c_car Du/Dt   (x = l)
//! ```
//!
//! Galerkin on `ξ = x / l` with `φ_1 = ξ`, `φ_{k+1} = sin(kπξ)` ([`basis`]) gives
//! `M q̈ + C q̇ + K q = f` with `M, C, K, f` scalar-weighted sums of seven constant arrays
//! ([`assembly`]), integrated once. Time stepping is generalised-α ([`integrator`], which documents the
//! α convention: Chung–Hulbert parameters from `rho_inf`, default [`DEFAULT_RHO_INF`], in the
//! Arnold–Brüls form for time-varying matrices) with a fixed step and one dense LU with partial pivoting
//! per step. The initial state is static equilibrium `K(0) q = f(0)`, `q̇ = 0`; the trip is followed by
//! `tail` seconds at rest.
//!
//! # Outputs (model.md §5, z up)
//!
//! `a_car = −(a + q̈_1)`, `a_vib = −q̈_1`, `δ_qs = [(m_e (g − a) + F) l + rho (g − a) l²/2] / EA`,
//! `d_dyn = −(q_1 − δ_qs)`.
//!
//! **Tension at the sheave.** With `u = Σ φ_i(x/l) q_i`, `u_x = (1/l) Σ φ_i'(ξ) q_i`. At fixed `x`,
//! `∂ξ/∂t = −ξ v / l`, so
//! `∂u_x/∂t = (1/l) Σ φ_i' q̇_i − (v/l²) Σ (φ_i' + ξ φ_i'') q_i` and `v ∂u_x/∂x = (v/l²) Σ φ_i'' q_i`:
//!
//! ```text
//! Du_x/Dt = (1/l) Σ [ φ_i' q̇_i + (v/l) ((1 − ξ) φ_i'' − φ_i') q_i ]     (the kernel of E)
//! ```
//!
//! At `ξ = 0` every `φ_i''(0) = 0` (`φ_1'' = 0`, `sin 0 = 0`), and with `p_i = φ_i'(0)` (`p_1 = 1`,
//! `p_{k+1} = kπ`):
//!
//! ```text
//! N(0, t) = (EA / l) [ p·q + eta (p·q̇ − (v / l) p·q) ]
//! ```
//!
//! This is the series value `EA u_x(0)` (docs/model.md §8.5 gives the exact equilibrium form). It converges like `1/N` in the rope-weight part: the
//! static rope weight `rho g l` enters `N(0)` as `rho g l [1/2 + (4/π²) Σ_{odd k < N} 1/k²]`, i.e.
//! 2.5 % of `rho g l` low at `N = 8` (0.3 % of the seed's sheave tension); the car share
//! `m_e g + F` is exact. The **car-end tension** `N(l, t)` is taken from the car condition, which the
//! Galerkin system satisfies exactly: `N(l) = m_e (g − a − q̈_1) + F − c_car q̇_1`. The rope is
//! reported slack ([`Summary::slack`]) when either end tension drops below zero at any step.
//!
//! # Automatic step rule (applied by [`simulate`])
//!
//! [`simulate`] keeps the requested modes (`N = 8` changes no peak by more than 0.01 % against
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
//! [`simulate_system`] uses the settings exactly as given (for tests and benchmarks).

// Index loops mirror the matrix formulas (j: row / weighting function, i: column / trial function).
#![allow(clippy::needless_range_loop)]

pub mod assembly;
pub mod basis;
pub mod integrator;

pub use assembly::{modal_frequencies, Assembled, Galerkin, SpanState};
pub use integrator::{AdvanceError, GenAlpha, Integrator, Kernel, StepFailure};

use crate::motion::{Kinematics, MotionError, Phase, Profile};
use crate::problem::{Case, Design, ModelSettings, Problem, TravelDirection, G};

/// Default spectral radius at infinite frequency of the generalised-α scheme [-].
pub const DEFAULT_RHO_INF: f64 = 0.9;

/// Highest supported number of Galerkin modes [-] (the problem file's limit).
pub const MAX_MODES: usize = 32;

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
    /// The per-rope system of a problem, design and load case: `m = (cabin + frame +
    /// load_fraction · rated) / n`, `rho_c = compensation.mass_ratio · rho`, `F = compensation.tension / n`,
    /// `c_car = damping.car / n`, `eta = damping.rope_loss_time`, rope figures from
    /// `problem.rope(&design.rope)`.
    pub fn from_problem(
        problem: &Problem,
        design: &Design,
        case: &Case,
    ) -> Result<RopeSystem, SimError> {
        let rope = problem
            .rope(&design.rope)
            .ok_or_else(|| SimError::UnknownRope(design.rope.clone()))?;
        if design.rope_count == 0 {
            return Err(SimError::InvalidSystem("rope count 0".into()));
        }
        let n = design.rope_count as f64;
        let sys = RopeSystem {
            m: problem.per_rope_mass(design.frame_mass, design.rope_count, case.load_fraction),
            rho: rope.linear_density,
            ea: rope.axial_stiffness,
            eta: problem.damping.rope_loss_time,
            rho_c: problem.compensation.mass_ratio * rope.linear_density,
            travel: problem.hoistway.travel,
            l_top: problem.hoistway.top_span,
            l_pit: problem.hoistway.pit_loop,
            f: problem.compensation.tension / n,
            c_car: problem.damping.car / n,
        };
        sys.validate()?;
        Ok(sys)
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
    /// Rope tension at the sheave `N(0, t)` per rope \[N\].
    pub tension_sheave: Vec<f64>,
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
}

/// The result of one simulated case.
#[derive(Debug, Clone)]
pub struct Response {
    /// Travel direction.
    pub direction: TravelDirection,
    /// The per-rope system simulated.
    pub system: RopeSystem,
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

/// Fewest steps per shortest first-mode period in the automatic step rule [-] (keeps the
/// generalised-α period error `(ω h)²/12` below 0.1 %).
pub const STEPS_PER_PERIOD: f64 = 80.0;

/// Accumulated first-mode phase error allowed by the automatic step rule \[rad\]. Calibrated on the
/// undamped seed up trip (the worst case: the vibration rings for the whole trip while the span, and so
/// the frequency, is smallest near the end), where it keeps the `d_dyn` history within about 1 % of a
/// converged run (`h = 0.002` gives 8.7 %, `h = 0.001` 2.2 %, error ∝ h²).
pub const PHASE_TOL_RAD: f64 = 0.1;

/// Number of e-folding times after which a damped free vibration is considered gone [-].
pub const RING_DECAYS: f64 = 3.0;

/// Fewest steps per period of the second mode at the shortest span, when that mode is lightly damped
/// [-]. On long undamped up trips the shortening span pumps energy into the higher rope modes too, and
/// the second one then sets the peak car acceleration after arrival (500 m, 10 m/s undamped: 4.2 % low
/// at the first-mode rule's step, within 0.4 % of the converged lumped-mass model at 24 steps per
/// second-mode period; `tests/lumped_reference.rs`).
pub const SECOND_MODE_STEPS_PER_PERIOD: f64 = 24.0;

/// Damping ratio below which the second mode counts as lightly damped [-]: above it the mode decays
/// within about a period and needs no resolving. With Kelvin–Voigt damping `ζ₂ = eta ω₂ / 2`, so any
/// rope loss time of a millisecond or more switches the second-mode criterion off at short spans.
pub const LIGHT_DAMPING_ZETA: f64 = 0.1;

/// Smallest step the automatic rule may choose, as a fraction of the requested step [-] (bounds the
/// cost for extreme, undamped, very stiff short spans).
pub const MIN_STEP_FRACTION: f64 = 1.0 / 32.0;

/// The settings [`simulate`] actually runs with. Modes are kept; the step is
///
/// ```text
/// h = max(time_step / 32, min(time_step, T_1 / STEPS_PER_PERIOD, sqrt(12 PHASE_TOL / (ω_1³ T_ring)),
///                             T_2 / SECOND_MODE_STEPS_PER_PERIOD  [only if ζ_2 < LIGHT_DAMPING_ZETA])))
/// ```
///
/// with `ω_1 = 2π / T_1` the first natural frequency at the shortest span `l_top` (the highest first-mode
/// frequency of the trip, [`modal_frequencies`]) and `T_ring = min(T + tail, RING_DECAYS / (ζ_1 ω_1))`
/// the time a free vibration rings, `ζ_1 = eta ω_1 / 2 + c_car / (2 m_e ω_1)` the first-mode damping
/// ratio (Kelvin–Voigt: `c/k = eta`). Derivation: the generalised-α discrete frequency is
/// `ω (1 − O((ω h)²/12))`, so the phase drifts by `Φ ≈ ω³ h² T_ring / 12` over the ringing time; bounding
/// `Φ ≤ PHASE_TOL_RAD` bounds the error of the displacement history. With a few milliseconds of rope
/// loss time the rule keeps the default `0.002 s` (ringing is short); undamped short spans get
/// smaller steps. Falls back to `time_step` if the eigenproblem fails.
pub fn effective_settings(
    sys: &RopeSystem,
    profile: &Profile,
    settings: &ModelSettings,
) -> ModelSettings {
    let mut h = settings.time_step;
    if let Some(w) = modal_frequencies(sys, sys.l_top, settings.modes.clamp(1, MAX_MODES)) {
        let w1 = w[0];
        if w1.is_finite() && w1 > 0.0 {
            let t1 = 2.0 * std::f64::consts::PI / w1;
            let zeta = sys.eta * w1 / 2.0 + sys.c_car / (2.0 * sys.m_e(sys.l_top) * w1);
            let total = profile.flight_time() + settings.tail;
            let ring = if zeta > 0.0 {
                total.min(RING_DECAYS / (zeta * w1))
            } else {
                total
            };
            let h_phase = (12.0 * PHASE_TOL_RAD / (w1.powi(3) * ring)).sqrt();
            h = h.min(t1 / STEPS_PER_PERIOD).min(h_phase);
            // Second mode, when the rope barely damps it (the car damper is ignored: it acts where
            // the second mode hardly moves, so this errs towards resolving).
            if let Some(&w2) = w.get(1) {
                let zeta2 = sys.eta * w2 / 2.0;
                if w2.is_finite() && w2 > 0.0 && zeta2 < LIGHT_DAMPING_ZETA {
                    h = h.min(2.0 * std::f64::consts::PI / w2 / SECOND_MODE_STEPS_PER_PERIOD);
                }
            }
            h = h.max(settings.time_step * MIN_STEP_FRACTION);
        }
    }
    ModelSettings {
        modes: settings.modes,
        time_step: h,
        tail: settings.tail,
    }
}

/// Simulate one case of a problem: builds the per-rope system and the profile
/// (`Profile::new(travel, speed, acceleration, design.jerks)`), applies [`effective_settings`] and
/// runs [`simulate_system`] with [`DEFAULT_RHO_INF`].
pub fn simulate(
    problem: &Problem,
    design: &Design,
    case: &Case,
    settings: &ModelSettings,
) -> Result<Response, SimError> {
    let sys = RopeSystem::from_problem(problem, design, case)?;
    let profile = Profile::new(
        problem.hoistway.travel,
        problem.drive.speed,
        problem.drive.acceleration,
        design.jerks,
    )?;
    let eff = effective_settings(&sys, &profile, settings);
    simulate_system(&sys, &profile, case.direction, &eff, DEFAULT_RHO_INF)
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

/// Number of steps to cover `[0, T + tail]` with step `h` (the last sample is at or just past the end).
fn step_count(duration: f64, h: f64) -> usize {
    // Tolerate rounding in duration / h so that an exact multiple does not gain a step.
    const STEP_COUNT_SLACK: f64 = 1e-9;
    ((duration / h - STEP_COUNT_SLACK).ceil().max(1.0)) as usize
}

/// [`Profile::state`] evaluated at increasing times without searching the phases each call: the
/// cursor remembers the current phase and moves forward only when `t` passes the start of the next
/// phase of positive duration. Returns bit-for-bit what [`Profile::state`] returns (same phase choice,
/// same cubic, same clamps; checked in the tests), for any `t`; decreasing `t` restarts the search.
#[derive(Debug, Clone)]
pub struct ProfileCursor {
    /// The phases of the profile.
    phases: [Phase; 7],
    /// State `(s [m], v [m/s], a [m/s²])` at the start of each phase of positive duration.
    starts: [[f64; 3]; 7],
    /// Index of the first phase of positive duration (7 if none).
    first: usize,
    /// For each phase, the next phase of positive duration (7 if none).
    next: [usize; 7],
    /// Current phase.
    k: usize,
    /// Flight time `T` \[s\].
    flight_time: f64,
    /// Travel `H` \[m\].
    travel: f64,
}

impl ProfileCursor {
    /// A cursor at the start of `profile`.
    pub fn new(profile: &Profile) -> ProfileCursor {
        let phases = *profile.phases();
        let mut starts = [[0.0; 3]; 7];
        let mut next = [7usize; 7];
        let mut following = 7;
        for k in (0..7).rev() {
            next[k] = following;
            if phases[k].duration > 0.0 {
                following = k;
                // The phase's own start state: `Profile::state` at its start time picks phase `k`
                // (later phases start strictly later) and the cubic at τ = 0 is the start state.
                let st = profile.state(phases[k].start);
                starts[k] = [st.s, st.v, st.a];
            }
        }
        ProfileCursor {
            phases,
            starts,
            first: following,
            next,
            k: following,
            flight_time: profile.flight_time(),
            travel: profile.travel(),
        }
    }

    /// Commanded kinematics at `t` \[s\] (as [`Profile::state`]).
    #[inline]
    pub fn state(&mut self, t: f64) -> Kinematics {
        let rest = |s| Kinematics {
            s,
            v: 0.0,
            a: 0.0,
            j: 0.0,
        };
        if t >= self.flight_time {
            return rest(self.travel);
        }
        // `t < 0` or NaN: rest at the start landing (as `Profile::state`).
        if t.is_nan() || t < 0.0 || self.first == 7 {
            return rest(0.0);
        }
        if self.k == 7 || self.phases[self.k].start > t {
            self.k = self.first;
        }
        loop {
            let nk = self.next[self.k];
            if nk < 7 && self.phases[nk].start <= t {
                self.k = nk;
            } else {
                break;
            }
        }
        let phase = &self.phases[self.k];
        let [s0, v0, a0] = self.starts[self.k];
        let (j, dt) = (phase.jerk, t - phase.start);
        // The exact cubic of `motion` (its `advance`), in the same operation order.
        let s = s0 + dt * (v0 + dt * (a0 / 2.0 + dt * j / 6.0));
        let v = v0 + dt * (a0 + dt * j / 2.0);
        let a = a0 + dt * j;
        Kinematics {
            s: s.clamp(0.0, self.travel),
            v: v.max(0.0),
            a,
            j,
        }
    }
}

/// Steps whose kinematics [`run_trip`] computes ahead at once (a few kB, reused).
const TRIP_BLOCK_STEPS: usize = 256;

/// Run the trip (plus `tail`) and call `observe(k, t, kinematics, span_state, integrator)` after the
/// initial state (`k = 0`) and after every step `k = 1 ..= steps`. Settings are used exactly as
/// given. Returns the number of steps. The step loop allocates nothing (its two block buffers are
/// allocated once before it).
pub fn run_trip<F>(
    sys: &RopeSystem,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    rho_inf: f64,
    mut observe: F,
) -> Result<usize, SimError>
where
    F: FnMut(usize, f64, &Kinematics, SpanState, &Integrator) -> Result<(), SimError>,
{
    let params = check_inputs(sys, profile, settings, rho_inf)?;
    let h = settings.time_step;
    let steps = step_count(profile.flight_time() + settings.tail, h);
    let mut it = Integrator::new(sys, settings.modes, h, params);
    let mut cursor = ProfileCursor::new(profile);
    let k0 = cursor.state(0.0);
    let st0 = sys.span_state(&k0, direction);
    // model.md §4: static equilibrium with v = a = 0 at the first landing.
    it.set_static(SpanState::at_rest(st0.l))
        .map_err(|e| non_finite(0.0, e))?;
    observe(0, 0.0, &k0, st0, &it)?;
    // Blocks of steps: the commanded kinematics of a block first, then the integrator advances
    // through it (`Integrator::advance` overlaps the factorisations with the state chain).
    let mut kins: Vec<(f64, Kinematics)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
    let mut sts: Vec<SpanState> = Vec::with_capacity(TRIP_BLOCK_STEPS);
    let mut first = 1;
    while first <= steps {
        let last = (first + TRIP_BLOCK_STEPS - 1).min(steps);
        kins.clear();
        sts.clear();
        for k in first..=last {
            let t = k as f64 * h;
            let kin = cursor.state(t);
            sts.push(sys.span_state(&kin, direction));
            kins.push((t, kin));
        }
        it.advance(&sts, |i, it| {
            let (t, kin) = &kins[i];
            observe(first + i, *t, kin, sts[i], it)
        })
        .map_err(|e| match e {
            AdvanceError::Step(i, f) => non_finite(kins[i].0, f),
            AdvanceError::Observer(_, e) => e,
        })?;
        first = last + 1;
    }
    Ok(steps)
}

fn non_finite(t: f64, e: StepFailure) -> SimError {
    SimError::NonFinite {
        t,
        quantity: match e {
            StepFailure::Singular => "effective matrix (zero pivot)",
            StepFailure::NonFinite => "generalised accelerations q''",
        },
    }
}

/// Simulate one trip of the per-rope system with exactly the given settings and spectral radius
/// `rho_inf`, recording every step (model.md §5 outputs) and the summary.
pub fn simulate_system(
    sys: &RopeSystem,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    rho_inf: f64,
) -> Result<Response, SimError> {
    check_inputs(sys, profile, settings, rho_inf)?;
    let steps = step_count(profile.flight_time() + settings.tail, settings.time_step);
    let mut s = Series::with_capacity(steps + 1);
    // Running extrema (the same folds as over the finished series, done while the data is hot).
    let mut peak_vib = 0.0f64;
    let mut peak_dyn = 0.0f64;
    let mut max_t = f64::MIN;
    let mut min_t = f64::MAX;
    let mut min_car = f64::INFINITY;
    let steps = run_trip(
        sys,
        profile,
        direction,
        settings,
        rho_inf,
        #[inline(always)]
        |_, t, kin, st, it| {
            let q1 = it.q()[0];
            let qdd1 = it.qdd()[0];
            let a_vib = -qdd1;
            let d_dyn = -(q1 - sys.quasi_static_stretch(st));
            let n0 = it.sheave_tension(st);
            let nl = it.car_tension(st);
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
            s.car_accel.push(-(st.a + qdd1));
            s.car_accel_vib.push(a_vib);
            s.disp_dyn.push(d_dyn);
            s.tension_sheave.push(n0);
            peak_vib = peak_vib.max(a_vib.abs());
            peak_dyn = peak_dyn.max(d_dyn.abs());
            max_t = max_t.max(n0);
            min_t = min_t.min(n0);
            min_car = min_car.min(nl);
            Ok(())
        },
    )?;
    let summary = Summary {
        flight_time: profile.flight_time(),
        peak_accel_vib: peak_vib,
        peak_disp_dyn: peak_dyn,
        max_tension: max_t,
        min_tension: min_t,
        min_car_tension: min_car,
        slack: min_t < 0.0 || min_car < 0.0,
        steps,
    };
    Ok(Response {
        direction,
        system: sys.clone(),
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
    assembly::solve_in_place(g.n, &mut k, &mut q).then_some(q)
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
        let a = simulate_system(&sys, &p, TravelDirection::Up, &set, DEFAULT_RHO_INF).unwrap();
        let b = simulate_system(&sys, &p, TravelDirection::Up, &set, DEFAULT_RHO_INF).unwrap();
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
        let r = simulate_system(&sys, &p, TravelDirection::Up, &set, 0.9).unwrap();
        assert_eq!(r.series.len(), 2701);
        assert_eq!(r.summary.steps, 2700);
        assert!(r.series.disp_dyn[0].abs() < 1e-15);
        assert!(r.series.car_accel_vib[0].abs() < 1e-12);
        assert!((r.series.t[2700] - 27.0).abs() < 1e-9);
        assert!(!r.summary.slack);
    }
}
