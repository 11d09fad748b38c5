//! The installation (src/installation.rs) and what its consumers read from it, on the shipped
//! template lift (75 m, compensation, a travelling cable, a counterweight at balance 0.45): the
//! static rope forces at the bottom and top landings against their closed forms (docs/model.md §1,
//! §8.1), the rope-safety `T_static` against the traction check's car side, and the simulator's
//! per-rope system against the mass and pull per fall.

use hoistopt::assess::{rope_system, traction_input};
use hoistopt::problem::{Problem, G};
use hoistopt::rope::standards::static_rope_force;

/// Relative tolerance of the same sums in another order (rounding only): observed at most
/// 2.3e-16 on these figures; about 3x, rounded up.
const REL_TOL: f64 = 1e-15;

fn template() -> Problem {
    Problem::from_toml_str(include_str!("../../docs/template.toml")).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= REL_TOL * b.abs()
}

#[test]
fn static_forces_at_both_landings_by_hand() {
    let p = template();
    let inst = p.installation();
    let rope_id = p.design.ropes[0].clone();
    let rope = p.rope(&rope_id).unwrap().clone();
    let (n, frame) = (6_u32, 700.0);
    let nf = f64::from(n);
    let t = traction_input(&p, &rope, n, frame, None).unwrap();
    let (h, l_top, l_pit) = (p.hoistway.travel, p.hoistway.top_span, p.hoistway.pit_loop);
    let l_wtop = p.counterweight.as_ref().unwrap().top_span;
    let (cabin, load) = (p.car.cabin_mass, p.car.rated_load);
    let rho = rope.linear_density;
    // Compensation of all ropes per metre, the device's pull on one branch, the counterweight
    // cabin + frame + q Q with the file's q = 0.45.
    let rho_c = p.compensation.mass_ratio * nf * rho;
    let half = p.compensation.tension / 2.0;
    let m_cwt = cabin + frame + 0.45 * load;
    let rho_t = p.car.travelling_cable;

    // Bottom landing, rated load: the car side hangs on its longest hoist rope l_top + H, its
    // compensation at its shortest l_pit, no travelling cable; the counterweight at its top.
    let f = t.static_forces(1.0, 0.0);
    let car = (cabin + frame + load + rho_c * l_pit) * G + half + nf * rho * (l_top + h) * G;
    let cwt = (m_cwt + rho_c * (l_pit + h)) * G + half + nf * rho * l_wtop * G;
    assert!(close(f.t_car, car), "{} against {car}", f.t_car);
    assert!(close(f.t_cwt, cwt), "{} against {cwt}", f.t_cwt);

    // Top landing, empty car: the car side on l_top with the whole compensation below it and half
    // the travelling cable (it hangs from mid-travel); the counterweight at the bottom.
    let f = t.static_forces(0.0, h);
    let car =
        (cabin + frame + rho_c * (l_pit + h) + rho_t * h / 2.0) * G + half + nf * rho * l_top * G;
    let cwt = (m_cwt + rho_c * l_pit) * G + half + nf * rho * (l_wtop + h) * G;
    assert!(close(f.t_car, car), "{} against {car}", f.t_car);
    assert!(close(f.t_cwt, cwt), "{} against {cwt}", f.t_cwt);

    // The rope-safety T_static is one rope's share of the car side at the bottom landing with the
    // rated load: two formulas of one installation agree.
    let t_static = static_rope_force(&p.rope_safety(), &rope, n, frame);
    let car_bottom = t.static_forces(1.0, 0.0).t_car;
    assert!(
        close(t_static, car_bottom / nf),
        "{t_static} against {car_bottom} / {n}"
    );
    assert!(close(inst.static_rope_force(&rope, n, frame), t_static));
}

#[test]
fn the_simulator_reads_the_mass_and_pull_per_fall() {
    // 1:1 roping: one fall per rope, (cabin + frame + load) / n and F / (2 n) per fall.
    let p = template();
    let inst = p.installation();
    let mut d = p.baseline.clone().unwrap();
    d.frame_mass = 650.0;
    for case in &p.cases {
        let s = rope_system(&p, &d, case).unwrap();
        let m = (p.car.cabin_mass + 650.0 + case.load_fraction * p.car.rated_load)
            / f64::from(d.rope_count);
        assert!(close(s.m, m), "{} against {m}", s.m);
        assert_eq!(
            s.m,
            inst.mass_per_fall(650.0, d.rope_count, case.load_fraction)
        );
        let pull = p.compensation.tension / (2.0 * f64::from(d.rope_count));
        assert!(close(s.f, pull), "{} against {pull}", s.f);
    }
    // The counterweight of the traction check is the installation's: cabin + frame + 0.45 Q.
    let rope = p.rope(&d.rope).unwrap().clone();
    let t = traction_input(&p, &rope, d.rope_count, 650.0, None).unwrap();
    let want = p.car.cabin_mass + 650.0 + 0.45 * p.car.rated_load;
    assert!(close(t.counterweight_mass, want));
    assert_eq!(t.counterweight_per_frame, 1.0);
}

