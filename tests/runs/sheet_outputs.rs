//! The calculation sheet in `check`'s outputs: `check --json` carries the baseline's `installation`
//! (static figures; no simulated peaks, `check` simulates nothing) and the text output prints the same
//! figures rounded as on the report.

use crate::hardening::{run, text};
use std::path::Path;

fn seed() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml")
}

#[test]
fn check_json_carries_the_baselines_sheet() {
    let o = run(&["check".as_ref(), "--json".as_ref(), seed().as_os_str()]);
    assert!(o.status.success(), "{}", text(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &doc["summary"]["installation"];
    // Hand values of the seed baseline (tests/reference/sheet.rs): counterweight 1790 kg, groove
    // pressure 6.416 N/mm² against (12.5 + 24)/7 = 5.214 N/mm², sheave 60 · 6 / (π · 0.64) = 179.05 r/min.
    assert_eq!(s["counterweight_mass_kg"], 1790.0);
    let near = |k: &str, want: f64| {
        let v = s[k].as_f64().unwrap_or_else(|| panic!("{k}: {s}"));
        assert!((v - want).abs() < 1e-3 * want, "{k} = {v}, want {want}");
    };
    near("groove_pressure_mpa", 6.41636);
    near("groove_pressure_limit_mpa", 36.5 / 7.0);
    near("sheave_speed_rpm", 179.0493);
    assert_eq!(s["groove_pressure_pass"], false);
    assert!(s["peak_torque_nm"].is_null() && s["shaft_load_n"]["simulated_max"].is_null());
}

#[test]
fn check_text_prints_the_sheet_rounded() {
    let o = run(&["check".as_ref(), seed().as_os_str()]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    // 1790 kg to 1 kg, 28 881 N to 3 figures in kN, 1737 N·m to 3 figures in kN·m, 6.416 and
    // 5.214 N/mm² to 3 figures.
    for want in [
        "counterweight 1790 kg",
        "rated load 28.9 kN / 23.5 kN",
        "179 r/min",
        "1.74 kN·m",
        "groove pressure 6.42 N/mm²",
        "against 5.21 N/mm²",
        "EXCEEDED (reported only)",
    ] {
        assert!(t.contains(want), "{want:?} missing in:\n{t}");
    }
}
