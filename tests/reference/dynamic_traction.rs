//! Dynamic traction margin (beyond EN 81): the simulated ratio of the two sheave tensions against the
//! closed form of the rigid two-mass system, and its report as `traction.dynamic` and the optional
//! constraint `traction:dynamic`.

use hoistopt::assess::simulate;
use hoistopt::assess::{evaluate, ConstraintId};
use hoistopt::comfort::ComfortSettings;
use hoistopt::problem::{Design, Problem, G};

/// At rest the simulator starts each span in its static equilibrium (docs/model.md 8.4, check 8.7.3), so
/// its first sheave-tension ratio is the static closed form; observed relative difference 2.2e-16.
const AT_REST_REL_TOL: f64 = 1e-15;
/// The simulated trip maximum lies above the rigid-body (commanded-acceleration) maximum by the rope
/// vibration: observed 2.3e-3 to 6.1e-3 relative on the seed's rigid-sheave cases; allowed 0 to 0.02.
const DYNAMIC_OVERSHOOT_MAX: f64 = 0.02;

/// The seed problem on a rigid sheave (its `[machine]` removed, and with it the emergency stops that
/// need the sheave inertia), with `edit` applied to the document.
fn seed_rigid(edit: impl FnOnce(&mut toml::Table)) -> Problem {
    let text = include_str!("../../problems/seed-108m.toml");
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    doc.remove("machine");
    doc.remove("emergency_stop");
    edit(&mut doc);
    Problem::from_toml_str(&toml::to_string(&doc).unwrap()).unwrap()
}

/// Set `table.key = value` in a problem document (inserting the key).
fn set(doc: &mut toml::Table, table: &str, key: &str, value: toml::Value) {
    doc[table].as_table_mut().unwrap().insert(key.into(), value);
}

fn baseline(p: &Problem) -> Design {
    p.baseline.clone().unwrap()
}

/// Rigid-body sheave forces per rope (docs/model.md 8.5 without the elastic terms) at car span `l` \[m\]
/// and upward car acceleration `a` [m/s^2]: car side `(m_e + rho l)(g + a) + F`, counterweight side
/// `(m_ew + rho l_w)(g - a) + F_w`, `l_w = l_top + H + l_wtop - l`, compensation below each; larger
/// over smaller.
fn rigid_ratio(p: &Problem, d: &Design, load: f64, l: f64, a: f64) -> f64 {
    let n = d.rope_count as f64;
    let rho = p.rope(&d.rope).unwrap().linear_density;
    let rho_c = p.compensation.mass_ratio * rho;
    let h = &p.hoistway;
    let cw = p.counterweight.as_ref().unwrap();
    let m = p.per_rope_mass(d.frame_mass, d.rope_count, load);
    let m_w = cw.mass_kg(&p.car, d.frame_mass) / n;
    let f = p.compensation.tension / (2.0 * n);
    let l_w = h.top_span + h.travel + cw.top_span - l;
    let m_e = m + rho_c * (h.pit_loop + h.top_span + h.travel - l);
    let m_ew = m_w + rho_c * (h.pit_loop + cw.top_span + h.travel - l_w);
    let t_car = (m_e + rho * l) * (G + a) + f;
    let t_cwt = (m_ew + rho * l_w) * (G - a) + f;
    t_car.max(t_cwt) / t_car.min(t_cwt)
}

#[test]
fn at_rest_the_simulated_ratio_is_the_static_one_and_the_trip_adds_the_rope_vibration() {
    let p = seed_rigid(|_| {});
    let d = baseline(&p);
    for case in &p.cases {
        let r = simulate(&p, &d, case, &p.model).unwrap();
        let s = &r.series;
        let at_rest = rigid_ratio(&p, &d, case.load_fraction, s.span[0], 0.0);
        let rel = s.traction_ratio[0] / at_rest - 1.0;
        assert!(rel.abs() < AT_REST_REL_TOL, "{}: {rel:e}", case.label());
        let rigid_max = (0..s.t.len())
            .map(|i| rigid_ratio(&p, &d, case.load_fraction, s.span[i], s.accel_cmd[i]))
            .fold(0.0, f64::max);
        let sim_max = r.summary.max_traction_ratio.unwrap();
        let over = sim_max / rigid_max - 1.0;
        assert!(
            (0.0..DYNAMIC_OVERSHOOT_MAX).contains(&over),
            "{}: simulated {sim_max} vs rigid {rigid_max}",
            case.label()
        );
    }
}

