//! Benchmarks of the vibration simulator: one seed trip (`simulate_trip`) and the cost of one
//! generalised-α step for N = 4, 8, 16, 32 modes (`step_cost`).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use hoistopt::motion::{Jerks, Profile};
use hoistopt::problem::{ModelSettings, TravelDirection};
use hoistopt::sim::{
    effective_settings, simulate_system, GenAlpha, Integrator, RopeSystem, SpanState,
    DEFAULT_RHO_INF,
};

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

fn simulate_trip(c: &mut Criterion) {
    // The seed trip: 108 m, 6 m/s, 1 m/s², 0.5 m/s³ (26 s) plus the 2 s default tail, N = 8, h = 0.002 s
    // (the automatic step rule keeps 0.002 s for this damped system).
    let sys = seed_system();
    let profile = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
    let settings = effective_settings(&sys, &profile, &ModelSettings::default());
    c.bench_function("simulate_trip", |b| {
        b.iter(|| {
            let r = simulate_system(
                black_box(&sys),
                &profile,
                TravelDirection::Up,
                &settings,
                DEFAULT_RHO_INF,
            )
            .unwrap();
            black_box(r.summary.peak_accel_vib)
        })
    });
}

fn step_cost(c: &mut Criterion) {
    let sys = seed_system();
    let mut group = c.benchmark_group("step_cost");
    for &n in &[4usize, 8, 16, 32] {
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, &n| {
            let p = GenAlpha::chung_hulbert(DEFAULT_RHO_INF).unwrap();
            let mut it = Integrator::new(&sys, n, 0.002, p);
            it.set_static(SpanState::at_rest(60.0)).unwrap();
            // A moving span so that B, D, E all contribute (dense, non-symmetric effective matrix).
            let mut l = 60.0;
            bch.iter(|| {
                l -= 6.0 * 0.002;
                if l < 6.0 {
                    l = 110.0;
                }
                it.step(black_box(SpanState { l, v: -6.0, a: 0.0 }))
                    .unwrap();
                black_box(it.q()[0])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, simulate_trip, step_cost);
criterion_main!(benches);
