//! The design report of `solve`: `report.md`, `report.html` (linking the plots), `results.json`, SVG plots
//! and the CSV time series of the recommended design.

use crate::assess::facts::DesignFacts;
use crate::assess::objective_unit;
use crate::comfort::ComfortSettings;
use crate::optimize::solve::{Solution, SolveStatus};
use crate::problem::{Design, Objective, Problem, DESIGN_FIELDS};
use crate::report::explain;
use crate::report::figures::{
    campbell_plot, convergence_plot, design_space_plot, disp_tension_plot, profile_plot,
    vibration_plot,
};
use crate::report::fmt::{self, Kind};
use crate::report::html::markdown_to_html;
use crate::report::results::results_json;
use crate::report::{series_csv, CsvRate, TOOL_VERSION};
use crate::sim::Response;
use std::fmt::Write as _;

pub use crate::report::results::Timing;

/// Every file of the report, as (file name, contents); the case CSVs at `csv` ([`CsvRate`]);
/// `facts` are the recommended design's figures beyond its evaluation ([`DesignFacts::of`]).
pub fn render(
    problem: &Problem,
    problem_file: &str,
    sol: &Solution,
    comfort: &ComfortSettings,
    timing: Option<Timing>,
    csv: CsvRate,
    facts: &DesignFacts,
) -> Vec<(String, String)> {
    let campbell = facts.campbell.as_ref();
    let rec = sol.recommended_evaluation();
    let mut files: Vec<(String, String)> = Vec::new();
    let mut svgs: Vec<(String, String)> = Vec::new();

    // Plots.
    let profile = &sol.recommended_responses[0].profile;
    svgs.push(("profile.svg".into(), profile_plot(profile)));
    for (i, c) in rec.cases.iter().enumerate() {
        let r = &sol.recommended_responses[i];
        let base = sol.baseline.as_ref().map(|(_, resp)| &resp[i]);
        svgs.push((
            format!("vibration-{}.svg", c.label),
            vibration_plot(&c.label, r, base, comfort, problem.limits.vibration_pp),
        ));
    }
    // Every evaluation has at least one case (validation requires one).
    let gov = crate::assess::campbell::governing_vibration_case(rec).unwrap_or(0);
    let r = &sol.recommended_responses[gov];
    let label = &rec.cases[gov].label;
    svgs.push((
        "displacement-tension.svg".into(),
        disp_tension_plot(label, r),
    ));
    if let Some(c) = campbell {
        svgs.push((
            "campbell.svg".into(),
            campbell_plot(label, crate::report::campbell_model_name(r), c),
        ));
    }
    svgs.push((
        "design-space.svg".into(),
        design_space_plot(problem, sol, objective_name(problem.objective)),
    ));
    svgs.push(("convergence.svg".into(), convergence_plot(sol)));
    if let Some(f) = &sol.pareto {
        svgs.push(("pareto.svg".into(), crate::report::pareto::svg(f)));
    }
    if let Some(svg) = crate::report::stops::svg(sol) {
        svgs.push((crate::report::stops::STOP_PLOT.into(), svg));
    }

    let md = report_md(
        problem,
        problem_file,
        sol,
        comfort,
        timing.clone(),
        gov,
        campbell,
        facts,
        &facts.ride,
    );
    files.push((
        "report.html".into(),
        markdown_to_html(
            &format!("hoistopt design report: {}", title(problem, problem_file)),
            &md,
            &svgs,
        ),
    ));
    files.push(("report.md".into(), md));
    files.push((
        "results.json".into(),
        results_json(
            problem,
            problem_file,
            sol,
            comfort,
            timing,
            crate::report::campbell_json(label, r, campbell),
            facts,
            &facts.ride,
        ),
    ));
    for (i, c) in rec.cases.iter().enumerate() {
        let r = &sol.recommended_responses[i];
        files.push((format!("case-{}.csv", c.label), series_csv(&r.series, csv)));
    }
    files.extend(crate::report::stops::csv_files(sol));
    files.extend(svgs);
    files
}

/// The title block of a calculation sheet: project, revision, engineer (the problem's optional
/// keys, "–" when not given), the date ([`fmt::report_date`]: `SOURCE_DATE_EPOCH`'s day when set,
/// so reruns stay byte-identical, else today, UTC), the problem file and the tool's version.
pub(crate) fn title_block(problem: &Problem, file: &str) -> String {
    let text = |v: &Option<String>| v.as_deref().map_or("–".to_string(), md_text);
    // A malformed SOURCE_DATE_EPOCH is refused by the command before it solves.
    let date = fmt::report_date().unwrap_or_else(|e| e);
    format!(
        "| project | revision | engineer | date | problem file | tool |\n|---|---|---|---|---|---|\n\
         | {} | {} | {} | {date} | `{file}` | hoistopt {TOOL_VERSION} |\n\n",
        text(&problem.project),
        text(&problem.revision),
        text(&problem.engineer),
    )
}

fn title(problem: &Problem, file: &str) -> String {
    problem.title.clone().unwrap_or_else(|| file.to_string())
}

/// User text (a title, a rope id) as Markdown text: `&`, `<` and `>` as entities (no raw HTML gets
/// into `report.md`) and `|` escaped (a table cell stays one cell); `report.html` shows the text as
/// typed.
fn md_text(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('|', "\\|")
}

use crate::problem::tables::design::jerks_text;

fn objective_name(o: Objective) -> &'static str {
    match o {
        Objective::Vibration => "worst-case max peak-to-peak vibration",
        Objective::FlightTime => "flight time",
        Objective::MovingMass => "moving mass",
        Objective::Pareto => "worst-case max peak-to-peak vibration against flight time (Pareto front, knee recommended)",
    }
}

