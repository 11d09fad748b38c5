//! The drive model (`hoistopt::sim::DriveModel`, docs/model.md §8) and the installation's sheave
//! rotation frequency: the Campbell excitation lines as multiples of the rotation frequency, the
//! frozen drive's damper dropping out of the undamped system, the rigid-body mode of a free sheave,
//! and `f_rot = r v / (π D)` for 1:1 and 2:1 roping.

use hoistopt::problem::Problem;
use hoistopt::sim::modes::frozen_frequencies;
use hoistopt::sim::{DriveModel, ModeCache, Model, PiDrive, RippleForce, RopeSystem};
use hoistopt::traction::Roping;
use std::f64::consts::PI;

/// Seed-like per-rope car side (108 m travel, 390 kg, 0.58 kg/m, 6 MN, compensation).
fn car() -> RopeSystem {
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
        c_car: 1500.0,
    }
}

/// A PI drive per rope: 61 kg reflected sheave, 0.32 m radius, 50 µm runout, ripple harmonics of
/// orders 6 (twice), 12 and 0 (a constant torque offset, no line).
fn pi_drive(k_p: f64, k_i: f64) -> PiDrive {
    let ripple = |order: f64| RippleForce {
        order,
        amplitude: 10.0,
        phase: 0.3,
    };
    PiDrive {
        m_s: 61.0,
        k_p,
        k_i,
        radius: 0.32,
        eccentricity: 5e-5,
        eccentricity_phase: 0.0,
        ripple: vec![ripple(6.0), ripple(6.0), ripple(12.0), ripple(0.0)],
    }
}

#[test]
fn excitation_lines_are_the_orders_of_the_sheave_rotation() {
    // A harmonic of order k per revolution excites at k f_rot (model.md §8.9): the runout at order
    // 1, each distinct positive ripple order once. f_rot of the seed: 6 m/s / (π 0.64 m).
    let f_rot = 6.0 / (PI * 0.64);
    let lines = DriveModel::SpeedLoop(pi_drive(4000.0, 5e5)).excitation_lines(f_rot);
    let got: Vec<(f64, &str)> = lines.iter().map(|l| (l.order, l.source)).collect();
    assert_eq!(
        got,
        vec![(1.0, "eccentricity"), (6.0, "ripple"), (12.0, "ripple")]
    );
    for l in &lines {
        // A product of two numbers: rounding only (observed 0; 1e-15 relative allowed).
        assert!((l.frequency_hz - l.order * f_rot).abs() <= 1e-15 * l.order * f_rot);
    }
    // Without a runout the order-1 line is the rotation; a rigid sheave has only that line.
    let round = DriveModel::SpeedLoop(PiDrive {
        eccentricity: 0.0,
        ..pi_drive(4000.0, 5e5)
    });
    assert_eq!(round.excitation_lines(f_rot)[0].source, "rotation");
    let rigid = DriveModel::Rigid.excitation_lines(f_rot);
    assert_eq!(rigid.len(), 1);
    assert_eq!((rigid[0].order, rigid[0].source), (1.0, "rotation"));
}

#[test]
fn the_speed_loop_damper_drops_out_of_the_frozen_system() {
    // The undamped frozen system keeps K_i (the loop spring) and drops K_p (a damper, model.md
    // §8.9): its frequencies are the same for any K_p, to rounding (observed identical; 1e-12
    // relative allowed), and change with K_i (a stiffer loop spring raises the lowest mode).
    let c = car();
    let w = c.counterweight_side(360.0, 4.0);
    let model = |d: PiDrive| Model {
        car: c.clone(),
        cwt: Some(w.clone()),
        drive: DriveModel::SpeedLoop(d),
    };
    let z = [0.0, 54.0, 108.0];
    let cache = ModeCache::new();
    let f0 = frozen_frequencies(&cache, &model(pi_drive(0.0, 5e5)), 8, &z).unwrap();
    let f1 = frozen_frequencies(&cache, &model(pi_drive(1e6, 5e5)), 8, &z).unwrap();
    for (a, b) in f0.iter().flatten().zip(f1.iter().flatten()) {
        assert!((a - b).abs() <= 1e-12 * a, "{a} Hz against {b} Hz");
    }
    let stiff = frozen_frequencies(&cache, &model(pi_drive(0.0, 5e6)), 8, &z).unwrap();
    assert!(stiff[1][0] > f0[1][0], "{} <= {}", stiff[1][0], f0[1][0]);
    let frozen = DriveModel::SpeedLoop(pi_drive(4000.0, 5e5)).frozen();
    assert_eq!(
        frozen.speed_loop().map(|d| (d.k_p, d.k_i)),
        Some((0.0, 5e5))
    );
    // One rigid-body mode for a free sheave (both spans and the rim shift together), none on a
    // loop spring or a rigid sheave.
    assert_eq!(
        DriveModel::SpeedLoop(pi_drive(4000.0, 0.0)).rigid_body_modes(),
        1
    );
    assert_eq!(
        DriveModel::SpeedLoop(pi_drive(4000.0, 5e5)).rigid_body_modes(),
        0
    );
    assert_eq!(DriveModel::Rigid.rigid_body_modes(), 0);
}

#[test]
fn the_sheave_turns_at_the_rope_speed_over_its_circumference() {
    // f_rot = r v / (π D): the rim moves at the rope speed r v (r = 1 for 1:1, 2 for 2:1).
    let p = Problem::from_toml_str(include_str!("../../docs/template.toml")).unwrap();
    let mut inst = p.installation();
    let (v, d) = (p.drive.speed, p.drive.sheave_diameter);
    assert_eq!(inst.roping, Roping::OneToOne);
    let one = inst.sheave_rotation_hz(v);
    // Rounding only (observed 0; 1e-15 relative allowed).
    assert!((one - v / (PI * d)).abs() <= 1e-15 * one, "{one} Hz");
    assert_eq!(inst.roping.to_string(), "1:1");
    assert_eq!(inst.sheave_rotation_formula(), "v / (pi D)");
    inst.roping = Roping::TwoToOne;
    let two = inst.sheave_rotation_hz(v);
    assert!((two - 2.0 * v / (PI * d)).abs() <= 1e-15 * two, "{two} Hz");
    assert_eq!(inst.roping.to_string(), "2:1");
    assert_eq!(inst.sheave_rotation_formula(), "2 v / (pi D)");
}

#[test]
fn an_emergency_stop_needs_a_sheave_to_brake() {
    // The stop takes the speed loop's sheave mass, radius and gains as they are; a rigid sheave
    // has no inertia to brake and is refused, naming the key.
    let d = pi_drive(4000.0, 5e5);
    let b = DriveModel::SpeedLoop(d.clone()).braked_sheave().unwrap();
    assert_eq!(
        (b.m_s, b.radius, b.k_p, b.k_i),
        (d.m_s, d.radius, d.k_p, d.k_i)
    );
    let e = DriveModel::Rigid.braked_sheave().unwrap_err().to_string();
    assert!(e.contains("machine.inertia"), "{e}");
}
