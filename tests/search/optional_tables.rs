//! Every optional table and design variable of docs/reference.md solved on a small, fast problem
//! (30 m, 2.5 m/s, one load case, four modes, a 3-point grid), each asserting a physical fact of
//! the result: `design.balance`, `[machine]` with `[[machine.ripple]]`, `[uncertainty]`,
//! `[emergency_stop]`, `[compensation]`, `car.travelling_cable`, deflector pulleys
//! (`drive.simple_bends` / `reverse_bends` / `pulley_diameter`), `design.jerk_mode = "corners"` and
//! `objective.minimize = "pareto"`.

use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::solve::{solve, Solution};
use hoistopt::problem::Problem;

/// The small problem: the seed's car, rope and groove on 30 m at 2.5 m/s, a counterweight on a rigid
/// sheave, 6 ropes, frame 500–900 kg, jerk 0.8–1.2 m/s³, the loaded car going up, moving-mass
/// objective, a 3-point grid; `extra` appended (tables, or keys that the edits below place).
fn problem(extra: &str, edit: impl FnOnce(&mut toml::Table)) -> Problem {
    let base = r#"
title = "optional tables"
[hoistway]
travel = 30.0
top_span = 4.0
pit_loop = 2.0
[car]
cabin_mass = 800.0
rated_load = 1000.0
[drive]
speed = 2.5
acceleration = 0.8
sheave_diameter = 0.64
groove = "u-undercut"
groove_angle = 95.0
wrap_angle = 180.0
seat_angle = 30.0
braking_deceleration = 0.8
[compensation]
mass_ratio = 1.0
tension = 4000.0
[counterweight]
balance = 0.45
top_span = 3.0
[damping]
rope_loss_time = 0.003
[[rope]]
id = "seed-13"
diameter = 0.013
linear_density = 0.58
breaking_load = 75.4e3
axial_stiffness = 6.0e6
[design]
frame_mass = [500.0, 900.0]
rope_count = [6, 6]
ropes = ["seed-13"]
jerk = [0.8, 1.2]
jerk_mode = "uniform"
[baseline]
frame_mass = 600.0
rope_count = 6
rope = "seed-13"
jerk = 1.0
[cases]
load_fractions = [1.0]
directions = ["up"]
[limits]
vibration_pp = 0.30
vibration_a95 = 0.20
acceleration = 1.5
[objective]
minimize = "moving_mass"
[model]
modes = 4
time_step = 0.004
tail = 2.0
[solver]
seed = 1
method = "grid"
grid_points = 3
"#;
    let mut doc: toml::Table = toml::from_str(&(base.to_string() + extra)).unwrap();
    edit(&mut doc);
    let text = toml::to_string(&doc).unwrap();
    Problem::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn set(doc: &mut toml::Table, table: &str, key: &str, value: impl Into<toml::Value>) {
    doc[table]
        .as_table_mut()
        .unwrap()
        .insert(key.into(), value.into());
}

fn run(p: &Problem) -> Solution {
    solve(p, &ComfortSettings::default(), &|_, _| {}, &|_| {}).unwrap()
}

const MACHINE: &str = "\n[machine]\ninertia = 40.0\nspeed_loop = 3.0\nspeed_loop_damping = 0.7\neccentricity = 3.0e-5\nrated_torque = 3000.0\n[[machine.ripple]]\norder = 6\namplitude = 0.01\nphase = 0.0\n";

#[test]
fn balance_range_solves_and_keeps_the_frame_inside_the_traction_window() {
    // design.balance: the chosen q is one of the range's, and the recommended frame is at or above
    // the exact traction minimum of that q (the frame window of the static EN 81-50 conditions,
    // an independent closed form of the same check).
    use hoistopt::optimize::solve::frame_window;
    let p = problem("", |d| set(d, "design", "balance", vec![0.40, 0.50]));
    let s = run(&p);
    let ev = s.recommended_evaluation();
    assert!(ev.feasible, "{:?}", ev.constraints);
    let q = ev.design.balance.expect("the design carries q");
    assert!((0.40..=0.50).contains(&q), "{q}");
    let rope = p.rope("seed-13").unwrap();
    let w = frame_window(&p, rope, 6, Some(q));
    let lo = w.traction_min_kg.unwrap_or(0.0);
    assert!(
        ev.design.frame_mass >= lo - 1e-6,
        "{} below {lo} kg",
        ev.design.frame_mass
    );
}

#[test]
fn machine_with_ripple_solves_and_the_loop_holds_the_rim_to_millimetres() {
    // [machine] + [[machine.ripple]]: the coupled drive is simulated, so the rim departs from the
    // command (w > 0), but only by the loop's response to the rope dynamics, runout and ripple: the
    // feed-forward cancels the quasi-static load, and even the whole trip's out-of-balance change
    // (about 1 kN per rope) over the loop stiffness K_i = M_tot (2π 3 Hz)² (about 3.5e5 N/m) would be
    // 3 mm; bound 10 mm.
    let p = problem(MACHINE, |_| {});
    let s = run(&p);
    let ev = s.recommended_evaluation();
    for c in &ev.cases {
        let w = c.peak_rim_disp_m.expect("rim displacement with [machine]");
        assert!(w > 0.0 && w < 0.01, "{}: {w} m", c.label);
    }
}

#[test]
fn uncertainty_solves_and_less_rope_damping_vibrates_more() {
    // [uncertainty] rope_loss_time: every case is evaluated in both scenarios, and the scenario with
    // the smaller loss time (less rope damping) has the larger peak vibration acceleration (a damped
    // response grows as the damping falls).
    let p = problem(
        "\n[uncertainty]\nrope_loss_time = [0.0005, 0.006]\n",
        |_| {},
    );
    let s = run(&p);
    let ev = s.recommended_evaluation();
    assert_eq!(ev.scenarios.len(), 2, "{:?}", ev.scenarios);
    assert_eq!(ev.cases.len(), 2);
    let (a, b) = (&ev.cases[0], &ev.cases[1]);
    assert_ne!(a.scenario, b.scenario);
    let peak = |c: &hoistopt::assess::CaseResult| c.peak_accel_vib_mps2;
    let (low, high) = if a.scenario.as_deref().unwrap_or("").contains("0.5 ms") {
        (a, b)
    } else {
        (b, a)
    };
    // Observed 0.072 against 0.041 m/s²; required: strictly larger.
    assert!(peak(low) > peak(high), "{} vs {}", peak(low), peak(high));
}

#[test]
fn emergency_stop_table_solves_and_the_stops_run_past_the_free_delay() {
    // [emergency_stop]: solve accepts the table; the recommended design's stops are simulated and
    // during the brake delay the sheave is free, so the rim runs at least the delay times most of the
    // rated speed (the out-of-balance force changes the speed by at most g t_d · |ΔM|/M, a few
    // per cent in 0.2 s), and a slip or a slack rope, if any, comes after the delay.
    let p = problem(
        &(MACHINE.to_string() + "\n[emergency_stop]\nbrake_torque = 5000.0\nbrake_delay = 0.2\n"),
        |_| {},
    );
    let s = run(&p);
    let d = &s.recommended_evaluation().design;
    let runs = hoistopt::stop::stops(&p, d).unwrap();
    assert_eq!(
        runs.len(),
        4,
        "one direction, two load fractions, two positions"
    );
    for (r, run) in &runs {
        assert!(
            r.rim_travel_m > 0.9 * 2.5 * 0.2,
            "{}: {} m",
            r.label,
            r.rim_travel_m
        );
        // Slip or slack only once the brake acts: the free sheave carries the static forces.
        if let Some(t) = run.t_end_event {
            assert!(
                t >= run.t_command + 0.2 - 1e-9,
                "{}: {:?} at {t} s",
                r.label,
                r.end
            );
        }
    }
}

#[test]
fn compensation_ratio_enters_the_moving_mass_in_closed_form() {
    // [compensation] mass_ratio = 0.5: the moving mass of the recommendation is the frame, the
    // hoist ropes over the longest car span and the compensation over travel and pit loop,
    // m = frame + n rho (l_top + H) + n 0.5 rho (H + l_pit) (docs/outputs.md), to rounding.
    let p = problem("", |d| set(d, "compensation", "mass_ratio", 0.5));
    let s = run(&p);
    let ev = s.recommended_evaluation();
    let want = ev.design.frame_mass + 6.0 * 0.58 * (4.0 + 30.0) + 6.0 * 0.5 * 0.58 * (30.0 + 2.0);
    assert!(
        (ev.moving_mass_kg - want).abs() < 1e-9 * want,
        "{} vs {want}",
        ev.moving_mass_kg
    );
}

#[test]
fn travelling_cable_solves_and_loads_the_car_side_at_the_top() {
    // car.travelling_cable: the static traction check hangs H/2 of it on the car at the top landing
    // and none at the bottom (docs/reference.md), so a condition evaluated at the top gains
    // 2 kg/m · 15 m = 30 kg on the car side against the same design without the cable: 30 (g ± a)
    // newtons with a the condition's retardation.
    let with = problem("", |d| set(d, "car", "travelling_cable", 2.0));
    let s = run(&with);
    let d = s.recommended_evaluation().design.clone();
    let without = problem("", |_| {});
    let g = |p: &Problem| {
        hoistopt::assess::evaluate(p, &d, &p.model, &ComfortSettings::default())
            .unwrap()
            .0
            .traction
            .unwrap()
    };
    let (tw, t0) = (g(&with), g(&without));
    let mut seen = 0;
    for (a, b) in tw.conditions.iter().zip(&t0.conditions) {
        assert_eq!(a.name, b.name);
        if a.position == hoistopt::traction::Landing::Top
            && a.worst_position_m == b.worst_position_m
        {
            // 30 kg of cable on the car side, accelerated with the car at the condition's
            // retardation a: its force is 30 (g ± a) (sign by the condition's sense).
            let per_kg = (a.t_car_n - b.t_car_n) / (2.0 * 15.0);
            let acc = a.deceleration_mps2;
            assert!(
                (per_kg - hoistopt::problem::G).abs() <= acc + 1e-9,
                "{}: {per_kg} N/kg against g ± {acc}",
                a.name
            );
            seen += 1;
        }
    }
    assert!(seen > 0, "no condition at the top landing");
}

#[test]
fn deflector_pulleys_add_their_equivalent_bends_to_the_safety_factor() {
    // drive.simple_bends / reverse_bends / pulley_diameter: EN 81-50 5.12's N_equiv(p) =
    // K_p (N_ps + 4 N_pr), K_p = (D_t / D_p)^4, adds to the sheave's N_equiv(t): 1 simple and
    // 1 reverse bend on 0.56 m pulleys under a 0.64 m sheave add (0.64/0.56)^4 · 5 = 8.53.
    let with = problem("", |d| {
        set(d, "drive", "simple_bends", 1);
        set(d, "drive", "reverse_bends", 1);
        set(d, "drive", "pulley_diameter", 0.56);
    });
    let s = run(&with);
    let ev = s.recommended_evaluation();
    let without = problem("", |_| {});
    let e0 = hoistopt::assess::evaluate(
        &without,
        &ev.design,
        &without.model,
        &ComfortSettings::default(),
    )
    .unwrap()
    .0;
    let want = (0.64f64 / 0.56).powi(4) * 5.0;
    let got = ev.safety.n_equiv - e0.safety.n_equiv;
    assert!((got - want).abs() < 1e-9 * want, "{got} against {want}");
    assert!(ev.safety.s_f > e0.safety.s_f);
}

#[test]
fn corner_jerks_solve_and_the_flight_time_follows_the_profile() {
    // design.jerk_mode = "corners": four independent corner jerks; the recommended design's flight
    // time is that of its own seven-phase profile (docs/model.md §2), rebuilt here from the jerks.
    use hoistopt::motion::Profile;
    let p = problem("", |d| set(d, "design", "jerk_mode", "corners"));
    let s = run(&p);
    let ev = s.recommended_evaluation();
    let j = ev.design.jerks;
    let prof = Profile::new(30.0, 2.5, 0.8, j).unwrap();
    assert!(
        (ev.flight_time_s - prof.flight_time()).abs() < 1e-9,
        "{} vs {}",
        ev.flight_time_s,
        prof.flight_time()
    );
}

#[test]
fn pareto_front_points_do_not_dominate_each_other() {
    // objective.minimize = "pareto": the front of worst-case vibration against flight time; no point
    // is at least as good in both and strictly better in one than another (the definition).
    let p = problem("", |d| {
        set(d, "objective", "minimize", "pareto");
        set(d, "solver", "method", "optimize");
    });
    let s = run(&p);
    let f = s.pareto.as_ref().expect("a front");
    assert!(!f.points.is_empty());
    for a in &f.points {
        for b in &f.points {
            let dominates = a.vibration_pp_mps2 <= b.vibration_pp_mps2
                && a.flight_time_s <= b.flight_time_s
                && (a.vibration_pp_mps2 < b.vibration_pp_mps2 || a.flight_time_s < b.flight_time_s);
            assert!(!dominates, "{a:?} dominates {b:?}");
        }
    }
}
