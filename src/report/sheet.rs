//! The calculation-sheet section of the design report and its `results.json` objects
//! (`installation`, `cost_of_mass`): the figures of [`crate::sheet`] for the recommended design, and
//! what 100 kg of frame buys and costs ([`crate::assess::mass_cost`]).

use crate::assess::facts::{DesignFacts, MASS_STEP_KG};
use crate::problem::Problem;
use crate::sheet::Landings;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// `results.json`'s `installation` and `cost_of_mass` objects of a design's facts.
pub fn json(facts: &DesignFacts) -> (Value, Value) {
    let cost = match &facts.cost {
        Ok(c) => json!({
            "step_kg": MASS_STEP_KG,
            "method": "re-evaluation of the design at the frame mass minus and plus the step",
            "at": c,
        }),
        Err(e) => json!({ "error": e }),
    };
    (json!(facts.sheet), cost)
}

/// `v` to 3 significant figures, trailing zeros kept (`1.40`, `0.120`, `179`) as an engineer writes
/// a figure of 3 figures.
pub fn sig3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor();
    let decimals = (2.0 - mag).max(0.0) as usize;
    format!("{v:.decimals$}")
}

fn kn(v: f64) -> String {
    format!("{} kN", sig3(v * 1e-3))
}

fn knm(v: f64) -> String {
    format!("{} kN·m", sig3(v * 1e-3))
}

fn kg(v: f64) -> String {
    format!("{v:.0} kg")
}

/// A signed change with 3 significant figures and its unit.
fn change(v: f64, unit: &str) -> String {
    let s = sig3(v);
    if v > 0.0 {
        format!("+{s} {unit}")
    } else {
        format!("{s} {unit}")
    }
}

/// The `## Calculation sheet` and `## Cost of mass` sections (Markdown).
pub fn md(problem: &Problem, data: &DesignFacts) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "## Calculation sheet of the recommended design\n");
    let Some(s) = &data.sheet else {
        let _ = writeln!(
            o,
            "Not given: the problem has no counterweight (or no wrap angle), so the rope forces on the \
             counterweight side are not known.\n"
        );
        return o;
    };
    let _ = writeln!(
        o,
        "Static rope forces of the whole rope set at the traction sheave, car at rest, counterweight \
         hanging (the traction check's force model); shaft load of the rope forces only (the sheave's \
         and rotor's own weight not included); unbalance torque = pitch radius × (car side − counterweight side), positive when the car side is the \
         heavier.\n"
    );
    let _ = writeln!(
        o,
        "| state | car side | counterweight side | shaft load | unbalance torque |\n|---|---|---|---|---|"
    );
    let rows = |l: &Landings| [l.bottom_empty, l.bottom_rated, l.top_empty, l.top_rated];
    let names = [
        "car at the bottom landing, empty",
        "car at the bottom landing, rated load",
        "car at the top landing, empty",
        "car at the top landing, rated load",
    ];
    let (car, cwt, shaft, unb) = (
        rows(&s.static_tension_car_n),
        rows(&s.static_tension_cwt_n),
        rows(&s.shaft_load_n.static_n),
        rows(&s.static_unbalance_nm),
    );
    for i in 0..4 {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            names[i],
            kn(car[i]),
            kn(cwt[i]),
            kn(shaft[i]),
            knm(unb[i])
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "| figure | value | key |\n|---|---|---|");
    let _ = writeln!(
        o,
        "| counterweight mass | {} | `counterweight_mass_kg` |",
        kg(s.counterweight_mass_kg)
    );
    let _ = writeln!(
        o,
        "| sheave speed at the rated speed | {} r/min | `sheave_speed_rpm` |",
        sig3(s.sheave_speed_rpm)
    );
    let _ = writeln!(
        o,
        "| largest static torque at the sheave rim | {} ({}) | `static_torque_nm` |",
        knm(s.static_torque_nm),
        s.static_torque_state
    );
    let _ = writeln!(
        o,
        "| largest static shaft load | {} ({}) | `shaft_load_n.worst` |",
        kn(s.shaft_load_n.worst),
        s.shaft_load_n.worst_condition
    );
    if let (Some(v), Some(c)) = (s.shaft_load_n.simulated_max, &s.shaft_load_n.simulated_case) {
        let _ = writeln!(
            o,
            "| largest simulated shaft load | {} (case {c}) | `shaft_load_n.simulated_max` |",
            kn(v)
        );
    }
    if let (Some(v), Some(c)) = (s.peak_torque_nm, &s.peak_torque_case) {
        let _ = writeln!(
            o,
            "| peak torque at the sheave rim, simulated trips | {} (case {c}) | `peak_torque_nm` |",
            knm(v)
        );
    }
    if let (Some(v), Some(c), Some(m)) = (s.peak_power_kw, &s.peak_power_case, &s.peak_power_mode) {
        let _ = writeln!(
            o,
            "| peak power at the sheave, simulated trips | {} kW, {m} (case {c}) | `peak_power_kw` |",
            sig3(v)
        );
    }
    let _ = writeln!(
        o,
        "| rope force T of the groove pressure (car side, bottom landing, rated load) | {} | `groove_force_n` |",
        kn(s.groove_force_n)
    );
    let constraint = if problem.limits.groove_pressure {
        "a constraint (`limits.groove_pressure = true`)"
    } else {
        "reported only (`limits.groove_pressure = true` makes it a constraint)"
    };
    let _ = writeln!(
        o,
        "| specific pressure of the ropes in the grooves | {} N/mm² ({}) | `groove_pressure_mpa` |",
        sig3(s.groove_pressure_mpa),
        s.groove_pressure_formula
    );
    let _ = writeln!(
        o,
        "| its limit (12.5 + 4 v)/(1 + v) at the rope speed | {} N/mm²: {}, {constraint} | `groove_pressure_limit_mpa` |\n",
        sig3(s.groove_pressure_limit_mpa),
        if s.groove_pressure_pass {
            "pass"
        } else {
            "**exceeded**"
        }
    );
    if let Some(b) = &s.peak_basis {
        let _ = writeln!(
            o,
            "Peak torque and power: {b}; power = torque × sheave speed, positive when motoring.\n"
        );
    }
    let _ = writeln!(
        o,
        "Groove pressure (informative): the classical formulas of EN 81-1 with T / (n d D_t) and \
         the limit of EN 81-1:1998 9.3; EN 81-20/50 no longer prescribe it (their rope safety factor \
         S_f replaced it), rope makers still ask for it.\n"
    );
    o.push_str(&cost_md(data));
    o
}

