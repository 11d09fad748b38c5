//! The summary printed by `hoistopt check`: the text of [`crate::assess::check::CheckSummary`].

use crate::assess::check::CheckSummary;
use crate::problem::Problem;
use std::fmt::Write as _;

/// Render the summary as text.
pub fn render_text(p: &Problem, s: &CheckSummary) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "valid: {}", s.title.as_deref().unwrap_or("(untitled)"));
    let _ = writeln!(
        o,
        "  travel {:.1} m, {:.2} m/s, {:.2} m/s²; cases: {}",
        s.travel_m,
        p.drive.speed,
        p.drive.acceleration,
        s.cases.join(", ")
    );
    let _ = writeln!(
        o,
        "  design space: {} combinations (rope type x count), per-rope suspended mass {:.1} to {:.1} kg",
        s.combinations, s.per_rope_mass_range_kg[0], s.per_rope_mass_range_kg[1]
    );
    for w in &s.warnings {
        let _ = writeln!(o, "  warning: {w}");
    }
    if let (Some(b), Some(bd)) = (&s.baseline, &p.baseline) {
        let masses: Vec<String> = b
            .per_rope_mass_kg
            .iter()
            .map(|m| format!("{m:.1}"))
            .collect();
        let _ = writeln!(
            o,
            "  baseline: {} x {}, frame {:.1} kg, jerks {:?} m/s³, flight time {:.3} s, per-rope mass [{}] kg",
            bd.rope_count,
            bd.rope,
            bd.frame_mass,
            bd.jerks.0,
            b.flight_time_s,
            masses.join(", ")
        );
        let sf = &b.safety;
        let _ = writeln!(
            o,
            "  baseline safety: S = {:.2}, required {:.2} (S_min {:.0}, S_f {:.2}, N_equiv {:.2}, D_t/d {:.1}), largest admissible frame {:.1} kg: {}",
            sf.factor,
            sf.required,
            sf.s_min,
            sf.s_f,
            sf.n_equiv,
            sf.d_ratio,
            sf.max_frame_mass_kg,
            if sf.pass { "pass".to_string() } else { format!("FAIL ({})", sf.failures.join("; ")) }
        );
    }
    if let Some(t) = &s.traction {
        for c in &t.conditions {
            let rule = match c.sense {
                crate::traction::Rule::AtMost => "≤",
                crate::traction::Rule::AtLeast => "≥",
            };
            // The margin of the ratio, as the report's tables give it.
            let margin = match c.sense {
                crate::traction::Rule::AtMost => c.e_f_alpha - c.ratio,
                crate::traction::Rule::AtLeast => c.ratio - c.e_f_alpha,
            };
            let verdict = if !c.applicable {
                "not applicable (safety device)"
            } else if c.pass {
                "pass"
            } else {
                "FAIL"
            };
            let _ = writeln!(
                o,
                "  baseline traction {}: ratio {:.3} {rule} e^(fα) {:.3} at {:.1} m, margin {:+.3}: {verdict}",
                c.name, c.ratio, c.e_f_alpha, c.worst_position_m, margin
            );
        }
        let _ = writeln!(
            o,
            "  baseline traction: smallest frame passing every condition {}",
            t.min_frame_mass_kg
                .map_or("none".to_string(), |m| format!("{m:.1} kg"))
        );
    }
    if let Some(s) = &s.installation {
        o.push_str(&sheet_text(p, s));
    }
    o
}

/// The baseline's calculation sheet as `check` prints it (static figures; rounded as on the report).
fn sheet_text(p: &Problem, s: &crate::sheet::Sheet) -> String {
    use crate::report::sheet::sig3;
    let kn = |v: f64| format!("{} kN", sig3(v * 1e-3));
    let mut o = String::new();
    let c = &s.static_tension_car_n;
    let w = &s.static_tension_cwt_n;
    let _ = writeln!(
        o,
        "  baseline sheet: counterweight {:.0} kg; rope forces car / counterweight side: bottom landing empty {} / {}, rated load {} / {}; top landing empty {} / {}, rated load {} / {}",
        s.counterweight_mass_kg,
        kn(c.bottom_empty),
        kn(w.bottom_empty),
        kn(c.bottom_rated),
        kn(w.bottom_rated),
        kn(c.top_empty),
        kn(w.top_empty),
        kn(c.top_rated),
        kn(w.top_rated)
    );
    let _ = writeln!(
        o,
        "  baseline sheet: sheave {} r/min at the rated speed, largest static torque {} kN·m ({}), largest static shaft load {} ({})",
        sig3(s.sheave_speed_rpm),
        sig3(s.static_torque_nm * 1e-3),
        s.static_torque_state,
        kn(s.shaft_load_n.worst),
        s.shaft_load_n.worst_condition
    );
    let _ = writeln!(
        o,
        "  baseline sheet: groove pressure {} N/mm² ({}) against {} N/mm² = (12.5 + 4 v)/(1 + v), EN 81-1:1998, informative: {}{}",
        sig3(s.groove_pressure_mpa),
        s.groove_pressure_formula,
        sig3(s.groove_pressure_limit_mpa),
        if s.groove_pressure_pass { "pass" } else { "EXCEEDED" },
        if p.limits.groove_pressure { " (constraint)" } else { " (reported only)" }
    );
    o
}
