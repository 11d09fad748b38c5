//! The problem file from a user's point of view: every shipped problem parses, and each kind of mistake
//! gets one clear message naming the key, the value with its unit and the rule.

use crate::hardening::Edit;
use hoistopt::problem::{Problem, ProblemError};

/// A minimal valid problem; tests edit one line at a time.
const VALID: &str = r#"
[hoistway]
travel = 108.0
top_span = 5.0

[car]
cabin_mass = 800.0
rated_load = 1000.0

[drive]
speed = 6.0
acceleration = 1.0
sheave_diameter = 0.64
groove = "u-undercut"
groove_angle = 95.0

[design]
frame_mass = [400.0, 1600.0]
rope_count = [3, 10]
ropes = ["8x19S-FC-12", "8x19S-FC-13"]
jerk = [0.3, 1.5]

[baseline]
frame_mass = 540.0
rope_count = 6
rope = "8x19S-FC-13"
jerk = 0.5
"#;

fn errors_of(text: &str) -> Vec<(String, String)> {
    match Problem::from_toml_str(text) {
        Ok(_) => panic!("expected the file to be refused:\n{text}"),
        Err(ProblemError::Invalid(v)) => v.into_iter().map(|e| (e.key, e.message)).collect(),
        Err(ProblemError::Syntax(m)) => vec![("toml".into(), m)],
    }
}