/// The recommendation in one sentence. It names every check that fails: the violated constraints of
/// an infeasible result with their governing cases, and every failing reported-only check
/// ([`crate::assess::warnings`]); it says "meets" only when nothing fails.
fn headline(
    problem: &Problem,
    sol: &Solution,
    warnings: &[crate::assess::Warning],
    worst_pp: f64,
) -> String {
    let rec = sol.recommended_evaluation();
    let d = &rec.design;
    let fails_too = if warnings.is_empty() {
        String::new()
    } else {
        let list: Vec<String> = warnings.iter().map(|w| w.text()).collect();
        format!(
            " **It FAILS {} reported-only check{}: {}.** {} not a constraint of this problem ({} makes {} one), \
             so {}; do not sign the design without resolving {}.",
            warnings.len(),
            if warnings.len() == 1 { "" } else { "s" },
            list.join("; "),
            if warnings.len() == 1 { "It is" } else { "They are" },
            warnings
                .iter()
                .map(|w| format!("`{} = true`", w.constraint_key))
                .collect::<Vec<_>>()
                .join(", "),
            if warnings.len() == 1 { "it" } else { "each" },
            match sol.status {
                SolveStatus::Feasible => "the status stays feasible",
                SolveStatus::Infeasible => "it does not enter the status",
            },
            if warnings.len() == 1 { "it" } else { "them" },
        )
    };
    match sol.status {
        SolveStatus::Feasible => {
            let traction = match &rec.traction {
                Some(t) => format!(
                    ", traction (EN 81-50 5.11; smallest admissible frame {})",
                    t.min_frame_mass_kg
                        .map_or("none".to_string(), |m| fmt::qty(Kind::Mass, m))
                ),
                None => String::new(),
            };
            let stops = match rec
                .constraints
                .iter()
                .find(|c| c.name == crate::assess::ConstraintId::StopTraction)
            {
                Some(c) => format!(
                    ", the {} emergency stops (stop_traction: ratio at most {:.3} of e^(fα), stop {})",
                    rec.stops.len(),
                    c.value,
                    c.case.as_deref().unwrap_or("-")
                ),
                None if !rec.stops.is_empty() => {
                    let checked: Vec<&str> = [
                        (crate::assess::ConstraintId::StopSlack, "no slack rope"),
                        (crate::assess::ConstraintId::StopDeceleration, "the car's retardation"),
                        (crate::assess::ConstraintId::StopHeld, "the brake's hold"),
                    ]
                    .iter()
                    .filter(|(n, _)| rec.constraints.iter().any(|c| c.name == *n))
                    .map(|(_, w)| *w)
                    .collect();
                    format!(
                        ", the {} emergency stops ({}; rope slip is not a constraint)",
                        rec.stops.len(),
                        checked.join(", ")
                    )
                }
                None => String::new(),
            };
            let holds = format!(
                "the rope safety rules (S = {:.3}, required {:.3}){traction}{stops} and every comfort limit in all {} load \
                 cases, with a worst vibration of {} peak-to-peak (limit {})",
                rec.safety.factor,
                rec.safety.required,
                rec.cases.len(),
                fmt::qty(Kind::Accel, worst_pp),
                fmt::qty(Kind::Accel, problem.limits.vibration_pp)
            );
            let lead = format!(
                "**Use {} ropes of type {} with a {} car frame and jerk {}** (trip {})",
                d.rope_count,
                md_text(&d.rope),
                fmt::qty(Kind::Mass, d.frame_mass),
                jerks_text(&d.jerks),
                fmt::qty(Kind::Time, rec.flight_time_s),
            );
            if warnings.is_empty() {
                format!("{lead}: it meets {holds}.\n")
            } else {
                format!("{lead}: every constraint holds: {holds}.{fails_too}\n")
            }
        }
        SolveStatus::Infeasible => {
            let failed: Vec<String> = rec
                .constraints
                .iter()
                .filter(|c| !c.pass)
                .map(|c| match &c.case {
                    Some(k) => format!("{} (case {k})", c.name),
                    None => c.name.to_string(),
                })
                .collect();
            let failing_cases: Vec<&str> = rec
                .cases
                .iter()
                .filter(|c| !c.comfort.checks.iter().all(|k| k.pass))
                .map(|c| c.label.as_str())
                .collect();
            let cases = if failing_cases.is_empty() {
                String::new()
            } else {
                format!(
                    " Load cases failing a comfort limit: {}.",
                    failing_cases.join(", ")
                )
            };
            format!(
                "**No design in the design space meets every constraint.** The least-violating design is {} ropes \
                 of type {} with a {} car frame and jerk {}; it violates: **{}**.{cases} Relax these limits or \
                 widen the design space.{fails_too}\n",
                d.rope_count,
                md_text(&d.rope),
                fmt::qty(Kind::Mass, d.frame_mass),
                jerks_text(&d.jerks),
                failed.join(", ")
            )
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn report_md(
    problem: &Problem,
    file: &str,
    sol: &Solution,
    comfort: &ComfortSettings,
    timing: Option<Timing>,
    gov: usize,
    campbell: Option<&crate::sim::Campbell>,
    sheet: &DesignFacts,
    ride: &crate::report::ride::Ride,
) -> String {
    let rec = sol.recommended_evaluation();
    let unit = objective_unit(problem.objective);
    let ounit = fmt::unit(unit);
    let mut o = String::new();
    let _ = writeln!(o, "# Design report: {}\n", md_text(&title(problem, file)));
    o.push_str(&title_block(problem, file));

    // The recommendation in one sentence.
    let _ = writeln!(o, "## Recommendation\n");
    let worst_pp = rec
        .cases
        .iter()
        .map(|c| c.comfort.vibration_pp_max_mps2)
        .fold(0.0, f64::max);
    let warnings = crate::assess::warnings(problem, rec);
    let _ = writeln!(o, "{}", headline(problem, sol, &warnings, worst_pp));
    let _ = writeln!(
        o,
        "Objective: {} ({ounit}). Binding constraints and bounds (margin within 1 % of the limit, violated, or a design variable on its bound): {}.\n",
        objective_name(problem.objective),
        crate::report::explain::binding_list(&sol.binding)
    );

    if let Some(f) = &sol.pareto {
        o.push_str(&crate::report::pareto::md(f));
    }
    o.push_str(&inputs_md(problem));

    o.push_str(&design_md(problem, sol));
    o.push_str(&constraints_md(sol));
    if let Some(t) = &rec.traction {
        o.push_str(&traction_md(problem, t));
    }
    o.push_str(&crate::report::sensitivity::sensitivities_md(
        sol,
        &crate::quantity::unit(unit),
    ));
    o.push_str(&crate::report::sheet::md(problem, sheet));

    o.push_str(&baseline_md(problem, sol));
    o.push_str(&ranking_md(problem, sol));
    o.push_str(&ride_md(problem, sol));
    o.push_str(&safety_md(sol));
    o.push_str(&crate::report::stops::md(problem, sol));

    o.push_str(&dynamics_md(problem, sol, gov, campbell, ride));
    o.push_str(&settings_md(problem, file, sol, comfort, timing));
    // Every evaluation has at least one case (validation requires one); all cases share the drive.
    let drive = sol
        .recommended_responses
        .first()
        .map_or(&crate::sim::DriveModel::Rigid, |r| &r.drive);
    o.push_str(&assumptions_md(problem, drive));
    o
}

/// The design table of the recommended design.
fn design_md(problem: &Problem, sol: &Solution) -> String {
    let rec = sol.recommended_evaluation();
    let d = &rec.design;
    let mut o = String::new();
    // Design table.
    let _ = writeln!(o, "## Design\n");
    let _ = writeln!(o, "| item | value |\n|---|---|");
    let (combination, variables): (Vec<_>, Vec<_>) =
        DESIGN_FIELDS.iter().partition(|f| f.combination);
    for f in combination.into_iter().chain(variables) {
        let Some(v) = (f.get)(d) else { continue };
        let _ = writeln!(o, "| {} | {} |", f.label, md_text(&(f.show)(&v)));
        if f.key == "rope" {
            // The catalogue's figures of the chosen rope.
            let rope = problem.rope(&d.rope).expect("evaluated rope");
            let _ = writeln!(
                o,
                "| rope data | d = {:.1} mm, {:.3} kg/m, MBL {:.1} kN, EA {:.2} MN ({}) |",
                rope.diameter * 1e3,
                rope.linear_density,
                rope.breaking_load * 1e-3,
                rope.axial_stiffness * 1e-6,
                rope.source
            );
        }
    }
    let masses: Vec<String> = rec
        .cases
        .iter()
        .map(|c| format!("{} ({})", fmt::qty(Kind::Mass, c.per_rope_mass_kg), c.label))
        .collect();
    let _ = writeln!(o, "| suspended mass per rope | {} |", masses.join(", "));
    let _ = writeln!(
        o,
        "| flight time | {} |",
        fmt::qty(Kind::Time, rec.flight_time_s)
    );
    let _ = writeln!(
        o,
        "| moving mass (frame + ropes + compensation) | {} |\n",
        fmt::qty(Kind::Mass, rec.moving_mass_kg)
    );

    o
}

/// The constraint table: label and key, value, limit and margin in the unit of the value.
fn constraints_md(sol: &Solution) -> String {
    let rec = sol.recommended_evaluation();
    let mut o = String::new();
    // Constraints.
    let _ = writeln!(o, "## Constraints\n");
    let _ = writeln!(
        o,
        "Worst case governs. Margin = limit − value for a maximum, value − limit for a minimum, in the unit of the value (a traction ratio's margin is that of the ratio).\n"
    );
    let scenario_column = !rec.scenarios.is_empty();
    if scenario_column {
        let _ = writeln!(
            o,
            "Every case is simulated in each of {} scenarios of the uncertain inputs (`[uncertainty]`); \
             the worst scenario x case governs, and case labels carry the scenario's number (`-s1`, ...).\n",
            rec.scenarios.len()
        );
        let _ = writeln!(o, "| constraint | value | limit | margin | pass | governing case | governing scenario |\n|---|---|---|---|---|---|---|");
    } else {
        let _ = writeln!(o, "| constraint | value | limit | margin | pass | governing case |\n|---|---|---|---|---|---|");
    }
    for c in &rec.constraints {
        let sense = match c.sense {
            crate::assess::Sense::Max => "≤",
            crate::assess::Sense::Min => "≥",
        };
        let kind = c.name.kind(c.unit);
        let _ = writeln!(
            o,
            "| {} | {} | {} {} | {} | {} | {} |",
            c.name.label_key(),
            fmt::qty(kind, c.value),
            sense,
            fmt::qty(kind, c.limit),
            fmt::signed(kind, c.margin),
            if !c.evaluated {
                "not evaluated"
            } else if c.pass {
                "pass"
            } else {
                "**FAIL**"
            },
            c.case.as_deref().unwrap_or("all")
        );
        if scenario_column {
            // Replace the row's end with the scenario cell.
            o.pop();
            let _ = writeln!(o, " {} |", c.scenario.as_deref().unwrap_or("all"));
        }
    }
    let _ = writeln!(o);

    o
}

/// The comparison of the recommended design with the baseline (nothing without a baseline).
fn baseline_md(problem: &Problem, sol: &Solution) -> String {
    let rec = sol.recommended_evaluation();
    let d = &rec.design;
    let okind = Kind::of_unit(objective_unit(problem.objective));
    let mut o = String::new();
    // Baseline.
    if let Some((b, _)) = &sol.baseline {
        let _ = writeln!(o, "## Comparison with the baseline\n");
        let _ = writeln!(o, "| quantity | baseline | recommended |\n|---|---|---|");
        let bd = &b.design;
        let _ = writeln!(
            o,
            "| rope | {} x {} | {} x {} |",
            bd.rope_count,
            md_text(&bd.rope),
            d.rope_count,
            md_text(&d.rope)
        );
        for f in DESIGN_FIELDS {
            let Some(words) = f.compared else { continue };
            let shown =
                |x: &Design| (f.get)(x).map_or("–".to_string(), |v| md_text(&(f.show)(&v)));
            let _ = writeln!(o, "| {words} | {} | {} |", shown(bd), shown(d));
        }
        let _ = writeln!(
            o,
            "| flight time | {} | {} |",
            fmt::qty(Kind::Time, b.flight_time_s),
            fmt::qty(Kind::Time, rec.flight_time_s)
        );
        let _ = writeln!(
            o,
            "| objective ({}) | {} | {} |",
            objective_name(problem.objective),
            fmt::qty(okind, b.objective),
            fmt::qty(okind, rec.objective)
        );
        // The registry's metrics of the comparison, each at its worst case.
        for (m, _) in crate::assess::metric::columns(|c| c.baseline) {
            let worst = |ev: &crate::assess::Evaluation| {
                ev.cases.iter().map(|c| m.number(ev, c)).fold(0.0, f64::max)
            };
            let _ = writeln!(
                o,
                "| worst {} | {} | {} |",
                m.label,
                fmt::qty(m.kind, worst(b)),
                fmt::qty(m.kind, worst(rec))
            );
        }
        let _ = writeln!(
            o,
            "| rope safety factor | {:.2} | {:.2} |",
            b.safety.factor, rec.safety.factor
        );
        let _ = writeln!(
            o,
            "| moving mass | {} | {} |",
            fmt::qty(Kind::Mass, b.moving_mass_kg),
            fmt::qty(Kind::Mass, rec.moving_mass_kg)
        );
        let _ = writeln!(
            o,
            "| all constraints met | {} | {} |\n",
            if b.feasible { "yes" } else { "no" },
            if rec.feasible { "yes" } else { "no" }
        );
    }

    o
}

/// The ranking of the (rope, count) combinations and the ones the rope rules closed.
fn ranking_md(problem: &Problem, sol: &Solution) -> String {
    let unit = objective_unit(problem.objective);
    let ounit = fmt::unit(unit);
    let okind = Kind::of_unit(unit);
    let mut o = String::new();
    // Ranking.
    let _ = writeln!(o, "## Ranking of the (rope, count) combinations\n");
    let _ = writeln!(
        o,
        "The best design of every combination, final run at full model settings.\n"
    );
    let _ = writeln!(o, "Frame window: the smallest frame mass passing every traction condition (EN 81-50 5.11) and the largest meeting the rope safety factor; the search stays inside it.\n");
    let _ = writeln!(o, "| rank | rope | count | frame [kg] | frame window [kg] | jerk | objective [{ounit}] | feasible | why it lost |\n|---|---|---|---|---|---|---|---|---|");
    let mut ranked: Vec<&crate::optimize::solve::Candidate> =
        sol.candidates.iter().filter(|c| c.rank.is_some()).collect();
    ranked.sort_by_key(|c| c.rank);
    for c in &ranked {
        let ev = c
            .evaluation
            .as_ref()
            .expect("ranked candidates are evaluated");
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.rank.unwrap_or(0),
            md_text(&c.rope),
            count_text(c),
            fmt::num(Kind::Mass, ev.design.frame_mass),
            window_text(&c.frame_window),
            jerks_text(&ev.design.jerks),
            fmt::num(okind, ev.objective),
            if ev.feasible { "yes" } else { "no" },
            match (&c.why_lost, c.search.as_ref().is_some_and(|s| s.refined)) {
                _ if c.screened_reason.is_some() => format!(
                    "{} (closed by the rope rules; evaluated at the lightest frame only)",
                    c.why_lost
                        .as_ref()
                        .map_or_else(|| "least violating".into(), explain::why_lost)
                ),
                (None, _) => "**recommended**".to_string(),
                (Some(w), true) => explain::why_lost(w),
                (Some(w), false) => format!(
                    "{} (global sample and scans only, not refined)",
                    explain::why_lost(w)
                ),
            }
        );
    }
    let screened: Vec<_> = sol
        .candidates
        .iter()
        .filter(|c| c.screened_reason.is_some())
        .collect();
    if !screened.is_empty() {
        let heading = if screened.len() == sol.candidates.len() {
            "Closed by the rope rules (the rule per combination; each evaluated once, not searched):"
        } else {
            "Dropped before simulating (rope rules alone rule them out):"
        };
        let _ = writeln!(o, "\n{heading}\n");
        for c in screened {
            let _ = writeln!(
                o,
                "- {} x {}: {}",
                count_text(c),
                md_text(&c.rope),
                c.screened_reason
                    .as_ref()
                    .map_or_else(String::new, explain::screen_reason)
            );
        }
    }
    let _ = writeln!(o, "\n![Design-space map](design-space.svg)\n");

    o
}

/// Ride quality per case, its processing chain in words, and the vibration plots.
fn ride_md(problem: &Problem, sol: &Solution) -> String {
    let rec = sol.recommended_evaluation();
    let mut o = String::new();
    // Ride quality.
    let _ = writeln!(o, "## Ride quality per case\n");
    // The registry's metrics with a ride-table column, in its order; a joined column shares the
    // previous cell (`max / A95`).
    let cols = crate::assess::metric::columns(|c| c.ride);
    let mut header = String::from("| case |");
    for (_, col) in cols.iter().filter(|(_, c)| !c.joined) {
        let _ = write!(header, " {} |", col.header);
    }
    let _ = writeln!(
        o,
        "{header}\n|{}",
        "---|".repeat(header.matches('|').count() - 1)
    );
    for c in &rec.cases {
        let _ = write!(o, "| {} |", c.label);
        for (i, (m, col)) in cols.iter().enumerate() {
            let next_joined = cols.get(i + 1).is_some_and(|(_, n)| n.joined);
            let sep = if next_joined { " /" } else { " |" };
            let _ = write!(o, " {}{sep}", m.cell(col, rec, c));
        }
        o.push('\n');
    }
    let _ = writeln!(
        o,
        "\nVibration: ISO 2631-1 Wk-weighted car acceleration a_car (what an analyser on the car floor \
         measures, including the profile's jerk transients), peak-to-peak of adjacent half-cycle peaks over \
         the constant-acceleration regions (zero-jerk phases including cruise, from jerk corner to jerk \
         corner); A95 = 95th percentile (nearest rank). Residual: the same chain on a_vib = a_car - a_cmd, \
         the rope-car vibration alone (diagnosis, not checked). Arrival: the largest |d_dyn| and the largest p-p of Wk(a_car) in the 2 s after \
         arrival (the car at the landing with its doors opening; reported, not checked). Acceleration: 10 Hz low-pass of the car acceleration. See the README for the whole \
         processing chain and which details are hoistopt's own choices.\n"
    );
    let _ = writeln!(
        o,
        "The plots below show Wk(a_car), the signal the vibration checks evaluate, per case; the shaded \
         time regions are those the checks read (constant acceleration, cruise, constant deceleration), \
         and the dashed band is ±{} = ± half the peak-to-peak limit: a signal inside the band has every \
         peak-to-peak value within the limit (one outside it can still pass, a peak-to-peak value being \
         the difference of two adjacent peaks).\n",
        fmt::qty(Kind::Accel, 0.5 * problem.limits.vibration_pp)
    );
    for c in &rec.cases {
        let _ = writeln!(
            o,
            "![Weighted car acceleration Wk(a_car), {}](vibration-{}.svg)\n",
            c.label, c.label
        );
    }

    o
}

/// Rope safety (EN 81-20 5.5.2.2, EN 81-50 5.12) of the recommended design.
fn safety_md(sol: &Solution) -> String {
    let rec = sol.recommended_evaluation();
    let mut o = String::new();
    // Safety.
    let s = &rec.safety;
    let _ = writeln!(o, "## Rope safety (EN 81-20 5.5.2.2, EN 81-50 5.12)\n");
    let _ = writeln!(o, "| figure | value |\n|---|---|");
    let _ = writeln!(
        o,
        "| actual rope safety factor S = MBL / T_static (`safety_factor`) | {:.3} |",
        s.factor
    );
    let _ = writeln!(o, "| required | {:.3} |", s.required);
    let _ = writeln!(
        o,
        "| S_min (EN 81-20: 16 for 2 ropes, 12 for 3 or more) | {:.0} |",
        s.s_min
    );
    let _ = writeln!(o, "| S_f (EN 81-50 5.12) | {:.3} |", s.s_f);
    let _ = writeln!(o, "| N_equiv | {:.2} |", s.n_equiv);
    let _ = writeln!(o, "| D_t / d (at least 40) | {:.1} |", s.d_ratio);
    let _ = writeln!(
        o,
        "| dynamic margin MBL / max simulated tension | {} |",
        s.dynamic_factor.map_or("-".into(), |x| format!("{x:.3}"))
    );
    let _ = writeln!(
        o,
        "| smallest simulated rope tension | {} |",
        s.min_tension_n
            .map_or("-".into(), |x| fmt::qty(Kind::Force, x))
    );
    let _ = writeln!(
        o,
        "| largest admissible frame mass | {} |",
        fmt::qty(Kind::Mass, s.max_frame_mass_kg)
    );
    let _ = writeln!(
        o,
        "| verdict | {} |\n",
        if s.pass {
            "pass".to_string()
        } else {
            format!("**FAIL**: {}", s.failures.join("; "))
        }
    );
    let _ = writeln!(
        o,
        "T_static is the static force in one rope with the car at the bottom landing carrying rated load: \
         g ((cabin + frame + rated load) / n + rho_c l_pit) + F / (2 n) + rho g (l_top + H), \
         the car branch carrying half the tension device's pull F.\n"
    );

    o
}

/// The motion and dynamics plots of the recommended design (governing case `gov`).
fn dynamics_md(
    problem: &Problem,
    sol: &Solution,
    gov: usize,
    campbell: Option<&crate::sim::Campbell>,
    ride: &crate::report::ride::Ride,
) -> String {
    let rec = sol.recommended_evaluation();
    let mut o = String::new();
    // Plots.
    let _ = writeln!(o, "## Motion and dynamics of the recommended design\n");
    let _ = writeln!(o, "![Motion profile](profile.svg)\n");
    let _ = writeln!(
        o,
        "Governing case {} (largest p-p vibration):\n\n![Dynamic displacement and sheave tension](displacement-tension.svg)\n",
        rec.cases[gov].label
    );
    if let Some(c) = campbell {
        o.push_str(&campbell_md(
            problem,
            &rec.cases[gov].label,
            &sol.recommended_responses[gov],
            c,
        ));
    }
    o.push_str(&crate::report::ride::md(ride, campbell));
    let _ = writeln!(o, "![Optimiser convergence](convergence.svg)\n");

    o
}

/// The settings that reproduce the report (and the wall time when asked).
fn settings_md(
    problem: &Problem,
    file: &str,
    sol: &Solution,
    comfort: &ComfortSettings,
    timing: Option<Timing>,
) -> String {
    let mut o = String::new();
    // Reproduce.
    let _ = writeln!(o, "## Settings (to reproduce)\n");
    let m = &problem.model;
    let _ = writeln!(o, "- command: `hoistopt solve {file}`");
    let _ = writeln!(
        o,
        "- model: {} Galerkin modes, time step {} s, settling tail {} s, generalised-α ρ∞ {}",
        m.modes,
        m.time_step,
        m.tail,
        crate::sim::DEFAULT_RHO_INF
    );
    let ss = &sol.search_settings;
    let _ = writeln!(
        o,
        "- optimiser: {:?}, seed {}, {} sample points, {} Nelder-Mead starts x {} iterations, {} SQP iterations, at most {} evaluations per combination; {} evaluations in all",
        ss.method, ss.seed, ss.particles, ss.starts, ss.iterations, ss.local_iterations, ss.max_evaluations, sol.info.evaluations
    );
    let _ = writeln!(
        o,
        "- ride quality: analysis rate {} Hz, acceleration low-pass {} Hz (order {}), jerk low-pass {} Hz, percentile {} (nearest rank)",
        comfort.sample_rate_hz, comfort.accel_lowpass_hz, comfort.accel_lowpass_order, comfort.jerk_lowpass_hz, comfort.percentile
    );
    if let Some(t) = timing {
        let _ = writeln!(
            o,
            "- wall time: {:.2} s (screening {:.3} s, global {:.2} s, local {:.2} s, corners {:.2} s, pareto {:.2} s, final {:.2} s)",
            t.total_s, t.screening_s, t.global_s, t.local_s, t.corners_s, t.pareto_s, t.final_s
        );
        let _ = writeln!(
            o,
            "- simulation cost per scenario: {}",
            scenario_cost_text(problem, &t.scenarios)
        );
    }
    let _ = writeln!(o);

    o
}

/// The model assumptions in words, with the drive simulated (`drive`).
fn assumptions_md(problem: &Problem, drive: &crate::sim::DriveModel) -> String {
    let mut o = String::new();
    // Assumptions.
    let _ = writeln!(o, "## Model assumptions\n");
    let roping = problem.installation().roping;
    let spans = if problem.counterweight.is_some() {
        format!("{roping} roping, traction drive; the car-side and the counterweight-side rope spans are modelled, per rope (every mass, force and damper divided by the rope count); the counterweight has no damper and no guide friction.")
    } else {
        format!("{roping} roping, traction drive; only the car-side rope span is modelled, per rope (every car-side mass, force and damper divided by the rope count).")
    };
    let traction = format!("Traction checked by EN 81-50 5.11 for {roping} roping with the machine above; the travelling cable enters the traction check but not the simulation.");
    let sheave = drive.assumption();
    for a in [
        spans.as_str(),
        sheave,
        "Rigid car (cabin + frame + load) at the lower end of the span; the hanging compensation rope moves with the car and adds to its mass; the tension device pulls with a constant force, half of it on each branch of the compensation loop.",
        "Linear-elastic rope with Kelvin-Voigt internal damping; optional viscous car damper relative to the commanded motion.",
        "Axially moving string, Galerkin discretisation (φ₁ = ξ, φₖ₊₁ = sin(kπξ)), generalised-α time integration.",
        traction.as_str(),
        "Rope figures of the built-in catalogue are typical values: check them against the supplier's datasheet before signing off.",
    ] {
        let _ = writeln!(o, "- {a}");
    }
    o
}

/// The rope count of a candidate, with its balance ratio when `solve` chose one (`8 (q 0.450)`).
fn count_text(c: &crate::optimize::solve::Candidate) -> String {
    match c.balance {
        Some(q) => format!("{} (q {q:.3})", c.rope_count),
        None => c.rope_count.to_string(),
    }
}

/// `[traction min (condition), safety max]` of a frame window.
fn window_text(w: &crate::optimize::solve::FrameWindow) -> String {
    let lo = match (&w.traction_min_kg, &w.traction_min_condition) {
        (Some(m), Some(c)) => format!("{} ({c})", fmt::num(Kind::Mass, *m)),
        (Some(m), None) => fmt::num(Kind::Mass, *m),
        (None, _) => "-".to_string(),
    };
    let hi = match (&w.traction_max_kg, &w.traction_max_condition) {
        (Some(t), Some(c)) if *t < w.safety_max_kg => format!("{} ({c})", fmt::num(Kind::Mass, *t)),
        _ => format!("{} (safety)", fmt::num(Kind::Mass, w.safety_max_kg)),
    };
    format!("[{lo}, {hi}]")
}

/// The traction table (EN 81-50 5.11) of one design.
pub(crate) fn traction_md(problem: &Problem, t: &crate::assess::TractionReport) -> String {
    use crate::traction::Rule;
    let mut o = String::new();
    let _ = writeln!(o, "## Traction (EN 81-50 5.11)\n");
    let _ = writeln!(
        o,
        "{} roping, machine above. Each condition at its worst of {} car positions over the travel (stalled: car at the top, counterweight on its buffers). Margin = e^(fα) − ratio for ≤, ratio − e^(fα) for ≥: the margin of the ratio, as in the checks table; ratio / e^(fα) is the ratio as a fraction of its limit (≤ passes at or below 1, ≥ at or above 1).\n",
        problem.installation().roping,
        crate::assess::TRACTION_POSITIONS
    );
    let _ = writeln!(o, "| condition | position | load | a [m/s²] | μ | f | α [°] | e^(fα) | T_car [kN] | T_cwt [kN] | ratio | rule | margin | ratio / e^(fα) | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for c in &t.conditions {
        let position = match c.position {
            crate::traction::Landing::Bottom => "bottom",
            crate::traction::Landing::Top => "top",
        };
        let rule = match c.sense {
            Rule::AtMost => "≤",
            Rule::AtLeast => "≥",
        };
        let verdict = if !c.applicable {
            "not applicable (safety device)"
        } else if c.pass {
            "pass"
        } else {
            "**FAIL**"
        };
        // The margin of the ratio (limit − value for ≤, value − limit for ≥), the checks table's.
        let ratio_margin = match c.sense {
            Rule::AtMost => c.e_f_alpha - c.ratio,
            Rule::AtLeast => c.ratio - c.e_f_alpha,
        };
        let _ = writeln!(
            o,
            "| {} | {position} (worst at {:.1} m) | {:.2} Q | {} | {:.4} | {:.4} | {:.1} | {:.3} | {} | {} | {:.3} | {rule} | {} | {:.3} | {verdict} |",
            crate::assess::ConstraintId::traction(c.name).map_or_else(
                || format!("`traction:{}`", c.name),
                crate::assess::ConstraintId::label_key
            ),
            c.worst_position_m,
            c.load_fraction,
            c.deceleration_mps2,
            c.mu,
            c.f,
            c.wrap_angle_deg,
            c.e_f_alpha,
            fmt::num(Kind::Force, c.t_car_n),
            fmt::num(Kind::Force, c.t_cwt_n),
            c.ratio,
            fmt::signed(Kind::Ratio, ratio_margin),
            c.ratio / c.e_f_alpha
        );
    }
    let _ = writeln!(
        o,
        "\nSmallest frame mass passing every traction condition: {}.\n",
        t.min_frame_mass_kg
            .map_or("none".to_string(), |m| fmt::qty(Kind::Mass, m))
    );
    if let Some(d) = &t.dynamic {
        let _ = writeln!(
            o,
            "Dynamic traction margin (beyond EN 81): every simulated ratio of the two sheave tensions against e^(fα) at the friction μ = 0.1/(1 + v/10) of the rope speed of that instant (EN 81-50 5.11.2.3.2: 0.1 at rest, the emergency-braking value at rated speed, where e^(fα) = {:.4} as in the static braking conditions). Worst instant: case {}, t = {:.2} s, car at {:.1} m, rope speed {:.2} m/s, {}: ratio {:.4} against e^(fα) = {:.4} (μ {:.4}), e^(fα) / ratio − 1 = {:+.4}, {}. Largest ratio of any instant {:.4}.\n",
            d.e_f_alpha_rated,
            d.case,
            d.time_s,
            d.car_position_m,
            d.speed_mps,
            d.phase,
            d.ratio,
            d.e_f_alpha,
            d.mu,
            d.margin,
            if d.pass { "pass" } else { "**FAIL**" },
            d.max_ratio
        );
    }
    for w in crate::assess::braking_warnings(problem) {
        let _ = writeln!(o, "Warning: {w}\n");
    }
    o
}

/// The groove in words, with every angle the file gives.
pub(crate) fn groove_text(g: &crate::problem::Groove) -> String {
    use crate::problem::Groove;
    let seat = |s: Option<f64>| s.map(|x| format!(", seat {x}°")).unwrap_or_default();
    match *g {
        Groove::U { seat_angle_deg } => {
            format!("U groove without undercut{}", seat(seat_angle_deg))
        }
        Groove::UUndercut {
            angle_deg,
            seat_angle_deg,
        } => format!("U groove, undercut {angle_deg}°{}", seat(seat_angle_deg)),
        Groove::V {
            angle_deg,
            hardened,
            undercut_angle_deg,
        } => format!(
            "V groove, {angle_deg}°, {}{}",
            if hardened { "hardened" } else { "not hardened" },
            undercut_angle_deg
                .map(|b| format!(", undercut {b}°"))
                .unwrap_or_default()
        ),
    }
}

/// The problem's inputs, so the report can be checked without the problem file.
/// The input rows of the uncertain inputs and of the machine.
fn uncertainty_machine_rows(p: &Problem) -> String {
    let mut o = String::new();
    if let Some(u) = &p.uncertainty {
        let parts: Vec<String> = u
            .lists
            .iter()
            .map(|l| {
                let vals: Vec<String> = l.values.iter().map(|x| format!("{x}")).collect();
                format!(
                    "{} [{}]{}",
                    l.input.name(),
                    vals.join(", "),
                    l.input.table_unit
                )
            })
            .collect();
        let _ = writeln!(
            o,
            "| uncertainty | {}: {} scenarios (every combination) |",
            parts.join("; "),
            p.scenarios().len()
        );
    }
    match &p.machine {
        None => {
            let _ = writeln!(o, "| machine | none: rigid sheave |");
        }
        Some(m) => {
            let ripple: Vec<String> = m
                .ripple
                .iter()
                .map(|r| {
                    format!(
                        "order {} amplitude {} phase {}°",
                        r.order,
                        r.amplitude,
                        r.phase.to_degrees()
                    )
                })
                .collect();
            let _ = writeln!(
                o,
                "| machine | inertia {} kg·m², speed loop {} Hz with damping {}, eccentricity {} at {}°, rated torque {} N·m, ripple: {} |",
                m.inertia,
                m.speed_loop,
                m.speed_loop_damping,
                fmt::qty(Kind::Length, m.eccentricity),
                m.eccentricity_phase.to_degrees(),
                m.rated_torque,
                if ripple.is_empty() { "none".to_string() } else { ripple.join("; ") }
            );
        }
    }
    o
}

fn inputs_md(p: &Problem) -> String {
    let mut o = String::new();
    let h = &p.hoistway;
    let dr = &p.drive;
    let d = &p.design;
    let l = &p.limits;
    let groove = groove_text(&dr.groove);
    let safety = match l.safety_factor {
        crate::problem::SafetyRule::En81 => {
            "EN 81-20 / EN 81-50 (max of S_min and S_f)".to_string()
        }
        crate::problem::SafetyRule::Minimum { value } => format!("minimum S = {value}"),
    };
    let cases: Vec<String> = p.cases.iter().map(|c| c.label()).collect();
    let _ = writeln!(o, "## Inputs\n");
    let _ = writeln!(o, "| input | value |\n|---|---|");
    let _ = writeln!(
        o,
        "| hoistway | travel {} m, top span {} m, compensation loop at the bottom {} m; {} roping |",
        h.travel,
        h.top_span,
        h.pit_loop,
        p.installation().roping
    );
    let _ = writeln!(
        o,
        "| car | cabin {} kg, rated load {} kg; travelling cable {} kg/m |",
        p.car.cabin_mass, p.car.rated_load, p.car.travelling_cable
    );
    let _ = writeln!(
        o,
        "| drive | rated speed {} m/s, acceleration {} m/s²; sheave D_t {} m, {groove}; {} simple and {} reverse bends over D_p {} m |",
        dr.speed, dr.acceleration, dr.sheave_diameter, dr.simple_bends, dr.reverse_bends, dr.pulley_diameter
    );
    let _ = writeln!(
        o,
        "| traction | wrap angle {}; emergency braking {} m/s²; stalled counterweight: {} |",
        dr.wrap_angle_deg
            .map_or("not given".to_string(), |a| format!("{a}°")),
        dr.braking_deceleration,
        match dr.stall_protection {
            crate::problem::StallProtection::RopeSlip => "ropes slip (checked)",
            crate::problem::StallProtection::SafetyDevice =>
                "electric safety device (stalled check not applicable)",
        }
    );
    let _ = writeln!(
        o,
        "| compensation | mass ratio {}, tension device {} N |",
        p.compensation.mass_ratio, p.compensation.tension
    );
    if let Some(cw) = &p.counterweight {
        let mass = match cw.mass {
            crate::problem::CounterweightMass::Balance { q } => {
                format!("cabin + frame + {q} × rated load")
            }
            crate::problem::CounterweightMass::Fixed { mass_kg } => format!("{mass_kg} kg"),
        };
        let _ = writeln!(o, "| counterweight | {mass}; top span {} m |", cw.top_span);
    }
    let _ = writeln!(
        o,
        "| damping | rope loss time {} s, car damper {} N·s/m |",
        p.damping.rope_loss_time, p.damping.car
    );
    o.push_str(&uncertainty_machine_rows(p));
    let _ = writeln!(
        o,
        "| design space | ropes {}; {} to {} ropes; frame {} to {} kg; jerk {} to {} m/s³ ({}){} |",
        d.ropes.join(", "),
        d.rope_count[0],
        d.rope_count[1],
        d.frame_mass[0],
        d.frame_mass[1],
        d.jerk[0],
        d.jerk[1],
        match d.jerk_mode {
            crate::problem::JerkMode::Uniform => "one jerk for all four corners",
            crate::problem::JerkMode::Corners => "four independent corner jerks",
        },
        match d.balance {
            Some([lo, hi]) => format!(
                "; counterweight balance q {lo} to {hi} ({} values, replacing counterweight.balance)",
                crate::optimize::solve::balance_values(p).len()
            ),
            None => String::new(),
        }
    );
    let _ = writeln!(o, "| load cases | {} |", cases.join(", "));
    let _ = writeln!(
        o,
        "| limits | vibration p-p max {} m/s², A95 {} m/s²; acceleration {} m/s²; flight time {}; rope safety {safety}; dynamic traction {} |\n",
        l.vibration_pp,
        l.vibration_a95,
        l.acceleration,
        l.flight_time.map_or("not limited".to_string(), |t| format!("{t} s")),
        if l.dynamic_traction {
            "required (largest simulated ratio ≤ braking e^(fα))"
        } else {
            "reported only"
        }
    );
    o
}

/// The Campbell section of the report: what the diagram shows, the crossings and the picture.
fn campbell_md(problem: &Problem, label: &str, r: &Response, c: &crate::sim::Campbell) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "## Natural frequencies along the travel (Campbell diagram)\n"
    );
    // How the drive enters the frozen system, a clause after "no damping".
    let note = r
        .drive
        .frozen_note()
        .map_or(String::new(), |n| format!("; {n}"));
    let runout = c.excitations.iter().any(|e| e.source == "eccentricity");
    let ripple = c.excitations.iter().any(|e| e.source == "ripple");
    let _ = writeln!(
        o,
        "The lowest three natural frequencies of the recommended design (case {label}; {}) with the spans \
         frozen at each car position (no transport speed, no damping{}), against the excitations at the rated \
         {:.2} m/s: the sheave turns at {} = {:.3} Hz ({}){}. Where a frequency crosses a line, the drive \
         excites that mode resonantly while the car passes that position at rated speed: the ride gets rough \
         there unless the mode is damped or the car passes quickly. Mode numbers are by frequency, so where two \
         modes meet or veer apart a number passes from one physical mode (car or counterweight bouncing, the \
         sheave) to another.\n",
        crate::report::campbell_model_name(r),
        note,
        problem.drive.speed,
        problem.installation().sheave_rotation_formula(),
        c.rotation_hz,
        if runout {
            "the runout excites there"
        } else {
            "a runout would excite there; the model has none"
        },
        if ripple {
            " and each torque-ripple order k at k times that"
        } else {
            ""
        },
    );
    o.push_str(&crate::report::campbell_crossings_md(c));
    let _ = writeln!(o, "\n![Campbell diagram](campbell.svg)\n");
    o
}