#[test]
fn a_design_balance_sets_the_counterweight_of_every_check() {
    // A design that chooses q = 0.6 replaces the file's 0.45: M_cwt = cabin + frame + 0.6 Q, the
    // file's balance formula (`Counterweight::mass_for_balance`) to the last bit, following the
    // frame; the traction check, the plant and the brake check read it from the design's
    // installation.
    let p = template();
    let mut d = p.baseline.clone().unwrap();
    d.frame_mass = 650.0;
    d.balance = Some(0.6);
    let cw = p.counterweight.as_ref().unwrap();
    let want = cw.mass_for_balance(&p.car, 650.0, 0.6);
    let inst = p.design_installation(&d);
    assert_eq!(inst.counterweight_mass(650.0), Some((want, 1.0)));
    let rope = p.rope(&d.rope).unwrap().clone();
    let t = hoistopt::assess::traction_input_in(&inst, &p, &rope, d.rope_count, 650.0).unwrap();
    assert_eq!(t.counterweight_mass, want);
    let case = &p.cases[0];
    let m = hoistopt::assess::model_for(&p, &d, case).unwrap();
    let n = f64::from(d.rope_count);
    assert!(close(m.cwt.unwrap().m, want / n));
    // The brake's static torque (EN 81-20 5.9.2.2.2.1), 125 % load at the bottom landing, in
    // closed form: the masses differ by (1.25 - q) Q, the rope set's weight by
    // rho n (l_top + H - l_wtop) and the compensation's by -rho_c H (under the car l_pit, under
    // the counterweight l_pit + H); the device's pull, half on each side, cancels.
    let (h, l_top) = (p.hoistway.travel, p.hoistway.top_span);
    let rho = n * rope.linear_density;
    let rho_c = p.compensation.mass_ratio * rho;
    let dt = G
        * ((1.25 - 0.6) * p.car.rated_load + rho * (l_top + h - cw.top_span) - rho_c * h)
        * (p.drive.sheave_diameter / 2.0);
    let t_b = hoistopt::stop::brake_torque_needed(&p, &d).unwrap();
    // The same sums in another order (rounding only): observed 1.8e-16 relative; about 3x.
    assert!(
        (t_b - dt.abs()).abs() <= 6e-16 * dt.abs(),
        "{t_b} against {dt}"
    );
    // The file's balance gives the file's torque: the design's 0.6 moves it by 0.15 Q g R.
    d.balance = None;
    let t_file = hoistopt::stop::brake_torque_needed(&p, &d).unwrap();
    let shift = 0.15 * p.car.rated_load * G * p.drive.sheave_diameter / 2.0;
    // Rounding only: observed 1.9e-16 relative; about 3x.
    assert!(
        ((t_file - t_b) - shift).abs() <= 6e-16 * shift,
        "{t_file} - {t_b}"
    );
}

#[test]
fn the_stops_put_the_sheave_inertia_on_a_stiff_loop_only_without_a_machine() {
    // Without a coupled drive, the stops' installation carries the sheave inertia on the 10 Hz,
    // 0.7 loop of `Machine::inertia_only`, nothing else; with one, it is unchanged.
    let p = template();
    let rigid = hoistopt::installation::Installation {
        machine: None,
        ..p.installation()
    };
    let m = rigid.clone().for_stops(15.0).machine.unwrap();
    assert_eq!(m, hoistopt::installation::Machine::inertia_only(15.0));
    assert_eq!(
        (m.inertia, m.speed_loop, m.speed_loop_damping),
        (15.0, 10.0, 0.7)
    );
    assert!(m.ripple.is_empty() && m.eccentricity == 0.0 && m.rated_torque == 0.0);
    assert_eq!(rigid.clone().for_stops(0.0).machine, None);
    assert_eq!(p.installation().for_stops(15.0), p.installation());
}
