//! Natural frequencies of the frozen system along the travel and the Campbell diagram built from
//! them (docs/model.md §8.9).
//!
//! # Equation
//!
//! At each car position the system is *frozen*: the spans are held at their lengths there, the
//! transport speed and acceleration are set to zero (`v = a = 0`) and every damper is dropped
//! (`eta = 0`, `c_car = 0`, `K_p = 0`). What remains is `M ẍ + K x = 0` with the matrices of
//! [`super::assembly`] (the one home of the equations), symmetric, and its natural frequencies are
//! `f = √λ / 2π` of `K x = λ M x`, solved as the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`, `M = L Lᵀ`
//! ([`symmetric_frequencies`]). Per model:
//!
//! - car side alone (model.md §4): `M = rho l A + m_e e eᵀ`, `K = (EA / l) S`, `N × N`;
//! - two spans on a rigid sheave: the two spans are independent, the spectrum is the union of both
//!   spans' spectra (counterweight span with end mass `m_ew`);
//! - coupled drive (model.md §8.4): the `2N + 1` unknowns `(q, w, p)`, the sheave row with mass
//!   `m_s + M_c* + M_w*` and the couplings `h_c`, `h_w`. The speed loop enters as follows: the
//!   proportional gain `K_p` multiplies `ẇ`, it is a damper and drops out of the undamped system;
//!   the integral gain `K_i` multiplies `w`, it is a spring from the rim to the commanded position
//!   (the loop spring of model.md §8.7.5) and stays in `K`. With `K_i > 0` (always so for a drive
//!   built from a machine, `K_i = M_tot ω_b²`) the system has no rigid-body mode: its lowest mode
//!   is the whole system swinging on the loop spring, near the loop bandwidth `f_b`. A free sheave
//!   (`K_i = 0`) has exactly one rigid-body mode, the rigid shift of both spans with the rim
//!   (`w = c`, `q = p = 0`: no strain, no spring), at zero frequency; it is skipped (the lowest
//!   eigenvalue is dropped, known from the structure rather than by a threshold, so a very soft loop
//!   is never mistaken for it), and the frequencies reported are always the lowest non-trivial
//!   ones. The spans alone are fixed at the sheave and have no rigid-body mode.
//!
//! # Coordinates
//!
//! The car position `z` \[m\] is the height of the car above the bottom landing, `0 ≤ z ≤ H`. The
//! car-side span is `l = l_top + H − z`, the counterweight span `l_w = l_wtop + z` (model.md §8.1:
//! `l + l_w` is constant, the counterweight is at its top when the car is at the bottom).
//!
//! # Assumptions
//!
//! The transport terms dropped by freezing are of relative size `rho v² / EA` (seed case:
//! `0.58 · 6² / 6·10⁶ ≈ 3·10⁻⁶`) and `rho a l / EA`, negligible against the stiffness; the
//! frequencies are those of the fixed-length system (model.md §6.1, §8.7.2) at each position. The
//! Galerkin series converges from above (Rayleigh–Ritz): with `N = 8` the first three frequencies are
//! within a fraction of a per cent of the exact ones (`tests/campbell.rs`).
//!
//! # Excitation lines
//!
//! The sheave turns at `f_rot = r v / (π D)` at rated car speed `v` with roping factor `r` and pitch
//! diameter `D` (the caller passes it, from the installation's rope speed); the runout
//! excites at `f_rot` (order 1), a torque-ripple harmonic of order `k` per revolution at `k f_rot`.
//! Where a natural frequency equals an excitation frequency (a *crossing*, found by linear
//! interpolation between neighbouring positions) the drive excites a resonance while the car passes
//! that position at rated speed.

use super::assembly::{symmetric_frequencies, Excitation, Galerkin, ModeCache, SpanState};
pub use super::drive::ExcitationLine;
use super::drive::{coupled_coefficients, DriveModel};
use super::{Coefficients, Model, RopeSystem, SimError};

/// Number of natural frequencies reported per position [-].
pub const CAMPBELL_MODES: usize = 3;

/// Number of car positions of the Campbell diagram, evenly spaced over the travel (both landings
/// included) [-]: 60 intervals, 1.8 m on a 108 m travel and 5 m on 300 m; the frequencies are smooth
/// in `z`, so linear interpolation places a crossing well within an interval (`tests/campbell.rs`:
/// 2e-4 of the frequency on 2 m intervals).
pub const CAMPBELL_POSITIONS: usize = 61;

