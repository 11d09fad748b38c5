//! One trip: the commanded kinematics step by step ([`ProfileCursor`]), the models that are
//! simulated ([`Model`]), and the step loops that drive the solvers through them ([`run_trip`],
//! [`run_model`]), handing every step's state to an observer ([`StepView`]).

use super::assembly::{self, Excitation, Galerkin, ModeCache, Rim, SpanState};
use super::drive::{coupled_coefficients, DriveModel};
use super::integrator::{AdvanceError, Coefficients, GenAlpha, Solver, StepFailure};
use super::{check_inputs, ModelSettings, RopeSystem, SimError, StepSchedule, TravelDirection};
use crate::motion::{Kinematics, Phase, Profile};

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
const TRIP_BLOCK_STEPS: usize = 64;

/// Run the trip (plus `tail`) and call `observe(k, t, kinematics, span_state, solver)` after the
/// initial state (`k = 0`) and after every step `k = 1 ..= steps`. Settings are used exactly as
/// given. Returns the number of steps. The step loop allocates nothing (its block buffers are
/// allocated once before it).
#[allow(clippy::too_many_arguments)]
pub fn run_trip<F>(
    cache: &ModeCache,
    sys: &RopeSystem,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    schedule: &StepSchedule,
    rho_inf: f64,
    mut observe: F,
) -> Result<usize, SimError>
where
    F: FnMut(usize, f64, &Kinematics, SpanState, &Solver) -> Result<(), SimError>,
{
    let params = check_inputs(sys, profile, settings, rho_inf)?;
    let steps = schedule.steps();
    let g = cache.get(settings.modes);
    let mut it = Solver::new(g.single_family(), schedule.min_step(), params);
    let mut cursor = ProfileCursor::new(profile);
    let k0 = cursor.state(0.0);
    let st0 = sys.span_state(&k0, direction);
    let coeffs = |st: SpanState| {
        let mut co = Coefficients::default();
        assembly::span_coefficients(sys, st, Excitation::default(), 0, &mut co);
        co
    };
    // model.md §4: static equilibrium with v = a = 0 at the first landing.
    it.set_static(&coeffs(SpanState::at_rest(st0.l)))
        .map_err(|e| non_finite(0.0, e))?;
    observe(0, 0.0, &k0, st0, &it)?;
    // Blocks of steps: the commanded kinematics of a block first, then the integrator advances
    // through it (`Solver::advance` overlaps the factorisations with the state chain).
    let mut kins: Vec<(f64, Kinematics)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
    let mut sts: Vec<SpanState> = Vec::with_capacity(TRIP_BLOCK_STEPS);
    let mut cos: Vec<Coefficients> = Vec::with_capacity(TRIP_BLOCK_STEPS);
    for b in schedule.blocks(TRIP_BLOCK_STEPS) {
        it.set_step(b.segment.h);
        kins.clear();
        sts.clear();
        cos.clear();
        for k in b.first..=b.last {
            let t = b.segment.time(k);
            let kin = cursor.state(t);
            let st = sys.span_state(&kin, direction);
            sts.push(st);
            cos.push(coeffs(st));
            kins.push((t, kin));
        }
        it.advance(&cos, |i, it| {
            let (t, kin) = &kins[i];
            observe(b.first + i, *t, kin, sts[i], it)
        })
        .map_err(|e| match e {
            AdvanceError::Step(i, f) => non_finite(kins[i].0, f),
            AdvanceError::Observer(_, e) => e,
        })?;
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

/// What is simulated: the car side, optionally the counterweight side and the coupled drive.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Car side (per rope).
    pub car: RopeSystem,
    /// Counterweight side (model.md §8.1); `None`: the car side alone (model.md §§1–7).
    pub cwt: Option<RopeSystem>,
    /// The drive at the sheave ([`DriveModel`]); one with a rim unknown (the coupled speed loop,
    /// model.md §8.3) requires `cwt`.
    pub drive: DriveModel,
}

impl Model {
    /// The car side alone with a rigid sheave (model.md §§1–7).
    pub fn car_only(car: &RopeSystem) -> Model {
        Model {
            car: car.clone(),
            cwt: None,
            drive: DriveModel::Rigid,
        }
    }
}

/// One step's state as the outputs see it (car side, rim, eccentricity, counterweight tensions).
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    /// Car-side span state.
    pub cst: SpanState,
    /// Counterweight-side span state (meaningless without a counterweight).
    pub wst: SpanState,
    /// Departure-point excitation `δ, δ̇, δ̈` (the eccentricity).
    pub exc: Excitation,
    /// Rim motion, car-side view (`w, ẇ, ẅ`).
    pub rim: Rim,
    /// Car-side coordinates `q` \[m\].
    pub q: &'a [f64],
    /// `q̇` [m/s].
    pub qd: &'a [f64],
    /// `q̈` [m/s²].
    pub qdd: &'a [f64],
    /// Counterweight side: tension at the sheave and at the counterweight per rope \[N\].
    pub cwt: Option<(f64, f64)>,
}

