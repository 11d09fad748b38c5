//! The Pareto front in the design report (`objective.minimize = "pareto"`): the report section, the
//! `pareto.svg` plot and the `pareto` list of `results.json`. The front itself is computed by
//! `optimize::pareto`; this module only presents it.

use std::fmt::Write as _;

use serde_json::{json, Value};

use super::plot::{line_chart, Chart, Line};
use crate::optimize::pareto::{ParetoFront, PARETO_COMBINATIONS};
use crate::problem::ParetoAgainst;

/// The second axis in words, its label with unit, the level's bound in words and the ladder's
/// span in words.
fn axis_words(a: ParetoAgainst) -> (&'static str, &'static str, &'static str, &'static str) {
    match a {
        ParetoAgainst::FlightTime => (
            "flight time",
            "flight time [s]",
            "`flight time <= level` (an exact lower bound on the jerk)",
            "from the fastest to the slowest admissible trip",
        ),
        ParetoAgainst::MovingMass => (
            "moving mass",
            "moving mass [kg]",
            "`moving mass <= level` (an exact upper bound on the frame mass of each combination: the moving mass is the frame plus its ropes)",
            "from the lightest to the heaviest moving mass of the combinations' frame ranges",
        ),
    }
}

/// Half-width of the cross marking the knee in `pareto.svg`, as a fraction of each axis' range [-].
const KNEE_MARK_FRACTION: f64 = 0.02;

/// The report section: how the front was found, its points as a table, the knee and why.
pub fn md(front: &ParetoFront) -> String {
    let mut o = String::new();
    let (name, _, bound, span) = axis_words(front.against);
    let _ = writeln!(o, "## Pareto front: vibration against {name}\n");
    let _ = writeln!(
        o,
        "Each point is a feasible design (every limit held in every scenario and load case, final run at full \
         settings) that no other found design beats on both the {name} and the worst-case peak-to-peak \
         vibration. Method: for a ladder of {name} levels, the least worst-case vibration subject to \
         {bound} and every other limit; {} levels searched \
         ({} equally spaced {span}, then the largest gaps of the \
         front filled), over the {} best (rope, count) combinations of the vibration search ({}). {} distinct \
         designs simulated for the front; {} level optima dropped by the final runs (dominated or failing a \
         limit there). Largest gap between neighbours: {:.3} of the front's ranges.\n",
        front.levels.len(),
        crate::optimize::pareto::PARETO_LEVELS,
        PARETO_COMBINATIONS,
        front.combinations.join(", "),
        front.evaluations,
        front.dropped_in_final,
        front.largest_gap
    );
    if front.points.is_empty() {
        let _ = writeln!(o, "No feasible design was found: the front is empty.\n");
        return o;
    }
    let _ = writeln!(
        o,
        "| # | rope | count | frame [kg] | jerk [m/s³] | flight time [s] | worst p-p [m/s²] | moving mass [kg] | |\n|---|---|---|---|---|---|---|---|---|"
    );
    for (i, p) in front.points.iter().enumerate() {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {:.1} | {:.4} | {:.3} | {:.4} | {:.1} | {} |",
            i + 1,
            p.design.rope,
            p.design.rope_count,
            p.design.frame_mass,
            p.design.jerks.0[0],
            p.flight_time_s,
            p.vibration_pp_mps2,
            p.moving_mass_kg,
            if front.knee == Some(i) {
                "**knee: recommended**"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "Recommendation: {}{}.\n",
        front
            .knee
            .map(|k| format!("point {} (", k + 1))
            .unwrap_or_default(),
        if front.knee.is_some() {
            format!(
                "{})",
                crate::report::explain::knee_reason(&front.knee_reason)
            )
        } else {
            crate::report::explain::knee_reason(&front.knee_reason)
        }
    );
    let _ = writeln!(o, "![Pareto front](pareto.svg)\n");
    o
}

/// `pareto.svg`: the front (worst-case p-p against flight time) with the knee marked by a cross.
pub fn svg(front: &ParetoFront) -> String {
    let (name, label, _, _) = axis_words(front.against);
    let t: Vec<f64> = front.points.iter().map(|p| p.axis(front.against)).collect();
    let v: Vec<f64> = front.points.iter().map(|p| p.vibration_pp_mps2).collect();
    let range = |x: &[f64]| {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &y| {
                (l.min(y), h.max(y))
            });
        if hi > lo {
            hi - lo
        } else {
            lo.abs().max(1.0)
        }
    };
    let (dt, dv) = (
        KNEE_MARK_FRACTION * range(&t),
        KNEE_MARK_FRACTION * range(&v),
    );
    // A cross as one polyline: left to right through the knee, back to it, then top to bottom.
    let (kx, ky): (Vec<f64>, Vec<f64>) = match front.knee {
        Some(k) => {
            let (x, y) = (t[k], v[k]);
            (vec![x - dt, x + dt, x, x, x], vec![y, y, y, y + dv, y - dv])
        }
        None => (Vec::new(), Vec::new()),
    };
    let mut lines = vec![Line {
        label: "front (non-dominated designs)".into(),
        x: &t,
        y: &v,
        dashed: false,
    }];
    if front.knee.is_some() {
        lines.push(Line {
            label: "knee (recommended)".into(),
            x: &kx,
            y: &ky,
            dashed: false,
        });
    }
    line_chart(&Chart {
        title: format!(
            "Pareto front: worst-case vibration against {name} ({} points)",
            front.points.len()
        ),
        x_label: label.into(),
        y_label: "worst-case max p-p vibration [m/s²]".into(),
        lines,
        width: 900,
        height: 480,
    })
}

/// The `pareto` list of `results.json` (one object per point, by flight time ascending) and the
/// `pareto_knee` summary.
pub fn json(front: &ParetoFront) -> (Value, Value) {
    let list: Vec<Value> = front
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            json!({
                "design": p.design,
                "flight_time_s": p.flight_time_s,
                "vibration_pp_mps2": p.vibration_pp_mps2,
                "moving_mass_kg": p.moving_mass_kg,
                level_key(front.against): p.level,
                "knee": front.knee == Some(i),
            })
        })
        .collect();
    let summary = json!({
        "knee": front.knee,
        "reason": crate::report::explain::knee_reason(&front.knee_reason),
        "against": front.against,
        levels_key(front.against): front.levels,
        "combinations": front.combinations,
        "evaluations": front.evaluations,
        "dropped_in_final": front.dropped_in_final,
        "largest_gap": front.largest_gap,
    });
    (Value::Array(list), summary)
}

/// The key of a point's level in `results.json`: `level_s` (flight time) or `level_kg` (moving mass).
fn level_key(a: ParetoAgainst) -> &'static str {
    match a {
        ParetoAgainst::FlightTime => "level_s",
        ParetoAgainst::MovingMass => "level_kg",
    }
}

/// The key of the levels searched in `results.json`: `levels_s` or `levels_kg`.
fn levels_key(a: ParetoAgainst) -> &'static str {
    match a {
        ParetoAgainst::FlightTime => "levels_s",
        ParetoAgainst::MovingMass => "levels_kg",
    }
}
