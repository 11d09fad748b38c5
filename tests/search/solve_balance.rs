//! `design.balance`: `solve` chooses the counterweight balance ratio `q`. On a problem where traction
//! sets the frame mass, a range of `q` never does worse than a fixed `q` inside it, and the chosen `q`
//! follows the traction physics.

use crate::hardening::Edit;
use hoistopt::assess::ConstraintId;
use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::explain::{Binding, BoundItem, Priced, Side};
use hoistopt::optimize::solve::{balance_values, frame_window, solve};
use hoistopt::problem::Problem;
use hoistopt::traction::Condition;

/// The seed problem without compensation ropes (traction then binds in emergency braking of the empty
/// car going up, whose counterweight side a lighter counterweight relieves), rigid sheave, 6 ropes of
/// the seed rope, minimum moving mass, one load case, the one nominal scenario, few modes (only the
/// traction bound matters here: it is a static condition of the masses and the balance, the same in
/// every rope-loss scenario and at any number of modes).
fn problem_with(balance: &str, ratio: f64, n: i64) -> Problem {
    let text = include_str!("../../problems/seed-108m.toml");
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    doc.remove("machine");
    doc.remove("emergency_stop");
    assert!(
        doc.remove("uncertainty").is_some(),
        "the seed has [uncertainty]"
    );
    let t = |doc: &mut toml::Table, k: &str| doc[k].as_table().unwrap().clone();
    // Emergency braking at EN 81-50 5.11.2.2.2's least retardation, 0.5 m/s^2 (the figures quoted
    // below are at that value; the shipped seed brakes at 1.0).
    let mut drive = t(&mut doc, "drive");
    drive.insert("braking_deceleration".into(), 0.5.into());
    doc.insert("drive".into(), drive.into());
    let mut comp = t(&mut doc, "compensation");
    comp.insert("mass_ratio".into(), ratio.into());
    doc.insert("compensation".into(), comp.into());
    let mut d = t(&mut doc, "design");
    d.insert("ropes".into(), vec!["seed-13"].into());
    d.insert("rope_count".into(), vec![n, n].into());
    doc.insert("design".into(), d.into());
    let mut c = t(&mut doc, "cases");
    c.insert("load_fractions".into(), vec![1.0].into());
    c.insert("directions".into(), vec!["up"].into());
    doc.insert("cases".into(), c.into());
    let mut m = t(&mut doc, "model");
    m.insert("modes".into(), 4.into());
    doc.insert("model".into(), m.into());
    let mut o = t(&mut doc, "objective");
    o.insert("minimize".into(), "moving_mass".into());
    doc.insert("objective".into(), o.into());
    let text = toml::to_string(&doc).unwrap();
    let text = text.edit_once("[design]\n", &format!("[design]\n{balance}\n"));
    Problem::from_toml_str(&text).unwrap()
}

/// The test problem: half compensation, 6 ropes (traction minimum 614 to 787 kg over q 0.40 to 0.50,
/// safety maximum 1237 kg).
fn problem(balance: &str) -> Problem {
    problem_with(balance, 0.5, 6)
}

/// The recommended frame sits on the traction bound: the search stops within 1e-3 of the axis range
/// of a bound (the optimiser's ACTIVE_BOUND_REL_TOL); the frame axis spans about 900 kg here.
const ON_BOUND_KG: f64 = 1.0;

