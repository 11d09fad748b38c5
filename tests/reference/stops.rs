//! The emergency stop and the car at the landing (docs/model.md §11): the stop's stiff-rope limit
//! against the closed-form rigid-body stop, the landing sink against `ΔQ g l / (n EA)`, the bounce
//! frequency against `β tan β = rho l / m_e`.

use hoistopt::landing::{ring_down, static_shift};
use hoistopt::motion::{Jerks, Profile};
use hoistopt::problem::{TravelDirection, G};
use hoistopt::sim::stop::{passing_time, simulate_stop, StopEnd, StopInput};
use hoistopt::sim::{modal_frequencies, DriveModel, Model, PiDrive, RopeSystem};
use std::f64::consts::PI;

/// A car side of travel `h` \[m\], full compensation (`rho_c = rho`, so `M_c*` does not change with
/// the span), per rope: car `m` \[kg\], `EA` \[N\], loss time `eta` \[s\].
fn car(h: f64, m: f64, ea: f64, eta: f64) -> RopeSystem {
    RopeSystem {
        m,
        rho: 0.58,
        ea,
        eta,
        rho_c: 0.58,
        travel: h,
        l_top: 5.0,
        l_pit: 2.0,
        f: 500.0,
        c_car: 0.0,
    }
}

/// A drive with sheave mass `m_s` \[kg\] per rope on a 2 Hz loop (damping 0.7) over the departure
/// masses, radius 0.32 m, no eccentricity or ripple.
fn drive(m_s: f64, m_tot: f64) -> PiDrive {
    let w = 2.0 * PI * 2.0;
    PiDrive {
        m_s,
        k_p: 2.0 * 0.7 * m_tot * w,
        k_i: m_tot * w * w,
        radius: 0.32,
        eccentricity: 0.0,
        eccentricity_phase: 0.0,
        ripple: vec![],
    }
}

/// `M* = m_e + rho l` of a side at span `l` \[kg\].
fn m_star(s: &RopeSystem, l: f64) -> f64 {
    s.m_e(l) + s.rho * l
}

/// The rigid-body stop of docs/model.md §11.3: rim speed `v0` [m/s] at the command, gravity's
/// acceleration along the motion `a_g` [m/s²], full brake retardation `b = F_b / M` [m/s²], delay
/// `t_d` \[s\], linear torque rise `t_r` \[s\]: (stopping distance \[m\], stopping time \[s\],
/// full-torque retardation [m/s²]). Closed form, phase by phase: free (`a_g`), rising
/// (`a_g − b τ / t_r`, speed `v_1 + a_g τ − b τ² / (2 t_r)`, travel `v_1 τ + a_g τ² / 2 − b τ³ /
/// (6 t_r)`, stopping inside the rise at the positive root of the speed), full torque
/// (`a_g − b`).
fn rigid_stop(v0: f64, a_g: f64, b: f64, t_d: f64, t_r: f64) -> (f64, f64, f64) {
    let v1 = v0 + a_g * t_d;
    let s1 = v0 * t_d + 0.5 * a_g * t_d * t_d;
    let dec = b - a_g;
    if t_r == 0.0 {
        return (s1 + v1 * v1 / (2.0 * dec), t_d + v1 / dec, dec);
    }
    let v2 = v1 + a_g * t_r - 0.5 * b * t_r;
    if v2 > 0.0 {
        let s2 = v1 * t_r + 0.5 * a_g * t_r * t_r - b * t_r * t_r / 6.0;
        return (s1 + s2 + v2 * v2 / (2.0 * dec), t_d + t_r + v2 / dec, dec);
    }
    // Held inside the rise: b τ² / (2 t_r) − a_g τ − v_1 = 0.
    let tau = (a_g + (a_g * a_g + 2.0 * b * v1 / t_r).sqrt()) * t_r / b;
    let s2 = v1 * tau + 0.5 * a_g * tau * tau - b * tau.powi(3) / (6.0 * t_r);
    (s1 + s2, t_d + tau, dec)
}