#[test]
fn dynamic_margin_is_the_largest_case_ratio_and_grows_with_the_acceleration() {
    let run = |acc: f64, required: bool| {
        let p = seed_rigid(|d| {
            set(d, "drive", "acceleration", toml::Value::Float(acc));
            set(
                d,
                "limits",
                "dynamic_traction",
                toml::Value::Boolean(required),
            );
        });
        let (ev, _) = evaluate(&p, &baseline(&p), &p.model, &ComfortSettings::default()).unwrap();
        ev
    };
    let soft = run(0.5, false);
    let t = soft.traction.as_ref().unwrap();
    let dynamic = t.dynamic.as_ref().unwrap();
    // max_ratio is the largest of the cases' maxima.
    let max = soft
        .cases
        .iter()
        .map(|c| c.max_traction_ratio.unwrap())
        .fold(0.0, f64::max);
    assert_eq!(dynamic.max_ratio, max);
    // The rated-speed value is the static braking conditions' e^(f alpha).
    let braking = t
        .conditions
        .iter()
        .find(|c| c.name == "braking-loaded-down")
        .unwrap();
    assert_eq!(dynamic.e_f_alpha_rated, braking.e_f_alpha);
    // At the worst instant's rope speed v the friction is mu = 0.1 / (1 + v/10) (EN 81-50 5.11.2.3.2)
    // and f is proportional to mu, so ln e^(f alpha) scales by (1 + v_rated/10) / (1 + v/10) from the
    // static braking value; relative 1e-12 covers the rounding of the two evaluation orders.
    let v_rated = seed_rigid(|_| {}).drive.speed;
    let scale = (1.0 + v_rated / 10.0) / (1.0 + dynamic.speed_mps / 10.0);
    let want = (braking.e_f_alpha.ln() * scale).exp();
    assert!(
        (dynamic.e_f_alpha / want - 1.0).abs() < 1e-12,
        "{} vs {want}",
        dynamic.e_f_alpha
    );
    assert!((dynamic.mu - 0.1 / (1.0 + dynamic.speed_mps / 10.0)).abs() < 1e-15);
    // The margin is exact arithmetic on the worst instant's figures, and the worst over the cases.
    assert_eq!(dynamic.margin, dynamic.e_f_alpha / dynamic.ratio - 1.0);
    for c in &soft.cases {
        assert!(c.traction_worst.as_ref().unwrap().margin >= dynamic.margin);
    }
    // Never slower than rated speed: the limit is at least the rated-speed one.
    assert!(dynamic.speed_mps <= v_rated + 1e-9 && dynamic.e_f_alpha >= braking.e_f_alpha);
    // Not required: no constraint.
    assert!(soft
        .constraints
        .iter()
        .all(|c| c.name != ConstraintId::TractionDynamic));

    // Doubling the acceleration raises the ratio (rigid-body: the g + a over g - a factor; observed
    // 1.359 at 0.5 m/s^2 and 1.496 at 1 m/s^2, as docs/model.md 8.8 reports 1.496 for the locked
    // sheave); whether it fails depends on the rope speed where it peaks.
    let hard = run(1.0, true);
    let dh = hard.traction.as_ref().unwrap().dynamic.clone().unwrap();
    assert!(
        dh.max_ratio > dynamic.max_ratio * 1.05,
        "{dh:?} vs {dynamic:?}"
    );
    assert!(dynamic.pass);
    assert_eq!(dh.pass, dh.ratio <= dh.e_f_alpha);
    let k = hard
        .constraints
        .iter()
        .find(|c| c.name == ConstraintId::TractionDynamic)
        .expect("required dynamic traction is a constraint");
    assert_eq!(
        (k.value, k.limit, k.pass),
        (dh.ratio, dh.e_f_alpha, dh.pass)
    );
    if !dh.pass {
        assert!(!hard.feasible);
    }
    assert!(run(0.5, true)
        .constraints
        .iter()
        .any(|c| c.name == ConstraintId::TractionDynamic && c.pass));
}

#[test]
fn dynamic_traction_without_a_counterweight_is_refused() {
    let text = include_str!("../../problems/seed-108m.toml");
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    doc.remove("machine");
    doc.remove("emergency_stop");
    doc.remove("counterweight");
    set(
        &mut doc,
        "limits",
        "dynamic_traction",
        toml::Value::Boolean(true),
    );
    let e = Problem::from_toml_str(&toml::to_string(&doc).unwrap()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("limits.dynamic_traction") && msg.contains("[counterweight]"),
        "{msg}"
    );
}

