//! The span-adaptive step schedule (`sim::step_schedule`) against converged fixed-step runs.
//!
//! Reference: the same model run with a uniform step of a quarter of the uniform rule's step
//! (`effective_model_settings`), which the generalised-α error `∝ h²` puts 16 × closer to the converged
//! answer than the uniform rule itself. The schedule must reproduce every case's peak car vibration
//! acceleration within 0.5 % while taking far fewer steps.

use crate::hardening::Edit;
use hoistopt::motion::{Jerks, Profile};
use hoistopt::problem::{ModelSettings, Problem, TravelDirection};
use hoistopt::sim::{
    effective_model_settings, simulate_model, simulate_scheduled, step_schedule, Model, RopeSystem,
    StepSchedule, Summary, DEFAULT_RHO_INF,
};

/// The shipped seed problem (counterweight and coupled drive) with the rope damping removed: the
/// paper's own undamped model, where the automatic step rule is strictest.
fn undamped_seed() -> Problem {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/problems/seed-108m.toml"
    ))
    .unwrap();
    let text = text.edit("rope_loss_time = 0.003", "rope_loss_time = 0.0");
    let p = Problem::from_toml_str(&text).unwrap();
    assert_eq!(p.damping.rope_loss_time, 0.0, "the damping was removed");
    p
}

/// Summaries of `model` on `profile` with the schedule and with a uniform quarter of the uniform
/// rule's step, and the uniform rule's step count.
fn against_quarter_step(
    model: &Model,
    profile: &Profile,
    dir: TravelDirection,
    settings: &ModelSettings,
) -> (Summary, Summary, usize) {
    let schedule = step_schedule(
        &hoistopt::sim::ModeCache::new(),
        model,
        profile,
        dir,
        settings,
    );
    let adaptive = simulate_scheduled(
        &hoistopt::sim::ModeCache::new(),
        model,
        profile,
        dir,
        settings,
        &schedule,
        DEFAULT_RHO_INF,
    )
    .unwrap();
    let uniform =
        effective_model_settings(&hoistopt::sim::ModeCache::new(), model, profile, settings);
    let fine = ModelSettings {
        time_step: uniform.time_step / 4.0,
        ..uniform
    };
    let reference = simulate_model(
        &hoistopt::sim::ModeCache::new(),
        model,
        profile,
        dir,
        &fine,
        DEFAULT_RHO_INF,
    )
    .unwrap();
    let uniform_steps =
        StepSchedule::uniform(profile.flight_time() + settings.tail, uniform.time_step).steps();
    (adaptive.summary, reference.summary, uniform_steps)
}

/// The undamped seed problem, all four cases (coupled drive, both spans): peak a_vib within 0.5 % of
/// the quarter-step run (the requirement; observed at most 0.042 %: −0.042, +0.012, −0.027,
/// −0.005 %), in at most half the uniform rule's steps (observed 0.23 of them).
#[test]
fn adaptive_step_matches_a_quarter_step_run_on_the_undamped_seed() {
    let p = undamped_seed();
    let design = p.baseline.clone().unwrap();
    let profile = hoistopt::assess::profile_for(&p, design.jerks).unwrap();
    for case in &p.cases {
        let model = hoistopt::assess::model_for(&p, &design, case).unwrap();
        let (sa, sr, uniform_steps) =
            against_quarter_step(&model, &profile, case.direction, &p.model);
        let (a, r, steps) = (sa.peak_accel_vib, sr.peak_accel_vib, sa.steps);
        let err = (a / r - 1.0).abs();
        assert!(
            err < 5e-3,
            "{}: peak a_vib {a} against {r} at a quarter step ({:.3} %)",
            case.label(),
            100.0 * err
        );
        // The counterweight side runs without its second-mode limit: its sheave tension and the
        // traction ratio within 0.05 % (observed at most 0.008 %).
        let pairs = [
            ("max_tension_cwt", sa.max_tension_cwt, sr.max_tension_cwt),
            (
                "max_traction_ratio",
                sa.max_traction_ratio,
                sr.max_traction_ratio,
            ),
        ];
        for (name, x, y) in pairs {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!(
                (x / y - 1.0).abs() < 5e-4,
                "{}: {name} {x} against {y}",
                case.label()
            );
        }
        assert!(
            (steps as f64) < 0.5 * uniform_steps as f64,
            "{}: {steps} steps against the uniform rule's {uniform_steps}",
            case.label()
        );
    }
}

/// The 500 m, 10 m/s undamped up trip (car side alone): the case the second-mode step criterion was
/// calibrated on (the shortening span pumps the higher modes, which set the peak after arrival), the
/// schedule's worst known case. Observed: 1.57 % low against the quarter-step run (the uniform rule
/// itself: 0.62 % low) in 75 053 steps instead of the uniform rule's 475 194; asserted within 3 % and
/// in at most a quarter of the uniform rule's steps.
#[test]
fn adaptive_step_resolves_the_second_mode_on_the_500m_undamped_up_trip() {
    let sys = RopeSystem {
        m: 390.0,
        rho: 0.58,
        ea: 6e6,
        eta: 0.0,
        rho_c: 0.58,
        travel: 500.0,
        l_top: 5.0,
        l_pit: 2.0,
        f: 333.0,
        c_car: 0.0,
    };
    let profile = Profile::new(500.0, 10.0, 1.2, Jerks::uniform(1.0)).unwrap();
    let model = Model::car_only(&sys);
    let (sa, sr, uniform_steps) = against_quarter_step(
        &model,
        &profile,
        TravelDirection::Up,
        &ModelSettings::default(),
    );
    let (a, r, steps) = (sa.peak_accel_vib, sr.peak_accel_vib, sa.steps);
    let err = (a / r - 1.0).abs();
    assert!(
        err < 3e-2,
        "peak a_vib {a} against {r} at a quarter step ({:.3} %), {steps} steps ({uniform_steps} uniform)",
        100.0 * err
    );
    assert!(
        steps * 4 < uniform_steps,
        "{steps} steps against the uniform rule's {uniform_steps}"
    );
}