#[test]
fn a_range_of_balance_ratios_never_does_worse_than_a_fixed_one_inside_it() {
    let run = |b: &str| {
        let p = problem(b);
        let s = solve(&p, &ComfortSettings::default(), &|_, _| {}, &|_| {}).unwrap();
        let ev = s.recommended_evaluation().clone();
        (p, s, ev)
    };
    let (pw, sw, wide) = run("balance = [0.40, 0.50]");
    // The fixed ratio: the file's counterweight.balance = 0.45 (equal bounds of design.balance are
    // refused as nothing to choose).
    let (pf, _, fixed) = run("");
    assert!(wide.feasible && fixed.feasible);
    // Never worse: every fixed q of the grid is one of the wide search's combinations, searched with
    // the same seed and refinement budget; ties within the ranking tolerance may pick the lighter
    // frame, so the bound is (1 + RANK_TIE_REL_TOL).
    assert!(
        wide.objective <= fixed.objective * (1.0 + hoistopt::optimize::RANK_TIE_REL_TOL),
        "wide {} vs fixed {}",
        wide.objective,
        fixed.objective
    );
    // Traction sets the frame mass (moving-mass objective: the lightest admissible frame), so the
    // chosen q is the one of the grid with the smallest traction minimum: braking with the loaded car
    // down needs a heavy counterweight, braking with the empty car up a light one; they cross between
    // 0.425 (614 kg) and 0.45 (635 kg).
    let rope = pw.rope("seed-13").unwrap();
    let q = wide
        .design
        .balance
        .expect("the recommended design carries q");
    let best_q = balance_values(&pw)
        .into_iter()
        .map(|q| {
            (
                q.unwrap(),
                frame_window(&pw, rope, 6, q).traction_min_kg.unwrap(),
            )
        })
        .fold(
            (f64::NAN, f64::INFINITY),
            |b, x| if x.1 < b.1 { x } else { b },
        );
    assert_eq!(q, best_q.0);
    assert!(
        (wide.design.frame_mass - best_q.1).abs() < ON_BOUND_KG,
        "{:?}",
        wide.design
    );
    let fixed_min = frame_window(&pf, rope, 6, Some(0.45))
        .traction_min_kg
        .unwrap();
    assert!((fixed.design.frame_mass - fixed_min).abs() < ON_BOUND_KG);
    assert!(
        wide.objective < fixed.objective - 10.0,
        "614 against 635 kg of frame"
    );
    assert!(
        sw.binding
            .iter()
            .any(|b| b.constraint() == Some(ConstraintId::Traction(Condition::BrakingLoadedDown))),
        "{:?}",
        sw.binding
    );
    // Every item of the binding list once: no constraint and no bound twice, and a bound set by a
    // listed constraint is one item with it, not a second one.
    for (i, b) in sw.binding.iter().enumerate() {
        let before = &sw.binding[..i];
        assert!(
            b.constraint()
                .is_none_or(|c| before.iter().all(|a| a.constraint() != Some(c))),
            "{:?}",
            sw.binding
        );
        assert!(
            b.bound()
                .is_none_or(|x| before.iter().all(|a| a.bound() != Some(x))),
            "{:?}",
            sw.binding
        );
        if let Binding::Bound(x) = b {
            let set_by = x.set_by();
            assert!(
                set_by.is_none_or(|c| sw.binding.iter().all(|a| a.constraint() != Some(c))),
                "a bound apart from the constraint that sets it: {:?}",
                sw.binding
            );
        }
    }
}

#[test]
fn balance_range_is_validated() {
    let text = include_str!("../../problems/seed-108m.toml");
    let bad = |edit: &str, cw: &str| {
        let t = text
            .edit_once("[design]\n", &format!("[design]\n{edit}\n"))
            .edit_once("balance = 0.45 ", cw);
        Problem::from_toml_str(&t).unwrap_err().to_string()
    };
    let m = bad("balance = [0.5, 0.4]", "balance = 0.45 ");
    assert!(
        m.contains("design.balance") && m.contains("lower <= upper"),
        "{m}"
    );
    let m = bad("balance = [0.4, 1.2]", "balance = 0.45 ");
    assert!(m.contains("design.balance"), "{m}");
    let m = bad("balance = [0.4, 0.5]", "mass = 2000.0 ");
    assert!(
        m.contains("design.balance") && m.contains("counterweight.mass"),
        "{m}"
    );
}

/// A balance range whose best ratio is one of its ends (here the lower: above q = 0.45 braking with
/// the empty car going up needs an ever heavier frame): the recommendation sits on the balance bound,
/// and the sensitivities price that bound, an axis beyond the frame and jerk ones.
#[test]
fn a_recommendation_on_a_balance_bound_is_priced() {
    let p = problem("balance = [0.45, 0.50]");
    let s = solve(&p, &ComfortSettings::default(), &|_, _| {}, &|_| {}).unwrap();
    let ev = s.recommended_evaluation();
    assert!(ev.feasible);
    assert_eq!(ev.design.balance, Some(0.45));
    let price = s
        .sensitivities
        .iter()
        .find(|x| {
            x.item
                == Priced::Bound(BoundItem::Typed {
                    key: "balance",
                    corner: None,
                    side: Side::Lower,
                })
        })
        .unwrap_or_else(|| panic!("{:?}", s.sensitivities));
    // Independent value: the objective is the moving mass, frame plus ropes, and along the balance
    // axis the frame follows the traction minimum, so lowering q by one unit changes the objective by
    // -d(traction minimum)/dq, here a backward difference of the traction window over 0.001: 3029.79
    // kg per unit of q. On one branch of the traction condition the minimum is linear in q, so the
    // two agree to 1e-11 relative; the tolerance, 1e-8, leaves room for the rounding of a difference
    // of two 635 kg values over 0.001.
    let rope = p.rope("seed-13").unwrap();
    let tmin = |q: f64| frame_window(&p, rope, 6, Some(q)).traction_min_kg.unwrap();
    let slope = (tmin(0.45) - tmin(0.449)) / 0.001;
    let per_unit = price.per_unit.expect("priced");
    assert!(
        (per_unit + slope).abs() < 1e-8 * slope,
        "price {per_unit} kg per unit q, traction slope {slope}"
    );
}
