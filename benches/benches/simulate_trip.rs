//! Benchmarks of the vibration simulator and of one design evaluation.
//!
//! - `simulate_trip`: the seed trip (108 m up, one case, N = 8) at the default step 0.002 s
//!   (13 999 steps + the initial state), the reference figure of the performance section.
//! - `simulate_trip_coupled`: the same trip with the counterweight side and the coupled drive
//!   (N = 8 per span and the sheave: 17 unknowns), the same step.
//! - `simulate_trip_auto`: the same trip with the step [`effective_settings`] chooses for this system
//!   (the 80-steps-per-first-period rule shortens it to about 1.5 ms: 18 279 steps); this is what
//!   `hoistopt simulate` runs for the seed problem.
//! - `step_cost/N`: 1000 generalised-α steps of [`Integrator::advance`] (a moving span) for
//!   N = 4, 8, 16, 32 modes with the default kernel; `step_cost_portable/8`, `step_cost_avx2/8`,
//!   `step_cost_avx512/8` for each kernel the CPU supports. Divide by 1000 for the cost per step.
//! - `comfort_evaluate`: the ride-quality analysis of one simulated case (500 Hz signal, analysed at
//!   the search's 256 Hz).
//! - `evaluate_design`: `assess::evaluate` of the seed problem's baseline with the search
//!   settings (4 cases simulated in parallel, then comfort and safety checks) — the cost of one design
//!   evaluation in `hoistopt solve`.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use hoistopt::assess::evaluate;
use hoistopt::comfort::{self, ComfortSettings, RideSignal};
use hoistopt::installation::{Machine, RippleHarmonic as Ripple};
use hoistopt::motion::{Jerks, Profile};
use hoistopt::optimize::solve::search_comfort;
use hoistopt::problem::{ModelSettings, Problem, TravelDirection};
use hoistopt::sim::{
    effective_settings, simulate_model, simulate_system, DriveModel, GenAlpha, Integrator, Kernel,
    ModeCache, Model, RopeSystem, SpanState, DEFAULT_RHO_INF,
};

/// The seed problem file (108 m, 6 m/s, 6 ropes of 0.58 kg/m, baseline 540 kg frame, jerk 0.5).
const SEED_TOML: &str = include_str!("../../problems/seed-108m.toml");

/// The seed-like per-rope system of the verification tests (108 m travel, 390 kg per rope).
fn seed_system() -> RopeSystem {
    RopeSystem {
        m: 390.0,
        rho: 0.58,
        ea: 6e6,
        eta: 0.003,
        rho_c: 0.58,
        travel: 108.0,
        l_top: 5.0,
        l_pit: 5.0,
        f: 500.0,
        c_car: 0.0,
    }
}

fn seed_profile() -> Profile {
    // 108 m, 6 m/s, 1 m/s², 0.5 m/s³: a 26 s trip, plus the 2 s default tail.
    Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap()
}

fn simulate_trip(c: &mut Criterion) {
    // One cache of the Galerkin arrays for every run, as the assessment holds one.
    let cache = &ModeCache::new();
    let sys = seed_system();
    let profile = seed_profile();
    let run = |settings: ModelSettings| {
        move || {
            let r = simulate_system(
                cache,
                black_box(&seed_system()),
                &seed_profile(),
                TravelDirection::Up,
                &settings,
                DEFAULT_RHO_INF,
            )
            .unwrap();
            black_box(r.summary.peak_accel_vib)
        }
    };
    // Default settings exactly (N = 8, h = 0.002 s, tail 2 s).
    let default = ModelSettings::default();
    c.bench_function("simulate_trip", |b| b.iter(run(default)));
    // The same trip with the counterweight side (balance 0.45: (800 + 540 + 450) kg / 6 ropes, top
    // span 4 m) and the coupled drive (J 60 kg m², R 0.32 m, 3 Hz loop, 0.05 mm eccentricity, 1 %
    // sixth-order ripple of 3500 N m): 2N + 1 = 17 unknowns per step.
    let car = seed_system();
    let cwt = car.counterweight_side((800.0 + 540.0 + 450.0) / 6.0, 4.0);
    let machine = Machine {
        inertia: 60.0,
        speed_loop: 3.0,
        speed_loop_damping: 0.7,
        eccentricity: 5e-5,
        eccentricity_phase: 0.0,
        rated_torque: 3500.0,
        ripple: vec![Ripple {
            order: 6.0,
            amplitude: 0.01,
            phase: 0.0,
        }],
    };
    let drive =
        hoistopt::assess::drive_for(&machine, 6.0, 0.32, &car, car.l_bottom(), &cwt, cwt.l_top);
    let model = Model {
        car,
        cwt: Some(cwt),
        drive: DriveModel::SpeedLoop(drive),
    };
    c.bench_function("simulate_trip_coupled", |b| {
        b.iter(|| {
            let r = simulate_model(
                cache,
                black_box(&model),
                &seed_profile(),
                TravelDirection::Up,
                &default,
                DEFAULT_RHO_INF,
            )
            .unwrap();
            black_box(r.summary.peak_accel_vib)
        })
    });
    let auto = effective_settings(cache, &sys, &profile, &default);
    c.bench_function("simulate_trip_auto", |b| b.iter(run(auto)));
}