#[test]
fn stiff_rope_stop_is_the_rigid_body_stop() {
    // Ropes 1000 times stiffer than steel wire (EA 6 GN) with a loss time that damps their first
    // mode (ζ ≈ 0.6): the stop is a rigid body of mass M = m_s + M_c* + M_w* per rope under the
    // out-of-balance force (M_c* − M_w*) g, free for the delay, then the brake force
    // F_b = T_b / (n R), at once or rising linearly over t_r. Closed form: docs/model.md §11.3
    // (constant acceleration in the free and the full-torque phase, linearly falling in the rise).
    // The speed at the command is the simulation's own (the 2 Hz loop leaves mm/s of error).
    // Observed (three stops with the step brake): distance within 9.6e-5, time within 6.0e-5, mean
    // retardation within 1.2e-4 relative; with a 0.1 s rise (two stops) and with a 2 s rise that
    // outlasts the stop: distance within 7.9e-5, time within 3.7e-5. Tolerances 3e-4, 2e-4, 4e-4.
    let h = 40.0;
    let profile = Profile::new(h, 4.0, 1.0, Jerks::uniform(1.0)).unwrap();
    let ropes = 6.0;
    let t_b = 7000.0;
    let t_d = 0.2;
    for (dir, m_car, m_cwt, t_r) in [
        (TravelDirection::Up, 250.0, 400.0, 0.0),
        (TravelDirection::Down, 500.0, 400.0, 0.0),
        (TravelDirection::Up, 500.0, 400.0, 0.0),
        (TravelDirection::Up, 250.0, 400.0, 0.1),
        (TravelDirection::Down, 500.0, 400.0, 0.1),
        // A rise longer than the stop (held about 1.6 s into a 2 s rise): the rim is held while
        // the torque still rises.
        (TravelDirection::Up, 500.0, 400.0, 2.0),
    ] {
        let c = car(h, m_car, 6e9, 0.003);
        let w = c.counterweight_side(m_cwt, 4.0);
        let (l0, lw0) = match dir {
            TravelDirection::Up => (c.l_bottom(), w.l_top),
            TravelDirection::Down => (c.l_top, w.l_bottom()),
        };
        let m_s = 40.0;
        let m_tot = m_s + m_star(&c, l0) + m_star(&w, lw0);
        let model = Model {
            car: c.clone(),
            cwt: Some(w.clone()),
            drive: DriveModel::SpeedLoop(drive(m_s, m_tot)),
        };
        let t_c = passing_time(&profile, dir, 20.0).unwrap();
        let limit = |_v: f64| 100.0;
        let run = simulate_stop(&StopInput {
            model: &model,
            profile: &profile,
            direction: dir,
            ropes,
            brake_torque: t_b,
            brake_delay: t_d,
            brake_rise: t_r,
            t_command: t_c,
            modes: 4,
            time_step: 2e-4,
            rho_inf: 0.9,
            hold_time: 1.0,
            max_duration: 10.0,
            traction_limit: &limit,
        })
        .unwrap();
        assert_eq!(run.end, StopEnd::Held, "{dir:?} {m_car}: {:?}", run.end);
        let v0 = run.series.rim_speed[run.command_index];
        // Gravity along the motion (the rim moves +r down, −r up; the series is in the trip's sense).
        let u = match dir {
            TravelDirection::Down => 1.0,
            TravelDirection::Up => -1.0,
        };
        let a_g = u * (m_star(&c, l0) - m_star(&w, lw0)) * G / m_tot;
        let b = t_b / (ropes * 0.32) / m_tot;
        let (dist, time, dec) = rigid_stop(v0, a_g, b, t_d, t_r);
        let t_hold = run.t_hold.unwrap() - run.t_command;
        eprintln!(
            "{dir:?} {m_car} rise {t_r}: distance {} / {dist} m, time {t_hold} / {time} s",
            run.rim_travel
        );
        assert!(
            (run.rim_travel / dist - 1.0).abs() < 3e-4,
            "{dir:?} {m_car}: distance {} m against {dist} m",
            run.rim_travel
        );
        assert!(
            (t_hold / time - 1.0).abs() < 2e-4,
            "{dir:?} {m_car}: time {t_hold} s against {time} s"
        );
        // Mean car retardation over the braking phase: its speed at the brake's onset over the
        // time to the hold (at full torque from the onset: the step brake only).
        if t_r > 0.0 {
            continue;
        }
        let k_b = run
            .series
            .t
            .iter()
            .position(|&t| t >= run.t_command + t_d - 1e-9)
            .unwrap();
        let v_b = run.series.car_speed[k_b].abs();
        let mean = v_b / (run.t_hold.unwrap() - run.series.t[k_b]);
        eprintln!("{dir:?} {m_car}: mean retardation {mean} / {dec} m/s²");
        assert!(
            (mean / dec - 1.0).abs() < 4e-4,
            "{dir:?} {m_car}: mean retardation {mean} m/s² against {dec} m/s²"
        );
    }
}

