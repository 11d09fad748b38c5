//! Benchmarks of the span-adaptive step: the seed problem as `simulate` runs it (counterweight and
//! coupled drive, the baseline design, all four cases through `assess::simulate`, which applies the
//! span-adaptive step schedule), with the shipped rope loss time of 3 ms (`seed_cases`) and
//! undamped (`seed_cases_undamped`, the paper's own model, where the automatic step rule is
//! strictest). The figure that counts is the ratio of the two medians of one run.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use hoistopt::assess::simulate;
use hoistopt::problem::Problem;

/// The seed problem file (108 m, 6 m/s, counterweight, coupled drive, baseline design).
const SEED_TOML: &str = include_str!("../../problems/seed-108m.toml");

fn four_cases(p: &Problem) -> f64 {
    let d = p.baseline.clone().expect("the seed problem has a baseline");
    p.cases
        .iter()
        .map(|c| {
            simulate(p, &d, c, &p.model)
                .expect("the seed cases simulate")
                .summary
                .peak_accel_vib
        })
        .sum()
}

fn step_schedule(c: &mut Criterion) {
    let damped = Problem::from_toml_str(SEED_TOML).expect("the seed problem parses");
    let undamped = Problem::from_toml_str(
        &SEED_TOML.replace("rope_loss_time = 0.003", "rope_loss_time = 0.0"),
    )
    .expect("the undamped seed problem parses");
    assert_eq!(undamped.damping.rope_loss_time, 0.0);
    let mut g = c.benchmark_group("step_schedule");
    g.sample_size(20);
    g.bench_function("seed_cases", |b| b.iter(|| four_cases(black_box(&damped))));
    g.bench_function("seed_cases_undamped", |b| {
        b.iter(|| four_cases(black_box(&undamped)))
    });
    g.finish();
}

criterion_group!(benches, step_schedule);
criterion_main!(benches);