#[test]
fn braking_deceleration_warnings_name_the_service_value_and_the_buffer_stroke() {
    use hoistopt::assess::braking_warnings;
    let with = |a: f64, speed: f64| {
        let p = seed_rigid(|d| {
            set(d, "drive", "braking_deceleration", toml::Value::Float(a));
            set(d, "drive", "speed", toml::Value::Float(speed));
        });
        braking_warnings(&p)
    };
    // The seed at 6 m/s decelerates at 1.0 m/s^2 in service; a full-stroke buffer would need
    // 0.0674 * 6^2 = 2.43 m (EN 81-20 5.8.2.2), so reduced-stroke buffers and 0.8 (EN 81-50 5.11.2.2.2).
    let w = with(0.5, 6.0);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].contains("drive.acceleration = 1 m/s²"), "{}", w[0]);
    assert!(w[1].contains("2.43 m") && w[1].contains("0.8"), "{}", w[1]);
    // 0.9 m/s^2: above 0.8, below the service 1.0.
    let w = with(0.9, 6.0);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("service deceleration"));
    // At the service value: nothing to say.
    assert!(with(1.0, 6.0).is_empty());
    // At 2.5 m/s the full stroke is 0.0674 * 2.5^2 = 0.42 m: no reduced-stroke warning at 0.5.
    let w = with(0.5, 2.5);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(!w[0].contains("reduced-stroke"));
}

#[test]
fn a_slack_span_has_a_defined_margin_below_minus_one_a_slack_time_and_an_empty_csv_cell() {
    // While a span is slack at the sheave the ratio of the sheave tensions is undefined; the margin
    // e^(f α) T_lo / T_hi − 1 stays defined, equals e^(f α) / ratio − 1 while both tensions are
    // positive (so it tends to −1 as T_lo → 0+) and lies below −1 by e^(f α) |T_lo| / T_hi when the
    // lighter side is slack. A simulated seed trip (rigid sheave: it never goes slack) with ten of
    // its samples' counterweight tension set to −200 N as a slack span records them (ratio
    // infinite): the worst instant is one of them, its margin is the closed form of that instant,
    // the slack time is the sum of those ten sample intervals, and the CSV leaves their ratio cells
    // empty.
    use hoistopt::assess::{slack_at_sheave, traction_instant};
    use hoistopt::report::{series_csv, CsvRate};
    let p = seed_rigid(|_| {});
    let d = baseline(&p);
    let mut r = simulate(&p, &d, &p.cases[0], &p.model).unwrap();
    assert_eq!(slack_at_sheave(&r.series), Some(0.0));
    let before = traction_instant(&p, &r).unwrap();
    assert!(!before.slack && before.margin > -1.0 && before.ratio.is_finite());
    let s = &mut r.series;
    let i0 = s.t.len() / 2;
    for i in i0..i0 + 10 {
        s.tension_cwt[i] = -200.0;
        s.traction_ratio[i] = f64::INFINITY;
    }
    let w = traction_instant(&p, &r).unwrap();
    let s = &r.series;
    let k = s.t.iter().position(|&t| t == w.time_s).unwrap();
    assert!(w.slack && (i0..i0 + 10).contains(&k), "{w:?}");
    let closed = w.e_f_alpha * -200.0 / s.tension_sheave[k] - 1.0;
    assert!(
        (w.margin - closed).abs() < 1e-12,
        "{} against {closed}",
        w.margin
    );
    assert!(w.margin < -1.0 && w.margin.is_finite());
    // The constraint `traction:dynamic` of that instant: the ratio undefined (value infinite, `null`
    // in JSON), the margin e^(f α) times the traction margin (below −e^(f α)), a failure, and its
    // scaled violation −margin / e^(f α) = −(traction margin) = 1 + e^(f α) |T_lo| / T_hi.
    let dt = hoistopt::assess::DynamicTraction {
        ratio: w.ratio,
        e_f_alpha: w.e_f_alpha,
        mu: 0.1,
        margin: w.margin,
        slack: w.slack,
        slack_s: 0.0,
        case: "up-0.00".into(),
        time_s: w.time_s,
        car_position_m: 0.0,
        speed_mps: 0.0,
        phase: String::new(),
        max_ratio: before.ratio,
        e_f_alpha_rated: w.e_f_alpha,
        pass: false,
    };
    let k = hoistopt::assess::dynamic_traction_constraint(&dt);
    assert!(!k.pass);
    assert!(
        (k.margin - w.e_f_alpha * closed).abs() < 1e-9 * w.e_f_alpha,
        "{} against {}",
        k.margin,
        w.e_f_alpha * closed
    );
    assert!((k.scaled() + closed).abs() < 1e-12, "{}", k.scaled());
    let want: f64 = (i0..i0 + 10).map(|i| s.t[i] - s.t[i - 1]).sum();
    let got = slack_at_sheave(s).unwrap();
    assert!((got - want).abs() < 1e-12, "{got} s against {want} s");
    let csv = series_csv(s, CsvRate::Full);
    let mut lines = csv.lines();
    let col = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "traction_ratio")
        .unwrap();
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows[i0].split(',').nth(col), Some(""));
    assert!(!rows[0].split(',').nth(col).unwrap().is_empty());
    assert!(!csv.contains("inf"));
}