#[test]
fn landing_sink_is_the_load_over_the_rope_stiffness() {
    // The sink when the rated load enters with the brake holding: ΔQ g l / (n EA) per the static
    // stretch of docs/model.md §6.2 (the rope weight's parabola is the same loaded and empty), over
    // 1 + rho_c g l / EA for the compensation's unloading (§11.4). Worked figure: 1600 kg on 8 ropes
    // over 155 m is about 40 mm with EA ≈ 7.6 MN per rope. Observed: equal to 1e-12 relative
    // (the static Galerkin stretch is exact), so the tolerance is rounding.
    let (q, n, l_top, h, ea) = (1600.0, 8.0, 5.0, 150.0, 7.6e6);
    let empty = car(h, 2000.0 / n, ea, 0.003);
    let loaded = RopeSystem {
        m: empty.m + q / n,
        ..empty.clone()
    };
    let _ = l_top;
    let l = empty.l_bottom();
    let sink = static_shift(&empty, &loaded, l, 8).unwrap();
    let closed = q * G * l / (n * ea) / (1.0 + empty.rho_c * G * l / ea);
    assert!(
        (sink / closed - 1.0).abs() < 1e-9,
        "{sink} m against {closed} m"
    );
    // About 40 mm: 1600 x 9.81 x 155 / (8 x 7.6e6) = 0.0400 m.
    assert!((sink - 0.040).abs() < 0.002, "{sink} m");
    // The compensation factor rho_c g l / EA is 1.2e-4 here: the plain ΔQ g l / (n EA) within
    // 3.5e-4.
    let plain = q * G * l / (n * ea);
    assert!(
        (sink / plain - 1.0).abs() < 3.5e-4,
        "{sink} m against {plain} m"
    );
}