/// The rope system with every damper removed (the frozen, undamped system).
fn undamped(sys: &RopeSystem) -> RopeSystem {
    RopeSystem {
        eta: 0.0,
        c_car: 0.0,
        ..sys.clone()
    }
}

/// Natural frequencies \[Hz\], ascending, of the symmetric pencil `(K, M)` of size `n`, without the
/// lowest `rigid` (the rigid-body modes, zero to rounding).
fn pencil_hz(n: usize, m: &[f64], k: &[f64], rigid: usize) -> Result<Vec<f64>, SimError> {
    let w = symmetric_frequencies(n, m, k).ok_or_else(|| {
        SimError::InvalidSystem("frozen system: mass matrix not positive definite".into())
    })?;
    Ok(w.into_iter()
        .skip(rigid)
        .map(|x| x / (2.0 * std::f64::consts::PI))
        .collect())
}

/// Frequencies \[Hz\] of one span `sys` frozen at length `l` \[m\] (all `N` of them, ascending).
fn span_hz(g: &Galerkin, sys: &RopeSystem, l: f64) -> Result<Vec<f64>, SimError> {
    let asm = g.assemble(&undamped(sys), SpanState::at_rest(l));
    pencil_hz(g.n, &asm.m, &asm.k, 0)
}

/// `M` and `K` of the coupled system (model.md §8.4) frozen at spans `l`, `l_w` \[m\]: no damping,
/// the drive's dampers dropped ([`DriveModel::frozen`]: `K_p` dropped, `K_i` kept as the loop
/// spring; see the module doc).
fn coupled_frozen(
    g: &Galerkin,
    car: &RopeSystem,
    cwt: &RopeSystem,
    drive: &DriveModel,
    l: f64,
    lw: f64,
) -> super::Assembled {
    let frozen_drive = drive.frozen();
    let mut co = Coefficients::default();
    coupled_coefficients(
        &undamped(car),
        SpanState::at_rest(l),
        &undamped(cwt),
        SpanState::at_rest(lw),
        &frozen_drive,
        Excitation::default(),
        0.0,
        &mut co,
    );
    g.coupled_family().assemble(&co)
}

/// Frequencies \[Hz\] of the frozen coupled system ([`coupled_frozen`]), the drive's rigid-body
/// modes ([`DriveModel::rigid_body_modes`]: one for a free sheave, `K_i = 0`) skipped.
fn coupled_hz(
    g: &Galerkin,
    car: &RopeSystem,
    cwt: &RopeSystem,
    drive: &DriveModel,
    l: f64,
    lw: f64,
) -> Result<Vec<f64>, SimError> {
    let asm = coupled_frozen(g, car, cwt, drive, l, lw);
    pencil_hz(asm.n, &asm.m, &asm.k, drive.rigid_body_modes())
}

/// The lowest [`CAMPBELL_MODES`] natural frequencies \[Hz\] (fewer only if the model has fewer
/// degrees of freedom, e.g. one mode on one span) of the frozen `model` with `modes` Galerkin modes
/// per span, at every car position `z` \[m\] of `positions` (height above the bottom landing,
/// `0 ≤ z ≤ H`), in the order given. See the module doc for what is frozen and how the speed loop
/// enters.
///
/// Errors: a position outside the travel or not finite, `modes` outside `1 ..= MAX_MODES`, a system
/// that fails [`RopeSystem::validate`], a coupled drive without a counterweight side, or a mass matrix
/// that is not positive definite.
pub fn frozen_frequencies(
    cache: &ModeCache,
    model: &Model,
    modes: usize,
    positions: &[f64],
) -> Result<Vec<Vec<f64>>, SimError> {
    if !(1..=super::MAX_MODES).contains(&modes) {
        return Err(SimError::InvalidSettings(format!(
            "modes = {modes}: must be between 1 and {}",
            super::MAX_MODES
        )));
    }
    let car = &model.car;
    car.validate()?;
    if let Some(w) = &model.cwt {
        w.validate()?;
    }
    let g = cache.get(modes);
    positions
        .iter()
        .map(|&z| {
            if !(z.is_finite() && (0.0..=car.travel).contains(&z)) {
                return Err(SimError::InvalidSettings(format!(
                    "car position {z} m: must lie within the travel 0 ..= {} m",
                    car.travel
                )));
            }
            let l = car.l_top + car.travel - z;
            let d = &model.drive;
            let mut f = match &model.cwt {
                None if !d.has_rim() => span_hz(&g, car, l)?,
                None => {
                    return Err(SimError::InvalidSystem(
                        "a coupled drive needs the counterweight side".into(),
                    ))
                }
                Some(w) if d.has_rim() => coupled_hz(&g, car, w, d, l, w.l_top + z)?,
                Some(w) => {
                    let mut f = span_hz(&g, car, l)?;
                    f.extend(span_hz(&g, w, w.l_top + z)?);
                    f.sort_by(|a, b| a.total_cmp(b));
                    f
                }
            };
            f.truncate(CAMPBELL_MODES);
            Ok(f)
        })
        .collect()
}

