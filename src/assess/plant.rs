//! The simulator's inputs built from the installation ([`crate::installation::Installation`], the
//! problem's or a scenario's perturbation of it) and the design: the per-rope system of each side,
//! the coupled drive, the model of one load case and the motion profile of a design
//! ([`crate::sim`] takes only these, never the problem file).

use crate::installation::{Installation, Machine};
use crate::motion::{Jerks, MotionError, Profile};
use crate::problem::{Case, Design, Problem, TravelDirection};
use crate::sim::{
    self, DriveModel, ModeCache, Model, ModelSettings, PiDrive, Response, RippleForce, RopeSystem,
    SimError, DEFAULT_RHO_INF,
};

/// The per-rope system of a problem, design and load case, from the design's installation
/// ([`rope_system_in`] of [`Problem::design_installation`]).
pub fn rope_system(
    problem: &Problem,
    design: &Design,
    case: &Case,
) -> Result<RopeSystem, SimError> {
    rope_system_in(&problem.design_installation(design), problem, design, case)
}

/// The per-rope system of an installation `inst`, design and load case: `m` the mass per fall
/// `(cabin + frame + load_fraction · rated) / n`, `rho_c = compensation.mass_ratio · rho`,
/// `F = compensation.tension / (2 n)` the device's pull per fall (the pit tension device hangs in
/// the compensation loop, so the car branch carries half its pull, model.md §8.1),
/// `c_car = car_damper / n`, `eta` the installation's rope loss time, `EA` the rope's times the
/// installation's stiffness factor, rope figures from `problem.rope(&design.rope)` (the catalogue
/// is the only figure read from the problem).
pub fn rope_system_in(
    inst: &Installation,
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
    let sys = RopeSystem {
        m: inst.mass_per_fall(design.frame_mass, design.rope_count, case.load_fraction),
        rho: rope.linear_density,
        ea: inst.axial_stiffness(rope),
        eta: inst.rope_loss_time,
        rho_c: inst.compensation_density(rope),
        travel: inst.travel,
        l_top: inst.top_span,
        l_pit: inst.pit_loop,
        f: inst.branch_pull_per_fall(design.rope_count),
        c_car: inst.car_damper / design.rope_count as f64,
    };
    sys.validate()?;
    Ok(sys)
}

/// The drive of `machine` for a departure with the car side `car` at span `l0` and the
/// counterweight side `cwt` at `lw0` \[m\], `n` ropes, sheave pitch radius `radius` \[m\]
/// (model.md §8.1, §8.3): `m_s = J / (n R²)`, `M_tot = m_s + M_c* + M_w*` at departure,
/// `K_i = M_tot ω_b²`, `K_p = 2 ζ_b M_tot ω_b` with `ω_b = 2π f_b`, ripple amplitudes
/// `A_k = ripple_k T_rated / (R n)`.
pub fn drive_for(
    machine: &Machine,
    n: f64,
    radius: f64,
    car: &RopeSystem,
    l0: f64,
    cwt: &RopeSystem,
    lw0: f64,
) -> PiDrive {
    let m_s = machine.inertia / (n * radius * radius);
    let m_tot = m_s + car.m_e(l0) + car.rho * l0 + cwt.m_e(lw0) + cwt.rho * lw0;
    let w_b = 2.0 * std::f64::consts::PI * machine.speed_loop;
    PiDrive {
        m_s,
        k_p: 2.0 * machine.speed_loop_damping * m_tot * w_b,
        k_i: m_tot * w_b * w_b,
        radius,
        eccentricity: machine.eccentricity,
        eccentricity_phase: machine.eccentricity_phase,
        ripple: machine
            .ripple
            .iter()
            .map(|r| RippleForce {
                order: r.order,
                amplitude: r.amplitude * machine.rated_torque / (radius * n),
                phase: r.phase,
            })
            .collect(),
    }
}

