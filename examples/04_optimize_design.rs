//! Example 4: the design search through the library, on a reduced version of the seed problem (one rope
//! type, two rope counts, so it runs in a few seconds; `hoistopt solve problems/seed-108m.toml` searches
//! the whole space).
//!
//! Run with `cargo run --release --example 04_optimize_design`. `solve` screens the (rope, count)
//! combinations with the EN 81 rules, searches frame mass and jerk of each remaining combination
//! (global stage, then the clarabel SQP refinement), evaluates every combination's best design again at
//! full settings and ranks them: feasible first, objective, then fewer ropes, then lighter frame.

use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::solve::{screen, solve, SolveStatus};
use hoistopt::problem::Problem;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let text = include_str!("../problems/seed-108m.toml")
        .replace(
            "ropes = [\"seed-13\", \"8x19S-FC-12\", \"8x19S-FC-13\"]",
            "ropes = [\"seed-13\"]",
        )
        .replace("rope_count = [4, 8]", "rope_count = [6, 7]");
    let problem = Problem::from_toml_str(&text)?;

    // Screening alone needs no simulation: traction (EN 81-50 5.11) bounds the frame mass from below
    // and the rope safety factor from above, both exactly.
    let (combos, windows) = screen(&problem);
    for (c, w) in combos.iter().zip(&windows) {
        println!(
            "{} x {}: frame window [{}, {:.1}] kg{}",
            c.rope_count,
            c.rope,
            w.traction_min_kg
                .map_or("-".to_string(), |m| format!("{m:.1}")),
            w.safety_max_kg,
            c.screened_reason
                .as_ref()
                .map(|r| format!(
                    " (dropped: {})",
                    hoistopt::report::explain::screen_reason(r)
                ))
                .unwrap_or_default()
        );
    }

    let progress = |done: usize, best: f64| {
        eprintln!("  {done} combination search(es) done, best objective so far {best:.4}");
    };
    let sol = solve(&problem, &ComfortSettings::default(), &progress, &|_| {})?;
    let ev = sol.recommended_evaluation();
    let d = &ev.design;
    println!(
        "\n{}: {} x {}, frame {:.1} kg, jerk {:.3} m/s^3, trip {:.2} s",
        if sol.status == SolveStatus::Feasible {
            "recommended"
        } else {
            "least-violating"
        },
        d.rope_count,
        d.rope,
        d.frame_mass,
        d.jerks.0[0],
        ev.flight_time_s
    );
    for c in &ev.constraints {
        println!(
            "  {:<14} {:>10.4} {:<6} limit {:>8.4}  {}",
            c.name,
            c.value,
            c.unit,
            c.limit,
            if c.pass { "pass" } else { "FAIL" }
        );
    }
    println!("{} evaluations in all", sol.info.evaluations);
    Ok(())
}
