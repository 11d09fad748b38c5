//! The "What governs the ride" section of the design report and its `results.json` field
//! `ride_excitation`, rendered from [`crate::assess::ride::RideExcitation`]: the governing vibration
//! figure with the profile alone, plus the runout, plus the ripple, each step's share, the drive
//! excitation's amplitude at the limit, and the Campbell crossings that excitation passes.

use crate::assess::ride::RideExcitation;
use crate::assess::EvalError;
use crate::sim::Campbell;
use std::fmt::Write;

/// The computed split, or why it could not be computed.
pub type Ride = Result<Option<RideExcitation>, EvalError>;

/// `results.json`'s `ride_excitation`: the split, `null` without a vibration constraint, or
/// `{"error": ...}` when a re-simulation failed.
pub fn json(ride: &Ride) -> serde_json::Value {
    match ride {
        Ok(r) => serde_json::to_value(r).unwrap_or(serde_json::Value::Null),
        Err(e) => serde_json::json!({ "error": e.to_string() }),
    }
}

/// Name of an excitation step in words.
fn step_name(s: &str) -> &'static str {
    match s {
        "profile" => "motion profile alone",
        "profile+runout" => "plus sheave runout",
        _ => "plus torque ripple (full model)",
    }
}

/// The Campbell line source of an excitation (`runout` → `eccentricity`).
fn line_source(excitation: &str) -> &'static str {
    if excitation == "runout" {
        "eccentricity"
    } else {
        "ripple"
    }
}

/// The report section (Markdown), with the crossings of `campbell` (the diagram of the case with
/// the largest p-p vibration) on the governing excitation's lines.
pub fn md(ride: &Ride, campbell: Option<&Campbell>) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "## What governs the ride\n");
    let r = match ride {
        Err(e) => {
            let _ = writeln!(o, "The excitation shares could not be computed: {e}.\n");
            return o;
        }
        Ok(None) => {
            let _ = writeln!(
                o,
                "No vibration constraint is evaluated, so no figure is split by excitation.\n"
            );
            return o;
        }
        Ok(Some(r)) => r,
    };
    let figure = if r.constraint == "vibration_a95" {
        "A95"
    } else {
        "maximum peak-to-peak"
    };
    let scenario = r
        .scenario
        .as_ref()
        .map(|s| format!(", scenario {s}"))
        .unwrap_or_default();
    let _ = write!(
        o,
        "The vibration figure nearest to its limit is the {figure} (`{}`) of case {}{scenario}: {:.3} m/s² against {:.3} m/s².",
        r.constraint, r.case, r.figure_mps2, r.limit_mps2
    );
    if !r.few_peaks_cases.is_empty() {
        let _ = writeln!(
            o,
            "\nThe A95 of {} rests on fewer than {} peak-to-peak values of at least {} m/s² (1/15 of the ISO 2631-1 perception threshold): with so few values the nearest-rank A95 is the largest of them, or is set by values far below any perceptible vibration; read the maximum there.",
            r.few_peaks_cases.join(", "),
            crate::comfort::MIN_PP_VALUES,
            crate::comfort::PP_NOISE_FLOOR_MPS2
        );
    }
    let _ = writeln!(o);
    if !r.drive_excitations {
        let _ = writeln!(
            o,
            "\nThe model has no drive excitation (no `[machine]` runout or torque ripple): the motion profile alone excites the ride, so the figure moves only with the design (frame mass, ropes, jerks).\n"
        );
        return o;
    }
    let _ = writeln!(
        o,
        "\nThe same run simulated again with the drive excitations switched on one after the other (the coupled drive's inertia and speed loop kept throughout); a share is a step's increment of the governing figure over the full figure:\n"
    );
    let _ = writeln!(
        o,
        "| Excitations | Max p-p [m/s²] | A95 [m/s²] | p-p values | Share of the {figure} |"
    );
    let _ = writeln!(o, "|---|---:|---:|---:|---:|");
    for s in &r.steps {
        let _ = writeln!(
            o,
            "| {} | {:.3} | {:.3} | {} | {:.0} % |",
            step_name(s.excitations),
            s.vibration_pp_max_mps2,
            s.vibration_pp_a95_mps2,
            s.vibration_pp_count,
            s.share * 100.0
        );
    }
    let _ = writeln!(o);
    if r.governing_excitation == "profile" {
        let _ = writeln!(
            o,
            "The motion profile gives the largest share: the drive's runout and ripple are not what limits the ride.\n"
        );
        return o;
    }
    let exc = r.governing_excitation;
    let _ = write!(
        o,
        "The {} gives the largest share (without it the figure is {:.3} m/s²). ",
        if exc == "runout" {
            "sheave runout"
        } else {
            "torque ripple"
        },
        r.without_governing_mps2.unwrap_or(f64::NAN)
    );
    match &r.to_limit {
        None => {
            let _ = writeln!(
                o,
                "No {exc} brings it to the limit: the figure is above the limit without it.\n"
            );
        }
        Some(t) => {
            let amount = if t.excitation == "runout" {
                format!(
                    "a runout of {:.4} mm (the problem's {:.4} mm)",
                    t.amplitude * 1e3,
                    t.present * 1e3
                )
            } else {
                format!("{:.2} times the problem's ripple amplitudes", t.amplitude)
            };
            let _ = writeln!(
                o,
                "The figure reaches its limit at {amount}: {:.3} m/s² re-simulated ({} simulations{}). A tolerance on the {exc} moves this figure where no design variable of the search does.\n",
                t.figure_mps2,
                t.simulations,
                if t.converged { "" } else { ", not converged to 0.5 %" }
            );
        }
    }
    if let Some(c) = campbell {
        let source = line_source(exc);
        let lines: Vec<_> = c
            .crossings
            .iter()
            .filter(|x| {
                c.excitations
                    .iter()
                    .any(|e| e.order == x.order && e.source == source)
            })
            .collect();
        if lines.is_empty() {
            let _ = writeln!(
                o,
                "No natural frequency crosses the {exc} line over the travel (Campbell diagram above): the {exc} excites the modes off resonance.\n"
            );
        } else {
            let _ = writeln!(
                o,
                "On its way the car passes these resonances of the {exc} (Campbell diagram above):\n"
            );
            for x in lines {
                let _ = writeln!(
                    o,
                    "- with the car {:.1} m above the bottom landing: mode {} at {:.3} Hz (order {})",
                    x.position_m, x.mode, x.frequency_hz, x.order
                );
            }
            let _ = writeln!(o);
        }
    }
    o
}