/// The counterweight of an installation for a design: mass `M_cwt` \[kg\] and `l_wtop` \[m\].
fn counterweight_of(inst: &Installation, design: &Design) -> Option<(f64, f64)> {
    let (m, _) = inst.counterweight_mass(design.frame_mass)?;
    inst.counterweight.map(|c| (m, c.top_span))
}

/// The model of one case of a problem, from the design's installation ([`model_in`] of
/// [`Problem::design_installation`]: the problem's with the design's balance ratio).
pub fn model_for(problem: &Problem, design: &Design, case: &Case) -> Result<Model, SimError> {
    model_in(&problem.design_installation(design), problem, design, case)
}

/// The model of one case of an installation `inst` (of `problem`, perhaps perturbed by a
/// scenario): the car side ([`rope_system_in`]), the counterweight side when the installation has
/// a counterweight, and the coupled drive when it has a machine ([`drive_for`], gains from the
/// departure spans of the case's direction, the sheave's pitch radius).
pub fn model_in(
    inst: &Installation,
    problem: &Problem,
    design: &Design,
    case: &Case,
) -> Result<Model, SimError> {
    let car = rope_system_in(inst, problem, design, case)?;
    let n = design.rope_count as f64;
    let cwt =
        counterweight_of(inst, design).map(|(m, l_wtop)| car.counterweight_side(m / n, l_wtop));
    let drive = match (&inst.machine, &cwt) {
        (None, _) => DriveModel::Rigid,
        (Some(_), None) => {
            return Err(SimError::InvalidSystem(
                "a machine needs the counterweight side".into(),
            ))
        }
        (Some(m), Some(w)) => {
            let (l0, lw0) = match case.direction {
                TravelDirection::Up => (car.l_bottom(), w.l_top),
                TravelDirection::Down => (car.l_top, w.l_bottom()),
            };
            DriveModel::SpeedLoop(drive_for(
                m,
                n,
                inst.sheave.sheave_diameter / 2.0,
                &car,
                l0,
                w,
                lw0,
            ))
        }
    };
    Ok(Model { car, cwt, drive })
}

/// Simulate one case of a problem: builds the model ([`model_for`]) and the profile
/// (`Profile::new(travel, speed, acceleration, design.jerks)`) and the Galerkin arrays (its own
/// [`ModeCache`]), takes the span-adaptive steps of
/// [`sim::step_schedule`] and runs [`sim::simulate_scheduled`] with [`DEFAULT_RHO_INF`].
pub fn simulate(
    problem: &Problem,
    design: &Design,
    case: &Case,
    settings: &ModelSettings,
) -> Result<Response, SimError> {
    let profile = profile_for(problem, design.jerks)?;
    simulate_with_profile(
        &ModeCache::new(),
        &problem.design_installation(design),
        problem,
        design,
        case,
        &profile,
        settings,
    )
}

/// The motion profile of `jerks` over the problem's travel at its rated speed and acceleration.
pub fn profile_for(problem: &Problem, jerks: Jerks) -> Result<Profile, MotionError> {
    Profile::new(
        problem.hoistway.travel,
        problem.drive.speed,
        problem.drive.acceleration,
        jerks,
    )
}

/// [`simulate`] with the motion profile already built ([`profile_for`] of `design.jerks`), so that
/// runs of one design that differ only in rope or machine figures share it, the Galerkin arrays
/// from `cache`, and the installation `inst` (the problem's, or a scenario's perturbation of it).
pub fn simulate_with_profile(
    cache: &ModeCache,
    inst: &Installation,
    problem: &Problem,
    design: &Design,
    case: &Case,
    profile: &Profile,
    settings: &ModelSettings,
) -> Result<Response, SimError> {
    let model = model_in(inst, problem, design, case)?;
    let schedule = sim::step_schedule(cache, &model, profile, case.direction, settings);
    sim::simulate_scheduled(
        cache,
        &model,
        profile,
        case.direction,
        settings,
        &schedule,
        DEFAULT_RHO_INF,
    )
}