/// Replace the first line starting with `from` by `to` (the whole line).
fn edit(from: &str, to: &str) -> String {
    let mut done = false;
    let out: Vec<String> = VALID
        .lines()
        .map(|l| {
            if !done && l.starts_with(from) {
                done = true;
                to.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no line starts with {from}");
    out.join("\n")
}

/// Assert exactly one error, on `key`, whose message contains every fragment.
fn assert_one(text: &str, key: &str, fragments: &[&str]) {
    let errs = errors_of(text);
    assert_eq!(errs.len(), 1, "expected one error, got {errs:?}");
    assert_eq!(errs[0].0, key, "{errs:?}");
    for f in fragments {
        assert!(errs[0].1.contains(f), "message {:?} lacks {f:?}", errs[0].1);
    }
}

#[test]
fn the_minimal_file_is_valid_and_defaults_apply() {
    let p = Problem::from_toml_str(VALID).unwrap();
    // Defaults documented in docs/reference.md.
    assert_eq!(p.hoistway.pit_loop, 0.0);
    assert_eq!(p.model.modes, 8);
    assert_eq!(p.model.time_step, 0.002);
    assert_eq!(p.limits.vibration_pp, 0.30);
    assert_eq!(p.limits.vibration_a95, 0.20);
    assert_eq!(p.limits.acceleration, 1.5);
    assert_eq!(p.drive.pulley_diameter, p.drive.sheave_diameter);
    // Default cases: directions x load fractions = {up, down} x {0, 1}.
    assert_eq!(p.cases.len(), 4);
}

#[test]
fn every_shipped_problem_parses() {
    let mut n = 0;
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/problems")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            Problem::from_toml_str(&text)
                .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
            n += 1;
        }
    }
    assert!(
        n >= 4,
        "the README's table lists at least four shipped problems, found {n}"
    );
}

#[test]
fn non_positive_travel() {
    assert_one(
        &edit("travel", "travel = -5.0"),
        "hoistway.travel",
        &["-5 m", "positive"],
    );
}

#[test]
fn zero_mass() {
    assert_one(
        &edit("cabin_mass", "cabin_mass = 0.0"),
        "car.cabin_mass",
        &["0 kg", "positive"],
    );
}

#[test]
fn reversed_jerk_bounds() {
    assert_one(
        &edit("jerk = [", "jerk = [1.5, 0.3]"),
        "design.jerk",
        &["[1.5, 0.3] m/s^3", "lower bound above upper bound"],
    );
}

#[test]
fn single_rope() {
    assert_one(
        &edit("rope_count = 6", "rope_count = 1"),
        "baseline.rope_count",
        &["1", "at least 2 ropes"],
    );
}

#[test]
fn unknown_rope_id() {
    assert_one(
        &edit("rope = \"8x19S-FC-13\"", "rope = \"8x19-FC-13\""),
        "baseline.rope",
        &["\"8x19-FC-13\"", "unknown rope id"],
    );
}

#[test]
fn unknown_direction_and_load_fraction_out_of_range() {
    let text = format!(
        "{VALID}\n[cases]\nload_fractions = [0.0, 1.5]\ndirections = [\"up\", \"sideways\"]\n"
    );
    let errs = errors_of(&text);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert_eq!(errs[0].0, "cases.load_fractions[1]");
    assert!(errs[0].1.contains("1.5") && errs[0].1.contains("[0, 1.25]"));
    assert_eq!(errs[1].0, "cases.directions[1]");
    assert!(errs[1].1.contains("\"sideways\""));
}

#[test]
fn empty_case_list() {
    let text = format!("{VALID}\n[cases]\ndirections = []\n");
    assert_one(&text, "cases.directions", &["at least one direction"]);
}

#[test]
fn nan_and_infinity() {
    assert_one(
        &edit("speed", "speed = nan"),
        "drive.speed",
        &["NaN", "finite"],
    );
    assert_one(
        &edit("acceleration", "acceleration = inf"),
        "drive.acceleration",
        &["inf", "finite"],
    );
}

#[test]
fn acceleration_at_or_above_gravity() {
    assert_one(
        &edit("acceleration", "acceleration = 10.0"),
        "drive.acceleration",
        &["10 m/s^2", "below g"],
    );
}

#[test]
fn groove_angle_outside_the_en81_table() {
    assert_one(
        &edit("groove_angle", "groove_angle = 110.0"),
        "drive.groove_angle",
        &["110 deg", "EN 81-50", "75 to 105"],
    );
}

#[test]
fn unknown_key_is_refused_with_line_and_column() {
    let text = edit("travel", "travle = 108.0");
    let errs = errors_of(&text);
    assert_eq!(errs.len(), 1);
    assert_eq!(errs[0].0, "toml");
    // Line 3 of VALID (it starts with an empty line and "[hoistway]").
    assert!(errs[0].1.contains("line 3"), "{}", errs[0].1);
    assert!(errs[0].1.contains("travle"), "{}", errs[0].1);
}

#[test]
fn toml_syntax_error_shows_line_and_column() {
    let text = edit("speed", "speed = 6.0.0");
    let errs = errors_of(&text);
    assert_eq!(errs[0].0, "toml");
    assert!(errs[0].1.contains("line 11, column"), "{}", errs[0].1);
}

#[test]
fn new_rope_missing_fields_and_negative_stiffness() {
    let text = format!(
        "{VALID}\n[[rope]]\nid = \"custom\"\ndiameter = 0.012\nlinear_density = 0.5\naxial_stiffness = -1.0\n"
    );
    let errs = errors_of(&text);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert_eq!(errs[0].0, "rope.custom.breaking_load");
    assert!(errs[0].1.contains("missing") && errs[0].1.contains("[N]"));
    assert_eq!(errs[1].0, "rope.custom.axial_stiffness");
    assert!(errs[1].1.contains("-1 N") && errs[1].1.contains("positive"));
}

#[test]
fn many_errors_are_reported_together() {
    let text = edit("travel", "travel = 0.0")
        .edit("speed = 6.0", "speed = -1.0")
        .edit("jerk = 0.5", "jerk = [0.5, 0.5]");
    let keys: Vec<String> = errors_of(&text).into_iter().map(|e| e.0).collect();
    assert_eq!(keys, ["hoistway.travel", "drive.speed", "baseline.jerk"]);
}

#[test]
fn missing_required_table() {
    let text = VALID.edit("[car]\ncabin_mass = 800.0\nrated_load = 1000.0\n", "");
    let keys: Vec<String> = errors_of(&text).into_iter().map(|e| e.0).collect();
    assert_eq!(keys, ["car.cabin_mass", "car.rated_load"]);
}

#[test]
fn built_in_rope_can_be_overridden_by_id() {
    let text = format!("{VALID}\n[[rope]]\nid = \"8x19S-FC-13\"\nlinear_density = 0.45\n");
    let p = Problem::from_toml_str(&text).unwrap();
    let r = p.rope("8x19S-FC-13").unwrap();
    assert_eq!(r.linear_density, 0.45);
    // The other figures keep their built-in values.
    assert_eq!(r.diameter, 0.013);
}

#[test]
fn a_broken_rope_entry_is_reported_once_not_again_as_unknown_where_it_is_used() {
    let text = format!(
        "{VALID}\n[[rope]]\nid = \"mine\"\ndiameter = 0.012\nlinear_density = 0.0\nbreaking_load = 7e4\naxial_stiffness = 5e6\n"
    )
    .edit("rope = \"8x19S-FC-13\"", "rope = \"mine\"");
    let errs = errors_of(&text);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert_eq!(errs[0].0, "rope.mine.linear_density");
}

/// `VALID` with a `[counterweight]` table of the given body appended (and the wrap and seat angles the
/// traction check then needs).
fn with_counterweight(body: &str) -> String {
    let text = VALID.edit(
        "groove_angle = 95.0",
        "groove_angle = 95.0\nwrap_angle = 180.0\nseat_angle = 30.0",
    );
    format!("{text}\n[counterweight]\n{body}\n")
}

#[test]
fn counterweight_balance_gives_cabin_frame_and_q_load() {
    // M_cwt = cabin + frame + q Q = 800 + 540 + 0.45 * 1000 = 1790 kg (the definition, exact).
    let p = Problem::from_toml_str(&with_counterweight("balance = 0.45\ntop_span = 4.0")).unwrap();
    let cw = p.counterweight.clone().expect("counterweight parsed");
    assert_eq!(cw.top_span, 4.0);
    assert_eq!(cw.balance(), Some(0.45));
    assert!((cw.mass_kg(&p.car, 540.0) - 1790.0).abs() < 1e-9);
    // A design balance ratio overrides the file's: 800 + 300 + 0.5 * 1000 = 1600 kg.
    assert!((cw.mass_for_balance(&p.car, 300.0, 0.5) - 1600.0).abs() < 1e-9);
    // A fixed mass does not follow the frame.
    let p = Problem::from_toml_str(&with_counterweight("mass = 2300.0\ntop_span = 4.0")).unwrap();
    let cw = p.counterweight.unwrap();
    assert_eq!(cw.mass_kg(&p.car, 300.0), 2300.0);
    assert_eq!(cw.mass_kg(&p.car, 900.0), 2300.0);
    assert_eq!(cw.balance(), None);
    // Without the table there is no counterweight.
    assert!(Problem::from_toml_str(VALID)
        .unwrap()
        .counterweight
        .is_none());
}

#[test]
fn counterweight_mistakes() {
    assert_one(
        &with_counterweight("balance = 0.45\nmass = 2300.0\ntop_span = 4.0"),
        "counterweight.mass",
        &["2300 kg", "not both"],
    );
    assert_one(
        &with_counterweight("top_span = 4.0"),
        "counterweight.balance",
        &["missing", "counterweight.mass"],
    );
    assert_one(
        &with_counterweight("balance = 1.2\ntop_span = 4.0"),
        "counterweight.balance",
        &["1.2", "[0, 1]"],
    );
    assert_one(
        &with_counterweight("mass = -10.0\ntop_span = 4.0"),
        "counterweight.mass",
        &["-10 kg", "positive"],
    );
    assert_one(
        &with_counterweight("balance = 0.45"),
        "counterweight.top_span",
        &["missing", "[m]"],
    );
    assert_one(
        &with_counterweight("balance = 0.45\ntop_span = 0.0"),
        "counterweight.top_span",
        &["0 m", "positive"],
    );
}

/// `VALID` with a counterweight and the traction keys a U-undercut groove needs, plus `extra` lines in
/// `[drive]`.
fn with_traction(drive_extra: &str) -> String {
    let text = VALID.edit(
        "groove_angle = 95.0",
        &format!("groove_angle = 95.0\nwrap_angle = 180.0\nseat_angle = 30.0\n{drive_extra}"),
    );
    format!("{text}\n[counterweight]\nbalance = 0.45\ntop_span = 4.0\n")
}

#[test]
fn traction_keys_are_read_with_their_defaults() {
    let p = Problem::from_toml_str(&with_traction("")).unwrap();
    assert_eq!(p.drive.wrap_angle_deg, Some(180.0));
    // EN 81-50 5.11.2.2.2 minimum retardation is the default.
    assert_eq!(p.drive.braking_deceleration, 0.5);
    assert_eq!(
        p.drive.stall_protection,
        hoistopt::problem::StallProtection::RopeSlip
    );
    assert_eq!(p.car.travelling_cable, 0.0);
    assert_eq!(
        p.drive.groove,
        hoistopt::problem::Groove::UUndercut {
            angle_deg: 95.0,
            seat_angle_deg: Some(30.0)
        }
    );
}

#[test]
fn traction_key_mistakes() {
    // A counterweight needs the wrap angle (no default: it moves the verdict both ways).
    let no_wrap = with_traction("").edit("wrap_angle = 180.0\n", "");
    assert_one(&no_wrap, "drive.wrap_angle", &["missing", "[deg]"]);
    let no_seat = with_traction("").edit("seat_angle = 30.0\n", "");
    assert_one(&no_seat, "drive.seat_angle", &["missing", "[deg]"]);
    assert_one(
        &with_traction("").edit("seat_angle = 30.0", "seat_angle = 20.0"),
        "drive.seat_angle",
        &["20 deg", "at least 25"],
    );
    assert_one(
        &with_traction("").edit("wrap_angle = 180.0", "wrap_angle = 400.0"),
        "drive.wrap_angle",
        &["400 deg", "(0, 360]"],
    );
    assert_one(
        &with_traction("hardened = true"),
        "drive.hardened",
        &["V grooves only"],
    );
    assert_one(
        &with_traction("braking_deceleration = 0.3"),
        "drive.braking_deceleration",
        &["0.3 m/s^2", "at least 0.5"],
    );
    assert_one(
        &with_traction("stall_protection = \"brake\""),
        "drive.stall_protection",
        &["\"brake\"", "rope-slip"],
    );
    assert_one(
        &with_traction("").edit("[car]\n", "[car]\ntravelling_cable = -1.0\n"),
        "car.travelling_cable",
        &["-1 kg/m", "negative"],
    );
    // An unhardened V groove must be undercut (EN 81-50 5.11.2.3.1.2).
    let v = with_traction("")
        .edit("groove = \"u-undercut\"", "groove = \"v\"")
        .edit("groove_angle = 95.0", "groove_angle = 40.0")
        .edit("seat_angle = 30.0\n", "");
    assert_one(&v, "drive.undercut_angle", &["missing", "undercut"]);
    assert!(
        Problem::from_toml_str(&v.edit("wrap_angle", "undercut_angle = 90.0\nwrap_angle")).is_ok()
    );
    assert!(Problem::from_toml_str(&v.edit("wrap_angle", "hardened = true\nwrap_angle")).is_ok());
    // Without a counterweight the traction keys are not required.
    assert!(Problem::from_toml_str(VALID).is_ok());
}

/// The one syntax message of a text the parser refuses.
fn syntax_error(text: &str) -> String {
    match Problem::from_toml_str(text) {
        Err(ProblemError::Syntax(m)) => m,
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn misplaced_keys_get_their_home_and_pairs_say_so() {
    let m = syntax_error(&edit(
        "cabin_mass",
        "cabin_mass = 800.0\nframe_mass = 500.0",
    ));
    assert!(
        m.contains("frame_mass is a key of [baseline] and [design], not of [car]"),
        "{m}"
    );
    let m = syntax_error(&edit("travel", "travel = 108.0\nroping = \"1:1\""));
    assert!(m.contains("only 1:1 roping is modelled"), "{m}");
    // A number where a range is wanted: the message says which, without contradicting itself.
    let m = syntax_error(&edit("jerk = [", "jerk = 1.0"));
    assert!(
        m.contains("design.jerk: invalid type: number `1.0`, expected a list [...] (design.jerk is a pair [lower, upper] in m/s^3, without the unit)"),
        "{m}"
    );
    assert!(!m.contains("is a number"), "{m}");
}

/// Every leaf key of a schema entry, with the schema entry, as paths into a file (`rope[0].id`).
fn leaf_keys(s: &serde_json::Value, path: String, out: &mut Vec<(String, serde_json::Value)>) {
    if let Some(props) = s.get("properties").and_then(|p| p.as_object()) {
        for (k, v) in props {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            leaf_keys(v, p, out);
        }
    } else if s
        .get("items")
        .is_some_and(|i| i.get("properties").is_some())
    {
        leaf_keys(&s["items"], format!("{path}[0]"), out);
    } else {
        out.push((path, s.clone()));
    }
}

#[test]
fn every_type_error_names_the_key_and_its_unit() {
    // The seed problem has every table, one [[rope]] and one [[machine.ripple]]; each key in turn
    // gets a value of a type it never takes (a boolean, or a number for a boolean key).
    let seed = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/problems/seed-108m.toml"
    ))
    .unwrap();
    let base: toml::Table = toml::from_str(&seed).unwrap();
    let mut keys = Vec::new();
    leaf_keys(
        &hoistopt::problem::schema::json_schema(),
        String::new(),
        &mut keys,
    );
    assert!(keys.len() > 60, "{} keys", keys.len());
    for (path, s) in &keys {
        let mut doc = base.clone();
        let wrong = if s.get("type").and_then(|t| t.as_str()) == Some("boolean") {
            toml::Value::Integer(5)
        } else {
            toml::Value::Boolean(true)
        };
        // Walk `a.b[0].c` and set the last key.
        let segs: Vec<&str> = path.split('.').collect();
        let mut t = &mut doc;
        for seg in &segs[..segs.len() - 1] {
            t = match seg.strip_suffix("[0]") {
                Some(name) => t
                    .get_mut(name)
                    .and_then(|a| a.as_array_mut())
                    .and_then(|a| a.first_mut())
                    .and_then(|x| x.as_table_mut())
                    .unwrap_or_else(|| panic!("{path}: no {name} entry in the seed")),
                None => t
                    .entry(seg.to_string())
                    .or_insert_with(|| toml::Value::Table(Default::default()))
                    .as_table_mut()
                    .unwrap(),
            };
        }
        t.insert(segs[segs.len() - 1].to_string(), wrong);
        let m = syntax_error(&toml::to_string(&doc).unwrap());
        assert!(m.contains(&format!("{path}: ")), "{path}: {m}");
        for rust in ["f64", "i64", "u32", "usize", "sequence", "untagged"] {
            assert!(!m.contains(rust), "{path}: {m}");
        }
        let unit = s.get("x-unit").and_then(|u| u.as_str()).unwrap_or("-");
        let text_like = matches!(
            s.get("type").and_then(|t| t.as_str()),
            Some("string" | "boolean")
        );
        let text_list = s["type"] == "array" && s["items"]["type"] == "string";
        let numeric = !(text_like || text_list);
        if unit != "-" && numeric {
            assert!(
                m.contains(&format!(" in {unit}, without the unit")),
                "{path}: {m}"
            );
        }
    }
}

#[test]
fn nul_and_lone_carriage_return_are_named() {
    let m = syntax_error(&VALID.replacen('\n', "\r", 3));
    assert!(
        m.contains("line 1, column 1: a carriage return (CR) without a line feed"),
        "{m}"
    );
    // CRLF line ends are fine.
    assert!(Problem::from_toml_str(&VALID.replace('\n', "\r\n")).is_ok());
    let m = syntax_error(&VALID.edit("[car]", "[car]\0"));
    assert!(m.contains("a NUL byte (0x00)"), "{m}");
    assert!(m.starts_with("line 6, column 6:"), "{m}");
}

#[test]
fn a_huge_list_is_summarised_with_its_count() {
    // 100 000 load fractions of 50 (%): five are listed, the rest counted; and a long pair shows
    // its first values and its length.
    let list = vec!["50"; 100_000].join(", ");
    let text = format!("{VALID}\n[cases]\nload_fractions = [{list}]\n")
        .edit("jerk = [0.3, 1.5]", &format!("jerk = [{list}]"));
    let errs = errors_of(&text);
    assert!(errs.len() <= 10, "{} messages", errs.len());
    let listed = errs
        .iter()
        .filter(|e| e.0.starts_with("cases.load_fractions["))
        .count();
    assert_eq!(listed, 5, "{errs:?}");
    assert!(
        errs.iter().any(|e| e.0 == "cases.load_fractions"
            && e.1.contains("99995 more entries like these (100000 in all")),
        "{errs:?}"
    );
    let jerk = errs.iter().find(|e| e.0 == "design.jerk").unwrap();
    assert!(
        jerk.1.starts_with(
            "[50, 50, 50, 50, 50, 50, 50, 50, ... (100000 values)] m/s^3: must be a pair"
        ),
        "{jerk:?}"
    );
    let total: usize = errs.iter().map(|e| e.1.len()).sum();
    assert!(total < 2000, "{total} bytes of messages");
}

#[test]
fn many_rope_entries_are_checked_each_once() {
    // 20 000 entries, every 1000th a repeat of the entry before it: each repeat is refused once
    // (a set of the ids seen, so the check is linear in the entries), the listing is condensed.
    let mut text = VALID.to_string();
    for i in 0..20_000 {
        let id = if i % 1000 == 999 { i - 1 } else { i };
        text += &format!(
            "\n[[rope]]\nid = \"r{id}\"\ndiameter = 0.013\nlinear_density = 0.58\nbreaking_load = 75.4e3\naxial_stiffness = 6.0e6\n"
        );
    }
    let errs = errors_of(&text);
    assert_eq!(errs.len(), 20, "{errs:?}");
    assert_eq!(errs[0].0, "rope.r998.id");
    assert!(errs[0].1.contains("defined twice"), "{errs:?}");
    assert_eq!(errs[19].0, "rope.r19998.id");
}
