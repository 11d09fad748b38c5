//! The summary printed by `hoistopt check`.

use crate::assess::{traction_report, TractionReport};
use crate::motion::MotionError;
use crate::problem::Problem;
use crate::rope::standards::{self, SafetyReport};
use serde::Serialize;
use std::fmt::Write as _;

/// What `check` reports about a valid problem.
#[derive(Debug, Clone, Serialize)]
pub struct CheckSummary {
    /// Problem title, if any.
    pub title: Option<String>,
    /// Travel \[m\].
    pub travel_m: f64,
    /// Case labels (`up-1.00`, ...).
    pub cases: Vec<String>,
    /// Suspended mass per rope over the whole design space and every case: `[min, max]` \[kg\].
    pub per_rope_mass_range_kg: [f64; 2],
    /// Number of (rope type, rope count) combinations in the design space.
    pub combinations: usize,
    /// The baseline design, if any.
    pub baseline: Option<BaselineSummary>,
    /// Things that are valid but worth a second look (one sentence each).
    pub warnings: Vec<String>,
    /// Static traction check of the baseline (EN 81-50 5.11), when the problem has a counterweight and a
    /// baseline.
    pub traction: Option<TractionReport>,
    /// Calculation sheet of the baseline ([`crate::sheet`]; static figures only: `check` simulates
    /// nothing, so the simulated peaks are `null`), when the problem has a counterweight and a
    /// baseline.
    pub installation: Option<crate::sheet::Sheet>,
}

/// Baseline figures shown by `check`.
#[derive(Debug, Clone, Serialize)]
pub struct BaselineSummary {
    /// Flight time of the baseline jerk \[s\].
    pub flight_time_s: f64,
    /// Suspended mass per rope for each case, in case order \[kg\].
    pub per_rope_mass_kg: Vec<f64>,
    /// Static rope safety figures (no simulation: dynamic figures come from `simulate`).
    pub safety: SafetyReport,
}

/// Summarise a valid problem.
pub fn summarize(p: &Problem) -> Result<CheckSummary, MotionError> {
    let d = &p.design;
    let (f_min, f_max) = p
        .cases
        .iter()
        .map(|c| c.load_fraction)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
            (a.min(f), b.max(f))
        });
    let lo = p.per_rope_mass(d.frame_mass[0], d.rope_count[1], f_min);
    let hi = p.per_rope_mass(d.frame_mass[1], d.rope_count[0], f_max);
    let baseline = match &p.baseline {
        Some(b) => {
            let profile = crate::motion::Profile::new(
                p.hoistway.travel,
                p.drive.speed,
                p.drive.acceleration,
                b.jerks,
            )?;
            let rope = p.rope(&b.rope).expect("validated baseline rope");
            Some(BaselineSummary {
                safety: standards::assess(
                    &p.rope_safety(),
                    rope,
                    b.rope_count,
                    b.frame_mass,
                    None,
                    None,
                ),
                flight_time_s: profile.flight_time(),
                per_rope_mass_kg: p
                    .cases
                    .iter()
                    .map(|c| p.per_rope_mass(b.frame_mass, b.rope_count, c.load_fraction))
                    .collect(),
            })
        }
        None => None,
    };
    let traction = p.baseline.as_ref().and_then(|b| {
        let rope = p.rope(&b.rope).expect("validated baseline rope");
        // Validation guarantees every groove angle the check needs when a counterweight is given.
        traction_report(p, rope, b).and_then(Result::ok)
    });
    let mut warnings: Vec<String> = p.warnings.iter().map(|w| w.to_string()).collect();
    if p.damping.rope_loss_time == 0.0 && p.damping.car == 0.0 {
        warnings.push(
            "no damping given (damping.rope_loss_time = 0): the rope is modelled undamped, which is \
             conservative but unrealistic (steel ropes have a loss time of a few ms), and the simulator's \
             step rule then takes several times more steps (the seed problem: 2.5e5 against 6.6e4 \
             at a 3 ms loss time, 3.8 ×)"
                .to_string(),
        );
    }
    // With the hardest jerk of the design space the profile reaches the highest speed it can.
    let fastest = crate::motion::Profile::new(
        p.hoistway.travel,
        p.drive.speed,
        p.drive.acceleration,
        crate::motion::Jerks::uniform(d.jerk[1]),
    )?;
    let no_region = |prof: &crate::motion::Profile| !crate::assess::has_constant_region(prof);
    if no_region(&fastest) {
        warnings.push(format!(
            "no trip of the design space (travel {} m, jerk up to {} m/s^3) has a constant-acceleration \
             or cruise region: the vibration checks (limits.vibration_pp, limits.vibration_a95) are not evaluated",
            p.hoistway.travel, d.jerk[1]
        ));
    } else if let Some(b) = &p.baseline {
        let prof = crate::motion::Profile::new(
            p.hoistway.travel,
            p.drive.speed,
            p.drive.acceleration,
            b.jerks,
        )?;
        if no_region(&prof) {
            warnings.push(format!(
                "the baseline trip (travel {} m, jerks {:?} m/s^3) has no constant-acceleration or cruise \
                 region: its vibration checks (limits.vibration_pp, limits.vibration_a95) are not evaluated",
                p.hoistway.travel, b.jerks.0
            ));
        }
    }
    if fastest.peak_velocity() < p.drive.speed {
        warnings.push(format!(
            "the travel {:.1} m is too short to reach the rated speed {:.2} m/s (at most {:.2} m/s with jerk {} m/s^3)",
            p.hoistway.travel,
            p.drive.speed,
            fastest.peak_velocity(),
            d.jerk[1]
        ));
    }
    Ok(CheckSummary {
        warnings: {
            warnings.extend(crate::assess::braking_warnings(p));
            warnings
        },
        title: p.title.clone(),
        travel_m: p.hoistway.travel,
        cases: p.cases.iter().map(|c| c.label()).collect(),
        per_rope_mass_range_kg: [lo, hi],
        combinations: d.ropes.len() * (d.rope_count[1] - d.rope_count[0] + 1) as usize,
        baseline,
        traction,
        installation: p
            .baseline
            .as_ref()
            .and_then(|b| crate::assess::calculation_sheet(p, b, &[])),
    })
}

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