/// `label: N simulations, X ms each (Y s in all)` per scenario, `; `-separated (the `--timing` line).
pub fn scenario_cost_text(problem: &Problem, costs: &[crate::assess::ScenarioCost]) -> String {
    problem
        .scenarios()
        .iter()
        .zip(costs)
        .map(|(s, c)| {
            let each = if c.simulations > 0 {
                c.wall_s / c.simulations as f64 * 1e3
            } else {
                0.0
            };
            format!(
                "{}: {} simulations, {:.1} ms each ({:.2} s in all)",
                s.label, c.simulations, each, c.wall_s
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn user_text_enters_markdown_escaped_and_html_shows_it_as_typed() {
        let typed = "<script>alert(1)</script> & a|b";
        let md = format!(
            "# Design report: {}\n\n| rope | {} |\n|---|---|\n",
            md_text(typed),
            md_text(typed)
        );
        // No raw HTML tag in the Markdown, one cell per row.
        assert!(!md.contains("<script>"), "{md}");
        assert!(
            md.contains("&lt;script&gt;alert(1)&lt;/script&gt; &amp; a\\|b"),
            "{md}"
        );
        // The HTML escapes the text once: what was typed is what a browser shows.
        let html = markdown_to_html("t", &md, &[]);
        let shown = "&lt;script&gt;alert(1)&lt;/script&gt; &amp; a|b";
        assert_eq!(html.matches(shown).count(), 2, "{html}");
        assert!(!html.contains("&amp;lt;"), "{html}");
    }
}