/// Root of `β tan β = c` in `(0, π/2)` by bisection (docs/model.md §6.1).
fn beta_root(c: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, PI / 2.0 - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid * mid.tan() < c {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn landing_bounce_frequency_is_the_string_with_end_mass() {
    // First natural frequency of the loaded car at the bottom landing: ω = β c / l with
    // β tan β = rho l / m_e, c = √(EA / rho) (docs/model.md §6.1, the exact string with an end
    // mass). Observed at N = 8: 2e-7 relative (the Galerkin first mode converges fast).
    let loaded = car(150.0, 400.0, 7.6e6, 0.0);
    let l = loaded.l_bottom();
    let m_e = loaded.m_e(l);
    let beta = beta_root(loaded.rho * l / m_e);
    let w = beta * (loaded.ea / loaded.rho).sqrt() / l;
    let wg = modal_frequencies(&hoistopt::sim::ModeCache::new(), &loaded, l, 8).unwrap()[0];
    assert!((wg / w - 1.0).abs() < 1e-5, "{wg} rad/s against {w} rad/s");
    // The ring-down after the load arrives at once: a step load on an undamped oscillator swings
    // about the new equilibrium with the old one as amplitude, so the peak is the static sink
    // ΔQ g l / EA (per rope; docs/model.md §6.2) and never more (observed: equal to 1e-13), and
    // without damping the car does not settle.
    let empty = RopeSystem {
        m: 200.0,
        ..loaded.clone()
    };
    let (peak, settle) = ring_down(&empty, &loaded, l, 8, 0.002).unwrap();
    let sink = 200.0 * G * l / loaded.ea;
    assert!(
        (peak / sink - 1.0).abs() < 0.02,
        "{peak} m against {sink} m"
    );
    assert!(settle.is_none());
}

fn shipped(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name);
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn emergency_stop_keys_are_refused_with_key_value_and_rule() {
    use hoistopt::api::ProblemBuilder;
    let seed = || ProblemBuilder::from_toml_str(&shipped("seed-108m.toml"));
    // A negative torque: the key, the value with its unit and the rule.
    let err = seed()
        .set("emergency_stop.brake_torque", -5.0)
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("emergency_stop.brake_torque")
            && err.contains("-5 N m")
            && err.contains("positive"),
        "{err}"
    );
    // A position outside the travel and a load fraction above 125 %.
    let err = seed()
        .set("emergency_stop.positions", vec![120.0])
        .set("emergency_stop.load_fractions", vec![1.5])
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("emergency_stop.positions[0]") && err.contains("120 m"),
        "{err}"
    );
    assert!(
        err.contains("emergency_stop.load_fractions[0]") && err.contains("1.5"),
        "{err}"
    );
    // The brake's torque rise: negative refused with key, value and rule; 50 (ms typed as s)
    // refused above the possible 2 s with the slip named; 0.5 s accepted with a warning (outside
    // the usual 0.02-0.3 s); 0 (the step) accepted without one.
    let err = seed()
        .set("emergency_stop.brake_rise", -0.1)
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("emergency_stop.brake_rise")
            && err.contains("-0.1 s")
            && err.contains("must not be negative"),
        "{err}"
    );
    let err = seed()
        .set("emergency_stop.brake_rise", 50.0)
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("emergency_stop.brake_rise") && err.contains("did you mean 50 ms = 0.05?"),
        "{err}"
    );
    let warned = |x: f64| {
        seed()
            .set("emergency_stop.brake_rise", x)
            .build()
            .unwrap()
            .warnings
            .iter()
            .any(|w| w.key == "emergency_stop.brake_rise")
    };
    assert!(warned(0.5));
    assert!(!warned(0.0) && !warned(0.05));
    // The default rise when the key is left out: 0.05 s (docs/reference.md).
    let p = seed().remove("emergency_stop.brake_rise").build().unwrap();
    assert_eq!(p.emergency_stop.unwrap().brake_rise, 0.05);
    // Without [machine] the sheave inertia is missing.
    let err = ProblemBuilder::from_toml_str(&shipped("midrise-60m.toml"))
        .remove("machine")
        .set("emergency_stop.brake_torque", 3000.0)
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("machine.inertia") && err.contains("missing"),
        "{err}"
    );
}

