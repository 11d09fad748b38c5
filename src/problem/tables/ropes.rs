//! `[[rope]]`: the file's rope catalogue entries. A built-in id (`hoistopt ropes`) overrides only the
//! fields given; a new id needs all four figures: nominal diameter \[m\], linear density \[kg/m\],
//! minimum breaking load \[N\] and axial stiffness `EA` \[N\], each positive.

use crate::problem::errors::Errs;
use crate::problem::plausible::range::{Range, KG_PER_KM, KN, MM, MN};
use crate::rope::{builtin, Catalogue, Rope};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

/// One `[\[rope\]]` entry. For a built-in id the missing fields keep the built-in values.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRope {
    /// Catalogue id (see `hoistopt ropes`); a built-in id overrides only the fields given.
    #[schemars(extend("x-unit" = "-", "minLength" = 1))]
    pub id: String,
    /// Nominal diameter d; defaults to the built-in value \[m\].
    #[schemars(extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub diameter: Option<f64>,
    /// Linear density rho; defaults to the built-in value [kg/m].
    #[schemars(extend("x-unit" = "kg/m", "exclusiveMinimum" = 0.0))]
    pub linear_density: Option<f64>,
    /// Minimum breaking load MBL; defaults to the built-in value \[N\].
    #[schemars(extend("x-unit" = "N", "exclusiveMinimum" = 0.0))]
    pub breaking_load: Option<f64>,
    /// Axial stiffness EA; defaults to the built-in value \[N\].
    #[schemars(extend("x-unit" = "N", "exclusiveMinimum" = 0.0))]
    pub axial_stiffness: Option<f64>,
}

/// Rope ids that references may use: the catalogue, and the file's entries that failed validation
/// (already reported once; a reference to them is not a second, misleading "unknown id").
pub(in crate::problem) struct KnownRopes<'a> {
    pub(in crate::problem) catalogue: &'a Catalogue,
    pub(in crate::problem) broken: &'a HashSet<String>,
}

pub(in crate::problem) fn validate_ropes(
    e: &mut Errs,
    entries: &[RawRope],
) -> (Catalogue, HashSet<String>) {
    let mut cat = builtin();
    let mut broken = HashSet::new();
    let builtin_ids: HashSet<String> = cat.keys().cloned().collect();
    let mut seen: HashSet<&str> = HashSet::new();
    for r in entries {
        let base = format!("rope.{}", r.id);
        if r.id.trim().is_empty() {
            e.push("rope.id", "\"\": a rope id must not be empty");
            continue;
        }
        if !seen.insert(r.id.as_str()) {
            e.push(
                format!("{base}.id"),
                format!("\"{}\": defined twice in this file", r.id),
            );
            continue;
        }
        let prior = cat.get(&r.id).cloned();
        let is_builtin = builtin_ids.contains(&r.id);
        let field = |e: &mut Errs, name: &str, v: Option<f64>, old: Option<f64>, unit: &str| {
            let key = format!("{base}.{name}");
            match v.or(old) {
                None => {
                    e.push(
                        key,
                        format!("missing [{unit}]: required for a rope that is not in the built-in catalogue"),
                    );
                    None
                }
                Some(x) => e.positive(&key, x, unit).then_some(x),
            }
        };
        let d = field(
            e,
            "diameter",
            r.diameter,
            prior.as_ref().map(|p| p.diameter),
            "m",
        );
        let rho = field(
            e,
            "linear_density",
            r.linear_density,
            prior.as_ref().map(|p| p.linear_density),
            "kg/m",
        );
        let mbl = field(
            e,
            "breaking_load",
            r.breaking_load,
            prior.as_ref().map(|p| p.breaking_load),
            "N",
        );
        let ea = field(
            e,
            "axial_stiffness",
            r.axial_stiffness,
            prior.as_ref().map(|p| p.axial_stiffness),
            "N",
        );
        let Some((d, rho, mbl, ea)) = d
            .zip(rho)
            .zip(mbl)
            .zip(ea)
            .map(|(((d, r), m), a)| (d, r, m, a))
        else {
            broken.insert(r.id.clone());
            continue;
        };
        let source = if is_builtin {
            "built-in figures overridden by the problem file".to_string()
        } else {
            "problem file".to_string()
        };
        cat.insert(
            r.id.clone(),
            Rope {
                id: r.id.clone(),
                diameter: d,
                linear_density: rho,
                breaking_load: mbl,
                axial_stiffness: ea,
                source,
            },
        );
    }
    (cat, broken)
}

pub(in crate::problem) fn rope_known(
    e: &mut Errs,
    key: &str,
    id: &str,
    known: &KnownRopes,
) -> bool {
    if known.catalogue.contains_key(id) {
        return true;
    }
    if known.broken.contains(id) {
        return false;
    }
    e.push(
        key,
        format!("\"{id}\": unknown rope id (see `hoistopt ropes`, or add a [[rope]] entry)"),
    );
    false
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "rope.*.diameter",
        unit: "m",
        possible: [0.001, 0.2],
        typical: [0.004, 0.04],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.linear_density",
        unit: "kg/m",
        possible: [0.005, 100.0],
        typical: [0.03, 8.0],
        slips: &[KG_PER_KM],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.breaking_load",
        unit: "N",
        possible: [500.0, 1.0e8],
        typical: [5.0e3, 5.0e6],
        slips: &[KN],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.axial_stiffness",
        unit: "N",
        possible: [1.0e3, 1.0e10],
        typical: [1.0e5, 1.0e9],
        slips: &[MN, KN],
        zero_is_none: false,
    },
];

/// The entries' numbers for the plausibility screen, with their key paths `rope.<id>.<field>`.
pub fn file_values(ropes: &[RawRope], put: &mut dyn FnMut(&str, Option<f64>)) {
    for r in ropes {
        let k = |f: &str| format!("rope.{}.{f}", r.id);
        put(&k("diameter"), r.diameter);
        put(&k("linear_density"), r.linear_density);
        put(&k("breaking_load"), r.breaking_load);
        put(&k("axial_stiffness"), r.axial_stiffness);
    }
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &[];