fn cost_md(data: &DesignFacts) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "## Cost of mass on the car frame\n");
    let c = match &data.cost {
        Ok(c) => c,
        Err(e) => {
            let _ = writeln!(o, "Not evaluated: {e}.\n");
            return o;
        }
    };
    let step = MASS_STEP_KG;
    let _ = writeln!(
        o,
        "What each {step:.0} kg of frame buys and costs, found by re-evaluating the recommended design \
         (every case, every scenario, full model settings) at {} and {} of frame, everything else \
         equal; the change per {step:.0} kg is the difference of the two ends.\n",
        kg(c.frame_mass_kg[0]),
        kg(c.frame_mass_kg[2])
    );
    let _ = writeln!(
        o,
        "| figure | {} | {} (recommended) | {} | per +{step:.0} kg |\n|---|---|---|---|---|",
        kg(c.frame_mass_kg[0]),
        kg(c.frame_mass_kg[1]),
        kg(c.frame_mass_kg[2])
    );
    let row = |o: &mut String,
               name: &str,
               f: [f64; 3],
               show: &dyn Fn(f64) -> String,
               unit: &str,
               scale: f64| {
        let _ = writeln!(
            o,
            "| {name} | {} | {} | {} | {} |",
            show(f[0]),
            show(f[1]),
            show(f[2]),
            change(c.per(f, step) * scale, unit)
        );
    };
    let ride = |v: f64| format!("{} m/s²", sig3(v));
    row(
        &mut o,
        "worst peak-to-peak vibration (ride)",
        c.vibration_pp_mps2,
        &ride,
        "m/s²",
        1.0,
    );
    row(
        &mut o,
        "worst A95 vibration",
        c.vibration_a95_mps2,
        &ride,
        "m/s²",
        1.0,
    );
    row(&mut o, "moving mass", c.moving_mass_kg, &kg, "kg", 1.0);
    if let Some(m) = c.counterweight_mass_kg {
        row(&mut o, "counterweight mass", m, &kg, "kg", 1.0);
    }
    if let Some(t) = c.peak_torque_nm {
        row(
            &mut o,
            "peak torque at the sheave rim",
            t,
            &knm,
            "kN·m",
            1e-3,
        );
    }
    let met = |i: usize| {
        if c.failed[i].is_empty() {
            "yes".to_string()
        } else {
            format!("no ({})", c.failed[i].join(", "))
        }
    };
    let _ = writeln!(
        o,
        "| all constraints met | {} | {} | {} | |\n",
        met(0),
        met(1),
        met(2)
    );
    o
}
