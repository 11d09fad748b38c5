//! The registry of per-case metrics (`assess::metric::CASE_METRICS`) drives the table writers and
//! the ride-quality constraints: every metric with a column in a table is in that table's output,
//! the JSON names are the case record's field names, and each ride-quality constraint is the worst
//! case of its one metric against its limit.

use hoistopt::assess::metric::{by_id, columns, Value, CASE_METRICS};
use hoistopt::assess::sweep::SweepPoint;
use hoistopt::assess::{evaluate, Evaluation};
use hoistopt::comfort::ComfortSettings;
use hoistopt::problem::Problem;
use hoistopt::report::sweep::{sweep_csv, PointRecord};
use std::path::Path;

/// The seed problem's baseline over its first two cases with a short tail (a cheap evaluation;
/// the figures are not compared, only where they appear).
fn seed_evaluation() -> (Problem, Evaluation, Vec<hoistopt::sim::Response>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    let mut p = Problem::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    p.cases.truncate(2);
    p.model.tail = 0.2;
    let d = p.baseline.clone().unwrap();
    let (ev, r) = evaluate(&p, &d, &p.model, &ComfortSettings::default()).unwrap();
    (p, ev, r)
}

#[test]
fn every_metric_is_in_the_tables_that_show_it() {
    let (_, ev, responses) = seed_evaluation();
    // simulate's case table: one header line naming every case-table metric in order, one line per
    // case with one field per column.
    let table = hoistopt::report::case_table(&ev);
    let header: Vec<&str> = table.lines().next().unwrap().split_whitespace().collect();
    let want: Vec<&str> = std::iter::once("case")
        .chain(columns(|c| c.case_table).iter().map(|(_, c)| c.header))
        .collect();
    assert_eq!(header, want);
    for (line, c) in table.lines().skip(1).zip(&ev.cases) {
        let fields: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(fields.len(), want.len(), "{line}");
        assert_eq!(fields[0], c.label);
    }
    // sweep.csv: the key column, `case`, then every csv metric's id; each row as many fields.
    let axis = hoistopt::sweep::parse_axis("baseline.frame_mass=1000").unwrap();
    let point = SweepPoint {
        values: vec![1000.0],
        labels: vec!["1000".into()],
        evaluation: ev.clone(),
        responses,
    };
    let csv = sweep_csv(&[axis], &[PointRecord::new(0, &point)]);
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut want = vec!["baseline.frame_mass", "case"];
    want.extend(columns(|c| c.csv).iter().map(|(m, _)| m.id));
    assert_eq!(head, want);
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), ev.cases.len());
    for r in rows {
        assert_eq!(r.split(',').count(), want.len(), "{r}");
    }
    // results.json and simulation.json serialise the case record: a case figure or flag written to
    // sweep.csv is named there as in the record (a field of the case or of its `comfort`).
    let json = serde_json::to_value(&ev.cases[0]).unwrap();
    for (m, _) in columns(|c| c.csv) {
        if matches!(m.value, Value::Design(_)) {
            continue;
        }
        assert!(
            json.get(m.id).is_some() || json["comfort"].get(m.id).is_some(),
            "{} is not a field of the case record",
            m.id
        );
    }
    // The cells are the accessor's values: the per-rope mass of the first case, to the csv's
    // decimals, is the record's to within half a unit of the last decimal.
    let m = by_id("per_rope_mass_kg").unwrap();
    let cell: f64 = m
        .cell(&m.columns.csv.unwrap(), &ev, &ev.cases[0])
        .parse()
        .unwrap();
    assert!((cell - ev.cases[0].per_rope_mass_kg).abs() <= 0.5e-6);
}

#[test]
fn each_ride_constraint_is_its_metric_at_the_worst_case() {
    let (p, ev, _) = seed_evaluation();
    let mut fed = 0;
    for m in CASE_METRICS {
        let Some(l) = m.limit else { continue };
        fed += 1;
        let c = ev
            .constraints
            .iter()
            .filter(|c| c.name == l.constraint)
            .collect::<Vec<_>>();
        assert_eq!(c.len(), 1, "{}", l.constraint);
        // The worst case (sense max: the largest value over the cases), read independently.
        let worst = ev
            .cases
            .iter()
            .map(|k| m.case_value(k).unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(c[0].value, worst, "{}", l.constraint);
        assert_eq!(c[0].limit, (l.of)(&p.limits), "{}", l.key);
        assert_eq!(c[0].unit, m.unit);
    }
    assert_eq!(fed, 3, "vibration_pp, vibration_a95, acceleration");
}
