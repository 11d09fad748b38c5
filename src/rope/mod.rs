//! Hoist ropes: the built-in catalogue and (in [`standards`]) the EN 81 safety-factor rules.
//!
//! The built-in figures are *typical* values for lift ropes, derived from the usual design factors of
//! EN 12385-5 style tables (see [`builtin`]); they are good enough for a first design but the engineer must
//! take the real figures (minimum breaking load, mass per metre, modulus) from the supplier's datasheet
//! and enter them as `[\[rope\]]` entries.

pub mod standards;

use serde::Serialize;
use std::collections::BTreeMap;

/// One rope type.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rope {
    /// Catalogue id, e.g. `8x19S-FC-13`.
    pub id: String,
    /// Nominal diameter `d` \[m\].
    pub diameter: f64,
    /// Linear density `rho` [kg/m].
    pub linear_density: f64,
    /// Minimum breaking load `MBL` \[N\].
    pub breaking_load: f64,
    /// Axial stiffness `EA` \[N\].
    pub axial_stiffness: f64,
    /// Where the figures come from.
    pub source: String,
}

/// A rope catalogue keyed by id (sorted, so listings are deterministic).
pub type Catalogue = BTreeMap<String, Rope>;

/// Construction family of the built-in ropes, with the design factors used to derive their figures.
struct Family {
    /// Id prefix.
    prefix: &'static str,
    /// Mass factor: `rho = w * d²` with `d` in mm [kg/m/mm²].
    w: f64,
    /// Breaking-force factor: `MBL = k * d² * R0` with `d` in mm, R0 in N/mm² [-].
    k: f64,
    /// Rope grade `R0` [N/mm²].
    r0: f64,
    /// Metallic area factor: `A = c * d²` [mm²/mm²].
    c: f64,
    /// Effective rope modulus on the metallic area [N/mm²].
    e: f64,
    /// Nominal diameters offered \[mm\].
    sizes: &'static [f64],
    /// Source note.
    note: &'static str,
}

const FAMILIES: [Family; 2] = [
    Family {
        prefix: "8x19S-FC",
        w: 0.00350,
        k: 0.284,
        r0: 1570.0,
        c: 0.38,
        e: 80.0e3,
        sizes: &[8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0],
        note: "typical 8x19 Seale fibre core, grade 1570: ρ = 0.00350 d² kg/m, \
               MBL = 0.284 d² R0, EA = 80 GPa × 0.38 d² (d in mm); check the supplier datasheet",
    },
    Family {
        prefix: "8x19S-IWRC",
        w: 0.00400,
        k: 0.330,
        r0: 1770.0,
        c: 0.45,
        e: 100.0e3,
        sizes: &[10.0, 12.0, 13.0, 14.0, 16.0],
        note: "typical 8x19 Seale steel core (IWRC), grade 1770: ρ = 0.00400 d² kg/m, \
               MBL = 0.330 d² R0, EA = 100 GPa × 0.45 d² (d in mm); check the supplier datasheet",
    },
];

/// The built-in catalogue: 8x19 Seale fibre-core ropes of grade 1570 from 8 to 16 mm and a few stiffer
/// steel-core (IWRC) ropes of grade 1770.
///
/// Figures follow from the family factors in the source note of each rope: linear density from a mass
/// factor, minimum breaking load from `K d² R0`, axial stiffness from an effective modulus on the
/// metallic area. They reproduce the usual tabulated values within a few percent (for the 13 mm fibre-core
/// rope: 0.59 kg/m, 75.4 kN, 5.1 MN) but are not any manufacturer's data.
pub fn builtin() -> Catalogue {
    let mut cat = Catalogue::new();
    for fam in &FAMILIES {
        for &d_mm in fam.sizes {
            let id = format!("{}-{}", fam.prefix, d_mm as u32);
            let d2 = d_mm * d_mm;
            cat.insert(
                id.clone(),
                Rope {
                    id,
                    diameter: d_mm / 1000.0,
                    linear_density: fam.w * d2,
                    breaking_load: fam.k * d2 * fam.r0,
                    axial_stiffness: fam.e * fam.c * d2,
                    source: fam.note.to_string(),
                },
            );
        }
    }
    cat
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_13mm_fibre_core_matches_typical_table_values() {
        // Typical EN 12385-5 table values for 8x19S-FC 1570, 13 mm: about 0.59 kg/m and 75 kN MBL;
        // the axial stiffness of about 5 MN is the figure used in the problem-file example.
        let cat = builtin();
        let r = &cat["8x19S-FC-13"];
        assert!((r.linear_density - 0.5915).abs() < 1e-9);
        assert!((r.breaking_load - 75_354.0).abs() / 75_354.0 < 1e-3);
        assert!((r.axial_stiffness - 5.1376e6).abs() / 5.1376e6 < 1e-3);
        assert!((r.diameter - 0.013).abs() < 1e-15);
    }

    #[test]
    fn figures_grow_with_diameter() {
        // Every figure scales with d^2 within a family, so it must be strictly increasing in d.
        let cat = builtin();
        let fc: Vec<&Rope> = cat
            .values()
            .filter(|r| r.id.starts_with("8x19S-FC-"))
            .collect();
        let mut sorted = fc.clone();
        sorted.sort_by(|a, b| a.diameter.partial_cmp(&b.diameter).unwrap());
        for w in sorted.windows(2) {
            assert!(w[1].linear_density > w[0].linear_density);
            assert!(w[1].breaking_load > w[0].breaking_load);
            assert!(w[1].axial_stiffness > w[0].axial_stiffness);
        }
        assert_eq!(fc.len(), 9);
    }
}