/// Steps per iteration of the `step_cost` benchmarks (the reported time divided by this is the cost
/// of one step inside a trip).
const STEPS_PER_ITER: usize = 1000;

fn step_bench(bch: &mut criterion::Bencher<'_>, n: usize, kernel: Kernel) {
    let sys = seed_system();
    let p = GenAlpha::chung_hulbert(DEFAULT_RHO_INF).unwrap();
    let mut it = Integrator::new(&sys, n, 0.002, p);
    assert!(it.set_kernel(kernel));
    it.set_static(SpanState::at_rest(60.0)).unwrap();
    // A moving span so that B, D, E all contribute (dense, non-symmetric effective matrix): 6 m/s up
    // from 60 m to 48 m, the same 1000 span states every iteration (built outside the timed loop).
    let sts: Vec<SpanState> = (1..=STEPS_PER_ITER)
        .map(|k| SpanState {
            l: 60.0 - 6.0 * 0.002 * k as f64,
            v: -6.0,
            a: 0.0,
        })
        .collect();
    bch.iter(|| {
        it.advance(black_box(&sts), |_, _| Ok::<(), ()>(()))
            .unwrap();
        black_box(it.q()[0])
    })
}

fn step_cost(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_cost");
    for &n in &[4usize, 8, 16, 32] {
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, &n| {
            step_bench(bch, n, Kernel::detect())
        });
    }
    group.finish();
    for (name, k) in [
        ("step_cost_portable/8", Kernel::Portable),
        ("step_cost_avx2/8", Kernel::Avx2Fma),
        ("step_cost_avx512/8", Kernel::Avx512),
    ] {
        if k.is_supported() {
            c.bench_function(name, |bch| step_bench(bch, 8, k));
        }
    }
}

fn comfort_evaluate(c: &mut Criterion) {
    // One seed case (up, full load) at the default 0.002 s step: a 500 Hz signal, analysed at 256 Hz.
    let problem = Problem::from_toml_str(SEED_TOML).unwrap();
    let sys = seed_system();
    let profile = seed_profile();
    let r = simulate_system(
        &ModeCache::new(),
        &sys,
        &profile,
        TravelDirection::Up,
        &ModelSettings::default(),
        DEFAULT_RHO_INF,
    )
    .unwrap();
    let s = &r.series;
    let settings = search_comfort(&ComfortSettings::default());
    c.bench_function("comfort_evaluate", |b| {
        b.iter(|| {
            let signal = RideSignal {
                t: &s.t,
                car_accel: &s.car_accel,
                car_accel_vib: &s.car_accel_vib,
                velocity: &s.velocity,
            };
            let rep =
                comfort::evaluate(&signal, &profile, &problem.limits.comfort(), &settings).unwrap();
            black_box(rep.vibration_pp_max_mps2)
        })
    });
}

fn evaluate_design(c: &mut Criterion) {
    let problem = Problem::from_toml_str(SEED_TOML).unwrap();
    let design = problem
        .baseline
        .clone()
        .expect("seed problem has a baseline");
    let settings = problem.model;
    let comfort_settings = search_comfort(&ComfortSettings::default());
    c.bench_function("evaluate_design", |b| {
        b.iter(|| {
            let (e, _) =
                evaluate(black_box(&problem), &design, &settings, &comfort_settings).unwrap();
            black_box(e.objective)
        })
    });
}

criterion_group!(
    benches,
    simulate_trip,
    step_cost,
    comfort_evaluate,
    evaluate_design
);
criterion_main!(benches);