#[test]
fn seed_stops_slip_where_the_rigid_stop_exceeds_traction() {
    // The shipped seed problem's stops (its brake torque and delay). For the 125 % load going down, the rigid
    // stop of docs/model.md §11.3 with the problem's masses retards the car at dec = F_b / M − a_g;
    // the rigid sheave forces T_car = n (M_c* (g + dec) + F), T_cwt = n (M_w* (g − dec) + F_w) then
    // have a ratio above e^(f α) (1.48), so the simulated stop must end in
    // slip, and soon after the brake's onset: the ropes' force has to build up to the limit while
    // the torque rises over the file's 0.05 s (observed: 0.039 to 0.061 s after the onset on all
    // eight stops; bound: the rise plus the rope waves' round trip 2 l / c = 2 × 113 m / 3.2 km/s =
    // 0.07 s, 0.12 s).
    use hoistopt::assess::model_for;
    use hoistopt::problem::{Case, Problem};
    let p = Problem::from_toml_str(&shipped("seed-108m.toml")).unwrap();
    let d = p.baseline.clone().unwrap();
    let runs = hoistopt::stop::stops(&p, &d).unwrap();
    // Two directions × two load fractions × two positions.
    assert_eq!(runs.len(), 8);
    let (res, run) = runs
        .iter()
        .find(|(r, _)| r.direction == TravelDirection::Down && r.load_fraction == 1.25)
        .unwrap();
    let case = Case {
        direction: TravelDirection::Down,
        load_fraction: 1.25,
    };
    let m = model_for(&p, &d, &case).unwrap();
    let (c, w, dr) = (
        &m.car,
        m.cwt.as_ref().unwrap(),
        m.drive.speed_loop().unwrap(),
    );
    let (l0, lw0) = (c.l_top, w.l_bottom());
    let m_tot = dr.m_s + m_star(c, l0) + m_star(w, lw0);
    let a_g = (m_star(c, l0) - m_star(w, lw0)) * G / m_tot;
    let es = p.emergency_stop.as_ref().unwrap();
    let b = es.brake_torque / (d.rope_count as f64 * dr.radius) / m_tot;
    let dec = b - a_g;
    let ratio = (m_star(c, l0) * (G + dec) + c.f) / (m_star(w, lw0) * (G - dec) + w.f);
    eprintln!(
        "down-1.25: rigid ratio {ratio}, limit {}",
        res.e_f_alpha_at_worst
    );
    assert!(ratio > res.e_f_alpha_at_worst);
    assert!(res.slip && !res.held, "{:?}", res.end);
    assert!(run.t_end_event.is_some());
    for (r, run) in &runs {
        let t = run.t_end_event.unwrap_or(f64::NAN);
        assert!(r.slip, "{}: {:?}", r.label, r.end);
        let after = t - (run.t_command + es.brake_delay);
        assert!(
            (0.0..es.brake_rise + 0.07).contains(&after),
            "{}: slip {after} s after the onset",
            r.label
        );
    }
}

