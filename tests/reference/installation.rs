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
