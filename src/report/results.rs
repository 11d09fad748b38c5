//! `results.json` of the design report: the problem, the recommended design with its constraints,
//! the candidates, sensitivities, optimiser settings and counters, the Campbell diagram, the ride's
//! excitation shares, the stops and the Pareto front, one key or value per line.

use crate::comfort::ComfortSettings;
use crate::optimize::solve::Solution;
use crate::problem::Problem;
use crate::report::{SCHEMA_VERSION, TOOL_VERSION};
use serde_json::json;

pub use crate::optimize::solve::Timing;

/// `emergency_stop` (with `[emergency_stop]`) and `landing` of the recommended design added to
/// `results.json`, as `simulate` adds them to `simulation.json`.
fn with_stops_json(
    mut doc: serde_json::Value,
    problem: &Problem,
    sol: &Solution,
) -> serde_json::Value {
    if let Some(o) = doc.as_object_mut() {
        if problem.emergency_stop.is_some() {
            let list: Vec<_> = sol.recommended_stops.iter().map(|(r, _)| r).collect();
            o.insert("emergency_stop".into(), json!(list));
        }
        if let Some(l) = &sol.recommended_landing {
            o.insert("landing".into(), json!(l));
        }
    }
    doc
}

/// The text of `results.json`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn results_json(
    problem: &Problem,
    file: &str,
    sol: &Solution,
    comfort: &ComfortSettings,
    timing: Option<Timing>,
    campbell: serde_json::Value,
    sheet: &crate::assess::facts::DesignFacts,
    ride: &crate::report::ride::Ride,
) -> String {
    let rec = sol.recommended_evaluation();
    let (installation, cost_of_mass) = crate::report::sheet::json(sheet);
    let candidates: Vec<_> = sol
        .candidates
        .iter()
        .map(|c| {
            json!({
                "rope": c.rope,
                "rope_count": c.rope_count,
                "balance": c.balance,
                "max_frame_mass_kg": c.max_frame_mass_kg,
                "frame_window": c.frame_window,
                "screened_reason": c.screened_reason.as_ref().map(crate::report::explain::screen_reason),
                "rank": c.rank,
                "why_lost": c.why_lost.as_ref().map(crate::report::explain::why_lost),
                "design": c.evaluation.as_ref().map(|e| &e.design),
                "objective": c.evaluation.as_ref().map(|e| e.objective),
                "feasible": c.evaluation.as_ref().map(|e| e.feasible),
                "flight_time_s": c.evaluation.as_ref().map(|e| e.flight_time_s),
                "search": c.search,
            })
        })
        .collect();
    let doc = json!({
        "schema_version": SCHEMA_VERSION,
        "tool_version": TOOL_VERSION,
        "problem_file": file,
        "problem": problem,
        "status": sol.status,
        "objective": problem.objective,
        "recommended": rec,
        "constraints": rec.constraints,
        "traction": rec.traction,
        "installation": installation,
        "cost_of_mass": cost_of_mass,
        "warnings": crate::assess::warnings(problem, rec),
        "binding": sol.binding,
        "sensitivities": crate::report::sensitivity::records(&sol.sensitivities),
        "candidates": candidates,
        "baseline": sol.baseline.as_ref().map(|(e, _)| e),
        "optimizer": {
            "method": sol.search_settings.method,
            "seed": sol.search_settings.seed,
            "settings": sol.search_settings,
            "evaluations": sol.info.evaluations,
            "stage_statuses": sol.candidates.iter().filter_map(|c| c.search.as_ref().map(|s| json!({
                "rope": c.rope, "rope_count": c.rope_count,
                "global": s.global_status, "local": s.local_status, "evaluations": s.evaluations,
            }))).collect::<Vec<_>>(),
            "wall_time_s": timing.as_ref().map(|t| t.total_s),
            "timing": timing,
        },
        "model": problem.model,
        "comfort_settings": comfort,
        "campbell": campbell,
    });
    let mut doc = with_stops_json(doc, problem, sol);
    doc["ride_excitation"] = crate::report::ride::json(ride);
    let mut doc = crate::report::with_scenarios(doc, problem);
    if let (Some(f), Some(map)) = (&sol.pareto, doc.as_object_mut()) {
        let (list, knee) = crate::report::pareto::json(f);
        map.insert("pareto".into(), list);
        map.insert("pareto_knee".into(), knee);
    }
    json_one_space(&doc)
}

/// `results.json`'s layout: one key or value per line, indented by one space per level (a
/// quarter of the file is indentation at two spaces; one keeps the shipped reports within their
/// size budget and the file as readable and as line-diffable).
fn json_one_space(doc: &serde_json::Value) -> String {
    use serde::Serialize;
    let mut out = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(b" ");
    let mut ser = serde_json::Serializer::with_formatter(&mut out, fmt);
    doc.serialize(&mut ser).expect("serialisable");
    String::from_utf8(out).expect("serde_json writes UTF-8") + "\n"
}