/// `count ≥ 2` car positions evenly spaced from the bottom landing (`0`) to the top (`travel`) \[m\].
pub fn travel_positions(travel: f64, count: usize) -> Vec<f64> {
    let n = count.max(2);
    (0..n).map(|i| travel * i as f64 / (n - 1) as f64).collect()
}

/// Where a natural frequency equals an excitation frequency.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Mode number, 1 for the lowest [-].
    pub mode: usize,
    /// Order of the excitation line [-].
    pub order: f64,
    /// Car position `z` (height above the bottom landing) \[m\].
    pub position_m: f64,
    /// The excitation frequency there \[Hz\].
    pub frequency_hz: f64,
}

/// The Campbell diagram of a frozen model along the travel.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Campbell {
    /// Car positions `z` \[m\] (height above the bottom landing), ascending.
    pub positions_m: Vec<f64>,
    /// The lowest natural frequencies at each position \[Hz\] ([`frozen_frequencies`]).
    pub frequencies_hz: Vec<Vec<f64>>,
    /// Sheave rotation frequency at rated speed `f_rot = r v / (π D)` \[Hz\] (roping factor `r`).
    pub rotation_hz: f64,
    /// The excitation lines: order 1 (rotation), then every torque-ripple order of the drive.
    pub excitations: Vec<ExcitationLine>,
    /// Every crossing of a mode with an excitation line, by mode, then line, then position.
    pub crossings: Vec<Crossing>,
}

/// The Campbell diagram of `model` ([`frozen_frequencies`] with `modes` modes per span at
/// `positions` \[m\], ascending) with the excitation lines of the sheave turning at `rotation_hz`
/// \[Hz\] (at rated speed: `Installation::sheave_rotation_hz`, `r v / (π D)`): order 1 and the
/// torque-ripple orders of the drive ([`DriveModel::excitation_lines`]; a rigid sheave has no ripple
/// in the model; its rotation line is still drawn, as the order a runout would excite).
pub fn campbell(
    cache: &ModeCache,
    model: &Model,
    modes: usize,
    positions: &[f64],
    rotation_hz: f64,
) -> Result<Campbell, SimError> {
    if !(rotation_hz.is_finite() && rotation_hz > 0.0) {
        return Err(SimError::InvalidSettings(format!(
            "sheave rotation frequency {rotation_hz} Hz: must be positive and finite"
        )));
    }
    if positions.windows(2).any(|p| p[1] <= p[0]) {
        return Err(SimError::InvalidSettings(
            "Campbell positions must be strictly ascending".into(),
        ));
    }
    let frequencies_hz = frozen_frequencies(cache, model, modes, positions)?;
    let excitations = model.drive.excitation_lines(rotation_hz);
    let count = frequencies_hz.iter().map(Vec::len).min().unwrap_or(0);
    let mut crossings = Vec::new();
    for mode in 0..count {
        let f: Vec<f64> = frequencies_hz.iter().map(|x| x[mode]).collect();
        for e in &excitations {
            for z in crossings_of(positions, &f, e.frequency_hz) {
                crossings.push(Crossing {
                    mode: mode + 1,
                    order: e.order,
                    position_m: z,
                    frequency_hz: e.frequency_hz,
                });
            }
        }
    }
    Ok(Campbell {
        positions_m: positions.to_vec(),
        frequencies_hz,
        rotation_hz,
        excitations,
        crossings,
    })
}