pub(super) fn opposite(d: TravelDirection) -> TravelDirection {
    match d {
        TravelDirection::Up => TravelDirection::Down,
        TravelDirection::Down => TravelDirection::Up,
    }
}

/// Run a trip of `model` (plus `tail`) and call `observe(k, t, kinematics, view)` after the initial
/// state (`k = 0`) and after every step. The car side alone runs one `N`-mode solver; with a
/// counterweight and a rigid sheave the two sides are independent and run two (in lock-step); with
/// the coupled drive one solver of `2N + 1` unknowns `(q, w, p)` ([`Galerkin::coupled_family`]).
/// Initial state: each side in static equilibrium, `w = ẇ = 0` (model.md §8.4). Settings are used
/// exactly as given; returns the number of steps.
#[allow(clippy::too_many_arguments)]
pub fn run_model<F>(
    cache: &ModeCache,
    model: &Model,
    profile: &Profile,
    direction: TravelDirection,
    settings: &ModelSettings,
    schedule: &StepSchedule,
    rho_inf: f64,
    mut observe: F,
) -> Result<usize, SimError>
where
    F: FnMut(usize, f64, &Kinematics, &StepView<'_>) -> Result<(), SimError>,
{
    let params = check_inputs(&model.car, profile, settings, rho_inf)?;
    let car = &model.car;
    let dr = &model.drive;
    let cw = match &model.cwt {
        None if !dr.has_rim() => {
            return run_trip(
                cache,
                car,
                profile,
                direction,
                settings,
                schedule,
                rho_inf,
                |k, t, kin, st, it| {
                    let view = StepView {
                        cst: st,
                        wst: st,
                        exc: Excitation::default(),
                        rim: Rim::default(),
                        q: it.q(),
                        qd: it.qd(),
                        qdd: it.qdd(),
                        cwt: None,
                    };
                    observe(k, t, kin, &view)
                },
            )
        }
        None => {
            return Err(SimError::InvalidSystem(
                "a coupled drive needs the counterweight side".into(),
            ))
        }
        Some(cw) => cw,
    };
    cw.validate()?;
    dr.validate()?;
    let n = settings.modes;
    let g = cache.get(n);
    let dirw = opposite(direction);
    let mut cursor = ProfileCursor::new(profile);
    let k0 = cursor.state(0.0);
    let (c0, w0) = (car.span_state(&k0, direction), cw.span_state(&k0, dirw));
    let sides = TwoSides {
        car,
        cw,
        g: &g,
        direction,
        dirw,
        schedule,
        params,
        h: schedule.min_step(),
        n,
        k0,
        c0,
        w0,
    };
    if dr.has_rim() {
        sides.run_coupled(dr, &mut cursor, &mut observe)?;
    } else {
        sides.run_rigid(&mut cursor, &mut observe)?;
    }
    Ok(schedule.steps())
}

/// What the two-side runs of [`run_model`] share: both sides, the arrays, the steps and the initial
/// kinematics and span states.
struct TwoSides<'a> {
    car: &'a RopeSystem,
    cw: &'a RopeSystem,
    g: &'a Galerkin,
    direction: TravelDirection,
    dirw: TravelDirection,
    schedule: &'a StepSchedule,
    params: GenAlpha,
    /// First step \[s\].
    h: f64,
    n: usize,
    k0: Kinematics,
    c0: SpanState,
    w0: SpanState,
}

/// The error of a block's [`Solver::advance`]: a failed step at its time, or the observer's error.
fn advance_error(kins: &[(f64, Kinematics)], e: AdvanceError<SimError>) -> SimError {
    match e {
        AdvanceError::Step(i, f) => non_finite(kins[i].0, f),
        AdvanceError::Observer(_, e) => e,
    }
}

