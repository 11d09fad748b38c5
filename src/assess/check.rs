//! What `hoistopt check` finds in a valid problem without simulating: the suspended mass per rope
//! over the design space, the baseline's static rope safety (EN 81-20 5.5.2.2, EN 81-50 5.12) and
//! static traction (EN 81-50 5.11), its calculation sheet (static figures), and the warnings about
//! valid but doubtful inputs (no damping, an unreachable rated speed, no region for the vibration
//! checks, braking). `report::check` writes it as text; the CLI and `api::check` read it.

use crate::assess::{traction_report, TractionReport};
use crate::motion::MotionError;
use crate::problem::Problem;
use crate::rope::standards::{self, SafetyReport};
use serde::Serialize;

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