#[test]
fn brake_work_is_the_loss_of_mechanical_energy_without_damping() {
    // docs/model.md §11.3: with no rope loss, no car damper and no numerical dissipation
    // (generalised-α at rho_inf = 1, the trapezoidal rule), the rope forces on the rim do no net work
    // on the whole system, so from the command to the end of the run the brake's work
    // ∫ F_b |ṙ| dt equals the loss of kinetic plus gravity, tension-device and strain energy
    // (`StopSeries::energy`, written from the fields of §8.2 independently of the equations of
    // motion), and during the brake delay (free sheave) the energy stays constant. What is left is
    // the integrator's error and the terms the linear model drops (the rope crossing the sheave
    // from one strain to the other, second order). Stops on EA 6 MN ropes, 6 ropes, 3500 N m after
    // 0.2 s, up and down; each run ends when a rope goes slack, the balance is taken to that
    // instant. Observed: brake work against energy loss 4.7e-4, 4.7e-4 and −1.3e-4 relative (at
    // 2500 N m, 6.8e-4 and 6.6e-4, unchanged when the step is halved: the dropped second-order
    // terms, not the integrator); with the torque rising over 0.1 s (the brake's work the step's
    // mean force times its travel, the trapezoidal rule's impulse) 8.1e-4 and 7.6e-4; the free
    // phase's energy drift 1.0 J of 8.0 kJ kinetic energy (1.3e-4), halving with the step (the
    // integrator). Tolerances 1.5e-3 and 4e-4.
    let h = 40.0;
    let profile = Profile::new(h, 4.0, 1.0, Jerks::uniform(1.0)).unwrap();
    let ropes = 6.0;
    for (dir, m_car, m_cwt, t_r) in [
        (TravelDirection::Up, 400.0, 500.0, 0.0),
        (TravelDirection::Down, 500.0, 400.0, 0.0),
        (TravelDirection::Up, 500.0, 400.0, 0.0),
        (TravelDirection::Up, 400.0, 500.0, 0.1),
        (TravelDirection::Down, 500.0, 400.0, 0.1),
    ] {
        let c = car(h, m_car, 6e6, 0.0);
        let w = c.counterweight_side(m_cwt, 4.0);
        let (l0, lw0) = match dir {
            TravelDirection::Up => (c.l_bottom(), w.l_top),
            TravelDirection::Down => (c.l_top, w.l_bottom()),
        };
        let m_s = 40.0;
        let m_tot = m_s + m_star(&c, l0) + m_star(&w, lw0);
        let model = Model {
            car: c.clone(),
            cwt: Some(w.clone()),
            drive: DriveModel::SpeedLoop(drive(m_s, m_tot)),
        };
        let t_c = passing_time(&profile, dir, 20.0).unwrap();
        let limit = |_v: f64| 100.0;
        let run = simulate_stop(&StopInput {
            model: &model,
            profile: &profile,
            direction: dir,
            ropes,
            brake_torque: 3500.0,
            brake_delay: 0.2,
            brake_rise: t_r,
            t_command: t_c,
            modes: 8,
            time_step: 5e-4,
            rho_inf: 1.0,
            hold_time: 1.0,
            max_duration: 10.0,
            traction_limit: &limit,
        })
        .unwrap();
        let e = &run.series.energy;
        let k0 = run.command_index;
        let kd = run
            .series
            .t
            .iter()
            .position(|&t| t >= run.t_command + 0.2 - 1e-9)
            .unwrap();
        let last = e.len() - 1;
        let kinetic0 = 0.5 * m_tot * run.series.rim_speed[k0].powi(2);
        let loss = e[k0] - e[last];
        let free = (e[kd] - e[k0]).abs();
        eprintln!(
            "{dir:?} {m_car} rise {t_r}: brake work {} J, energy loss {} J ({:e}), free phase drift {free} J, kinetic {kinetic0} J, end {:?}",
            run.brake_work,
            loss,
            loss / run.brake_work - 1.0,
            run.end
        );
        // Without rope damping the ringing ends every one of these runs with a step brake in
        // slack; the balance holds to whichever end.
        if t_r == 0.0 {
            assert_eq!(run.end, StopEnd::Slack, "{dir:?} {m_car}");
        }
        assert!(
            (loss / run.brake_work - 1.0).abs() < 1.5e-3,
            "{dir:?} {m_car}: energy loss {loss} J against brake work {} J",
            run.brake_work
        );
        assert!(
            free / kinetic0 < 4e-4,
            "{dir:?} {m_car}: free-phase drift {free} J"
        );
    }
}

#[test]
fn landing_figures_do_not_depend_on_the_counterweight() {
    // docs/model.md §11.4: at a landing the brake holds the sheave, so a load change stretches the
    // car-side ropes only; the counterweight side (and so a balance ratio chosen by the search)
    // does not enter. The seed's baseline with balance 0.40 and 0.50 instead of the file's 0.45:
    // the same figures, to the bit.
    use hoistopt::landing::landing;
    use hoistopt::problem::Problem;
    let p = Problem::from_toml_str(&shipped("seed-108m.toml")).unwrap();
    let d = p.baseline.clone().unwrap();
    let base = landing(&p, &d).unwrap();
    for q in [0.40, 0.50] {
        let mut dq = d.clone();
        dq.balance = Some(q);
        assert_eq!(landing(&p, &dq).unwrap(), base, "balance {q}");
    }
    assert!(base.sink_bottom_m > 0.0);
}