impl TwoSides<'_> {
    /// The counterweight side's tensions at the sheave and at the counterweight for its state
    /// `p, ṗ, p̈` at `wst`, with the rim motion `rim` of the car-side view.
    #[allow(clippy::too_many_arguments)]
    fn cwt_tensions(
        &self,
        wst: SpanState,
        exc: Excitation,
        rim: Rim,
        p: &[f64],
        pd: &[f64],
        pdd: &[f64],
    ) -> (f64, f64) {
        let side = Rim {
            w: -rim.w,
            wd: -rim.wd,
            wdd: -rim.wdd,
        };
        (
            assembly::sheave_tension(self.g, self.cw, wst, exc, side, p, pd, pdd),
            assembly::car_tension(self.cw, wst, exc, side, pd, pdd),
        )
    }

    /// Two independent sides on a rigid sheave, one solver each, in lock-step.
    fn run_rigid<F>(&self, cursor: &mut ProfileCursor, observe: &mut F) -> Result<(), SimError>
    where
        F: FnMut(usize, f64, &Kinematics, &StepView<'_>) -> Result<(), SimError>,
    {
        let TwoSides {
            car,
            cw,
            g,
            direction,
            dirw,
            schedule,
            params,
            h,
            k0,
            c0,
            w0,
            ..
        } = *self;
        let mut kins: Vec<(f64, Kinematics)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        let mut sts: Vec<(SpanState, SpanState, Excitation)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        let mut cos: Vec<Coefficients> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        let mut cos_w: Vec<Coefficients> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        let mut tw: Vec<(f64, f64)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        // Two independent sides on a rigid sheave.
        let side = |sys: &RopeSystem, st: SpanState| {
            let mut co = Coefficients::default();
            assembly::span_coefficients(sys, st, Excitation::default(), 0, &mut co);
            co
        };
        let mut ic = Solver::new(g.single_family(), h, params);
        let mut iw = Solver::new(g.single_family(), h, params);
        ic.set_static(&side(car, SpanState::at_rest(c0.l)))
            .map_err(|e| non_finite(0.0, e))?;
        iw.set_static(&side(cw, SpanState::at_rest(w0.l)))
            .map_err(|e| non_finite(0.0, e))?;
        let exc0 = Excitation::default();
        let t0 = self.cwt_tensions(w0, exc0, Rim::default(), iw.q(), iw.qd(), iw.qdd());
        let view = StepView {
            cst: c0,
            wst: w0,
            exc: exc0,
            rim: Rim::default(),
            q: ic.q(),
            qd: ic.qd(),
            qdd: ic.qdd(),
            cwt: Some(t0),
        };
        observe(0, 0.0, &k0, &view)?;
        for b in schedule.blocks(TRIP_BLOCK_STEPS) {
            ic.set_step(b.segment.h);
            iw.set_step(b.segment.h);
            kins.clear();
            sts.clear();
            cos.clear();
            cos_w.clear();
            tw.clear();
            for k in b.first..=b.last {
                let t = b.segment.time(k);
                let kin = cursor.state(t);
                let (cst, wst) = (car.span_state(&kin, direction), cw.span_state(&kin, dirw));
                cos.push(side(car, cst));
                cos_w.push(side(cw, wst));
                sts.push((cst, wst, exc0));
                kins.push((t, kin));
            }
            iw.advance(&cos_w, |i, it| {
                tw.push(self.cwt_tensions(
                    sts[i].1,
                    exc0,
                    Rim::default(),
                    it.q(),
                    it.qd(),
                    it.qdd(),
                ));
                Ok(())
            })
            .map_err(|e| advance_error(&kins, e))?;
            ic.advance(&cos, |i, it| {
                let (t, kin) = &kins[i];
                let view = StepView {
                    cst: sts[i].0,
                    wst: sts[i].1,
                    exc: exc0,
                    rim: Rim::default(),
                    q: it.q(),
                    qd: it.qd(),
                    qdd: it.qdd(),
                    cwt: Some(tw[i]),
                };
                observe(b.first + i, *t, kin, &view)
            })
            .map_err(|e| advance_error(&kins, e))?;
        }
        Ok(())
    }

    /// The two sides coupled through the sheave on the drive `d` (one with a rim unknown,
    /// [`DriveModel::has_rim`]): one solver of `2N + 1` unknowns.
    fn run_coupled<F>(
        &self,
        d: &DriveModel,
        cursor: &mut ProfileCursor,
        observe: &mut F,
    ) -> Result<(), SimError>
    where
        F: FnMut(usize, f64, &Kinematics, &StepView<'_>) -> Result<(), SimError>,
    {
        let TwoSides {
            car,
            cw,
            g,
            direction,
            dirw,
            schedule,
            params,
            h,
            n,
            k0,
            c0,
            w0,
        } = *self;
        let mut kins: Vec<(f64, Kinematics)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        let mut sts: Vec<(SpanState, SpanState, Excitation)> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        let mut cos: Vec<Coefficients> = Vec::with_capacity(TRIP_BLOCK_STEPS);
        // The coefficients written in place (into the block's buffer in the loop below).
        let coupled_into = |kin: &Kinematics, cst, wst, ripple: bool, co: &mut Coefficients| {
            let exc = d.excitation(kin.s, kin.v, kin.a);
            let f_r = if ripple { d.ripple_force(kin.s) } else { 0.0 };
            coupled_coefficients(car, cst, cw, wst, d, exc, f_r, co);
            exc
        };
        let coupled = |kin: &Kinematics, cst, wst, ripple: bool| {
            let mut co = Coefficients::default();
            let exc = coupled_into(kin, cst, wst, ripple, &mut co);
            (co, exc)
        };
        let mut it = Solver::new(g.coupled_family(), h, params);
        // Static equilibrium of each side with the brake holding the sheave (no excitation):
        // the feed-forward balances the sheave row, so w = 0 to rounding.
        let rest = Kinematics {
            s: k0.s,
            v: 0.0,
            a: 0.0,
            j: 0.0,
        };
        let (co_rest, _) = coupled(
            &rest,
            SpanState::at_rest(c0.l),
            SpanState::at_rest(w0.l),
            false,
        );
        it.set_static(&co_rest).map_err(|e| non_finite(0.0, e))?;
        let mut x0 = it.q().to_vec();
        x0[n] = 0.0;
        let (co0, exc0) = coupled(&k0, c0, w0, true);
        it.set_state(&co0, &x0, &vec![0.0; 2 * n + 1])
            .map_err(|e| non_finite(0.0, e))?;
        // The rim motion and the counterweight-side tensions of the state of `it`.
        let rim_and_cwt = |it: &Solver, wst, exc: Excitation| {
            let (x, xd, xdd) = (it.q(), it.qd(), it.qdd());
            let rim = Rim {
                w: x[n],
                wd: xd[n],
                wdd: xdd[n],
            };
            let p = n + 1..2 * n + 1;
            let tw = self.cwt_tensions(wst, exc, rim, &x[p.clone()], &xd[p.clone()], &xdd[p]);
            (rim, tw)
        };
        {
            let (rim, tw0) = rim_and_cwt(&it, w0, exc0);
            let view = StepView {
                cst: c0,
                wst: w0,
                exc: exc0,
                rim,
                q: &it.q()[..n],
                qd: &it.qd()[..n],
                qdd: &it.qdd()[..n],
                cwt: Some(tw0),
            };
            observe(0, 0.0, &k0, &view)?;
        }
        for b in schedule.blocks(TRIP_BLOCK_STEPS) {
            it.set_step(b.segment.h);
            kins.clear();
            sts.clear();
            cos.clear();
            for k in b.first..=b.last {
                let t = b.segment.time(k);
                let kin = cursor.state(t);
                let (cst, wst) = (car.span_state(&kin, direction), cw.span_state(&kin, dirw));
                cos.push(Coefficients::default());
                let co = cos.last_mut().expect("just pushed");
                let exc = coupled_into(&kin, cst, wst, true, co);
                sts.push((cst, wst, exc));
                kins.push((t, kin));
            }
            it.advance(&cos, |i, it| {
                let (t, kin) = &kins[i];
                let (cst, wst, exc) = sts[i];
                let (rim, tw) = rim_and_cwt(it, wst, exc);
                let view = StepView {
                    cst,
                    wst,
                    exc,
                    rim,
                    q: &it.q()[..n],
                    qd: &it.qd()[..n],
                    qdd: &it.qdd()[..n],
                    cwt: Some(tw),
                };
                observe(b.first + i, *t, kin, &view)
            })
            .map_err(|e| advance_error(&kins, e))?;
        }
        Ok(())
    }
}