/// Abscissae where the piecewise-linear curve `(x, y)` equals `level`: linear interpolation inside
/// every interval whose end values lie on opposite sides, and every sample exactly at the level
/// (once), ascending.
pub fn crossings_of(x: &[f64], y: &[f64], level: f64) -> Vec<f64> {
    let n = x.len().min(y.len());
    let mut out = Vec::new();
    for i in 0..n {
        let d0 = y[i] - level;
        if d0 == 0.0 {
            out.push(x[i]);
            continue;
        }
        if i + 1 < n {
            let d1 = y[i + 1] - level;
            if d0 * d1 < 0.0 {
                out.push(x[i] + (x[i + 1] - x[i]) * d0 / (d0 - d1));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::PiDrive;

    #[test]
    fn crossings_interpolate_linearly_and_count_grid_hits_once() {
        // A line from (0, 0) to (10, 10) crosses the level 2.5 at x = 2.5 exactly (linear
        // interpolation is exact on a line); a V touching the level at a sample is one crossing.
        let x = [0.0, 10.0];
        assert_eq!(crossings_of(&x, &[0.0, 10.0], 2.5), vec![2.5]);
        let x = [0.0, 1.0, 2.0];
        assert_eq!(crossings_of(&x, &[3.0, 1.0, 3.0], 1.0), vec![1.0]);
        assert_eq!(crossings_of(&x, &[3.0, 1.0, 3.0], 2.0), vec![0.5, 1.5]);
        assert!(crossings_of(&x, &[3.0, 1.0, 3.0], 0.5).is_empty());
    }

    fn seed_like() -> RopeSystem {
        RopeSystem {
            m: 390.0,
            rho: 0.58,
            ea: 6.0e6,
            eta: 0.003,
            rho_c: 0.0,
            travel: 108.0,
            l_top: 5.0,
            l_pit: 5.0,
            f: 0.0,
            c_car: 1000.0,
        }
    }

    #[test]
    fn a_free_sheave_adds_one_rigid_body_mode_that_is_skipped() {
        // With K_i = 0 the coupled system turns freely (the rigid shift of both spans and the rim has
        // no stiffness): one of the 2N + 1 eigenvalues is zero to rounding (the solver's rounding,
        // a few 1e-16 of the largest); it is skipped, and the lowest reported frequency is that of a
        // flexible mode, well above the skipped one.
        let car = seed_like();
        let cwt = car.counterweight_side(360.0, 4.0);
        let drive = DriveModel::SpeedLoop(PiDrive {
            m_s: 61.0,
            k_p: 3000.0,
            k_i: 0.0,
            radius: 0.32,
            eccentricity: 0.0,
            eccentricity_phase: 0.0,
            ripple: vec![],
        });
        let free = Model {
            car: car.clone(),
            cwt: Some(cwt.clone()),
            drive: drive.clone(),
        };
        let f = frozen_frequencies(&ModeCache::new(), &free, 8, &[50.0]).unwrap();
        assert_eq!(f[0].len(), CAMPBELL_MODES);
        assert!(f[0][0] > 0.5, "lowest non-trivial {:?}", f[0]);
        let g = Galerkin::new(8);
        let asm = coupled_frozen(&g, &car, &cwt, &drive, 63.0, 54.0);
        let raw = pencil_hz(asm.n, &asm.m, &asm.k, 0).unwrap();
        assert_eq!(raw.len(), 2 * 8 + 1);
        let top = raw[raw.len() - 1];
        assert!(raw[0] < 1e-6 * top, "rigid-body mode {} Hz", raw[0]);
        assert!(raw[1] > 0.5, "one zero mode only: {raw:?}");
        let skipped = coupled_hz(&g, &car, &cwt, &drive, 63.0, 54.0).unwrap();
        assert_eq!(skipped, raw[1..], "the zero mode is the one skipped");
    }

    #[test]
    fn positions_outside_the_travel_are_errors() {
        let m = Model::car_only(&seed_like());
        assert!(frozen_frequencies(&ModeCache::new(), &m, 8, &[-1.0]).is_err());
        assert!(frozen_frequencies(&ModeCache::new(), &m, 8, &[108.5]).is_err());
        assert!(frozen_frequencies(&ModeCache::new(), &m, 8, &[f64::NAN]).is_err());
        assert!(frozen_frequencies(&ModeCache::new(), &m, 0, &[1.0]).is_err());
        assert!(campbell(&ModeCache::new(), &m, 8, &[2.0, 1.0], 3.0).is_err());
        assert!(campbell(&ModeCache::new(), &m, 8, &[1.0, 2.0], 0.0).is_err());
    }
}
