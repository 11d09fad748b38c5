//! Regression: one home per table. Each file of `src/problem/tables/` states the plausibility
//! ranges of its own table's keys only, and the optional numeric keys it declares for `sweep --set`
//! are numbers of the problem file's schema that the table does not require.

use hoistopt::problem::plausible::Range;
use hoistopt::problem::schema::json_schema;
use hoistopt::problem::tables::*;

/// Each table's ranges, by the table's name.
fn ranges_by_table() -> Vec<(&'static str, &'static [Range])> {
    vec![
        ("hoistway", hoistway::RANGES),
        ("car", car::RANGES),
        ("drive", drive::RANGES),
        ("compensation", compensation::RANGES),
        ("counterweight", counterweight::RANGES),
        ("damping", damping::RANGES),
        ("rope", ropes::RANGES),
        ("cases", cases::RANGES),
        ("limits", limits::RANGES),
        ("machine", machine::RANGES),
        ("model", model::RANGES),
        ("comfort", comfort::RANGES),
    ]
}

#[test]
fn each_table_states_the_ranges_of_its_own_keys_only() {
    // `[emergency_stop]` shares machine.rs (the stop needs the machine's inertia).
    for (table, ranges) in ranges_by_table() {
        for r in ranges {
            let head = r.key.split('.').next().unwrap_or_default();
            let own = head == table || (table == "machine" && head == "emergency_stop");
            assert!(own, "{} is in the ranges of [{table}]", r.key);
        }
    }
}

#[test]
fn optional_numeric_keys_are_optional_numbers_of_the_schema() {
    // The keys `sweep --set` may add to a file that omits them: each a number of the problem
    // file's schema that its table does not require (else the file would already hold it).
    let schema = json_schema();
    let all = [
        hoistway::OPTIONAL_NUMERIC,
        car::OPTIONAL_NUMERIC,
        drive::OPTIONAL_NUMERIC,
        compensation::OPTIONAL_NUMERIC,
        counterweight::OPTIONAL_NUMERIC,
        damping::OPTIONAL_NUMERIC,
        limits::OPTIONAL_NUMERIC,
        model::OPTIONAL_NUMERIC,
        solver::OPTIONAL_NUMERIC,
    ]
    .concat();
    // The 22 keys sweep.rs listed before each table declared its own.
    assert_eq!(all.len(), 22);
    for key in &all {
        assert!(is_optional_numeric(key), "{key}");
        let (table, name) = key.split_once('.').unwrap();
        let t = &schema["properties"][table];
        let ty = t["properties"][name]["type"].as_str().unwrap_or_default();
        assert!(ty == "number" || ty == "integer", "{key}: {ty}");
        let required = t["required"].as_array().cloned().unwrap_or_default();
        let is_required = required.iter().any(|r| r == name);
        // counterweight.top_span is required once [counterweight] is given, but the table
        // itself is optional: `sweep --set` may add it with the table.
        assert!(!is_required || *key == "counterweight.top_span", "{key}");
    }
    assert!(!is_optional_numeric("drive.speed"));
    assert!(!is_optional_numeric("hoistway.travel"));
}
