//! JSON Schema of the problem file, generated from the serde mirror ([`super::raw`]) with `schemars`,
//! for TOML editors (Taplo / Even Better TOML) to complete and check problem files.
//!
//! Draft 7 (the newest draft TOML editors widely support), with every subschema inlined (no `$ref`, so
//! a key's description, unit and default sit beside its type). Each key carries `description` (its doc
//! comment), `x-unit` (its SI unit, `-` when it has none), `default` where the validation fills one in,
//! and the accepted range (`minimum`, `exclusiveMinimum`, ...) the validation enforces. TOML has no null,
//! so the `null` that an `Option` adds to a type is left out. The schema checks form and ranges; rules
//! that relate keys (a groove angle within its groove type's table, rope ids that exist) are left to
//! `hoistopt check`.

use super::raw::RawProblem;
use schemars::generate::SchemaSettings;
use serde_json::Value;

/// The JSON Schema of a problem file.
pub fn json_schema() -> Value {
    let generator = SchemaSettings::draft07()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let mut schema = generator.into_root_schema_for::<RawProblem>().to_value();
    tidy(&mut schema);
    schema
}

/// The schema as `hoistopt schema` prints it and `problem.schema.json` holds it: pretty JSON with a
/// final newline.
pub fn json_schema_text() -> String {
    serde_json::to_string_pretty(&json_schema()).expect("a JSON value serialises") + "\n"
}

/// Drop `null` from types and alternatives (TOML has none) and the doc comments' markdown escapes.
fn tidy(v: &mut Value) {
    match v {
        Value::Object(map) => {
            if let Some(Value::Array(types)) = map.get_mut("type") {
                types.retain(|t| t != "null");
                if types.len() == 1 {
                    let t = types.remove(0);
                    map.insert("type".into(), t);
                }
            }
            let is_null = |s: &Value| s.get("type").and_then(Value::as_str) == Some("null");
            if let Some(Value::Array(alts)) = map.get_mut("anyOf") {
                alts.retain(|s| !is_null(s));
                if alts.len() == 1 {
                    if let Value::Object(only) = alts.remove(0) {
                        map.remove("anyOf");
                        for (k, val) in only {
                            map.entry(k).or_insert(val);
                        }
                    }
                }
            }
            if let Some(Value::String(d)) = map.get_mut("description") {
                // Doc comments wrap lines; a description is one paragraph.
                *d = d.replace("\\[", "[").replace("\\]", "]").replace('\n', " ");
            }
            for (_, child) in map.iter_mut() {
                tidy(child);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(tidy),
        _ => {}
    }
}
