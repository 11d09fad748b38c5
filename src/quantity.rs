//! Figures as a calculation sheet states them (re-exported as `report::fmt`): each quantity to the precision its kind carries
//! (masses to 1 kg, forces in kN and torques in kN·m to 3 significant figures, safety factors and
//! ratios to 3 decimals, accelerations and jerks to 3 significant figures, times to 0.1 s, small
//! lengths in mm) with its unit in Unicode (m/s², kg·m², N/mm²). Every renderer (report.md,
//! report.html, the console summary, the warning sentences) formats through this module; the
//! machine-readable outputs (results.json, CSV headers) keep full precision and ASCII keys.

/// Kind of a quantity, which fixes its display unit and precision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Mass \[kg\], to 1 kg.
    Mass,
    /// Force \[N\], shown in kN to 3 significant figures.
    Force,
    /// Torque \[N·m\], shown in kN·m to 3 significant figures.
    Torque,
    /// Power \[W\], shown in kW to 3 significant figures.
    Power,
    /// Dimensionless factor or ratio \[-\], to 3 decimals.
    Ratio,
    /// Whole count \[-\] (rope count), as an integer.
    Count,
    /// Acceleration \[m/s²\], 3 significant figures.
    Accel,
    /// Jerk \[m/s³\], 3 significant figures.
    Jerk,
    /// Speed \[m/s\], 3 significant figures.
    Speed,
    /// Time \[s\]: to 0.1 s from 10 s up, 3 significant figures below.
    Time,
    /// Length \[m\]: to 0.01 m from 1 m up, in mm to 3 significant figures below.
    Length,
    /// Pressure \[N/mm²\], 3 significant figures.
    Pressure,
    /// Any other unit: 4 significant figures with the unit as given (Unicode-converted).
    Other,
}

impl Kind {
    /// The kind of a quantity given in the ASCII SI unit the model carries (`"m/s^2"`, `"N"`,
    /// `"N m"`, `"-"`).
    pub fn of_unit(unit: &str) -> Kind {
        match unit {
            "kg" => Kind::Mass,
            "N" => Kind::Force,
            "N m" | "N·m" | "Nm" => Kind::Torque,
            "W" => Kind::Power,
            "-" | "" => Kind::Ratio,
            "m/s^2" | "m/s²" => Kind::Accel,
            "m/s^3" | "m/s³" => Kind::Jerk,
            "m/s" => Kind::Speed,
            "s" => Kind::Time,
            "m" => Kind::Length,
            "N/mm^2" | "N/mm²" | "MPa" => Kind::Pressure,
            _ => Kind::Other,
        }
    }
}

/// An ASCII unit as printed (`m/s^2` → `m/s²`, `m/s^3` → `m/s³`, `kg m^2` → `kg·m²`, `N m` → `N·m`,
/// `N/mm^2` → `N/mm²`, `deg` → `°`); a unit without a Unicode form unchanged.
pub fn unit(ascii: &str) -> String {
    match ascii {
        "deg" => "°".to_string(),
        "N m" => "N·m".to_string(),
        "kN m" => "kN·m".to_string(),
        "kg m^2" => "kg·m²".to_string(),
        "N s/m" => "N·s/m".to_string(),
        _ => ascii.replace("^2", "²").replace("^3", "³"),
    }
}

/// `x` to `n` significant figures in fixed notation (`sig(3976.11, 3)` = `"3980"`,
/// `sig(0.000052, 3)` = `"0.0000520"`); zero as `"0"`, a non-finite value as `"-"`.
pub fn sig(x: f64, n: usize) -> String {
    if !x.is_finite() {
        return "-".to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let n = n.max(1) as i32;
    // Round first, then count the digits of the rounded value (9.996 to 3 figures is 10.0).
    let mag = x.abs().log10().floor() as i32;
    let decimals = (n - 1 - mag).max(0);
    let rounded: f64 = format!("{x:.*}", decimals as usize).parse().unwrap_or(x);
    let mag_r = if rounded == 0.0 {
        mag
    } else {
        rounded.abs().log10().floor() as i32
    };
    let decimals = (n - 1 - mag_r).max(0) as usize;
    if mag_r >= n - 1 {
        // Integer part carries all the figures: round to the figures' place.
        let scale = 10f64.powi(mag_r - (n - 1));
        let v = (x / scale).round() * scale;
        return neg_zero(format!("{v:.0}"));
    }
    neg_zero(format!("{x:.decimals$}"))
}

/// `-0`, `-0.00` as `0`, `0.00`.
fn neg_zero(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// The number of `x` (SI value) in the display unit of `kind`, without the unit.
pub fn num(kind: Kind, x: f64) -> String {
    if !x.is_finite() {
        return "-".to_string();
    }
    match kind {
        Kind::Mass => neg_zero(format!("{x:.0}")),
        Kind::Force | Kind::Torque | Kind::Power => sig(x * 1e-3, 3),
        Kind::Ratio => neg_zero(format!("{x:.3}")),
        Kind::Count => neg_zero(format!("{x:.0}")),
        Kind::Accel | Kind::Jerk | Kind::Speed | Kind::Pressure => sig(x, 3),
        Kind::Time => {
            if x.abs() >= 10.0 {
                neg_zero(format!("{x:.1}"))
            } else {
                sig(x, 3)
            }
        }
        Kind::Length => {
            if x.abs() >= 1.0 {
                neg_zero(format!("{x:.2}"))
            } else {
                sig(x * 1e3, 3)
            }
        }
        Kind::Other => sig(x, 4),
    }
}

/// The display unit of `kind` for the value `x` (lengths switch to mm below 1 m); `ascii` is the
/// unit given for [`Kind::Other`].
fn display_unit(kind: Kind, x: f64, ascii: &str) -> String {
    match kind {
        Kind::Mass => "kg".into(),
        Kind::Force => "kN".into(),
        Kind::Torque => "kN·m".into(),
        Kind::Power => "kW".into(),
        Kind::Ratio | Kind::Count => String::new(),
        Kind::Accel => "m/s²".into(),
        Kind::Jerk => "m/s³".into(),
        Kind::Speed => "m/s".into(),
        Kind::Time => "s".into(),
        Kind::Length => {
            if x.is_finite() && x.abs() >= 1.0 {
                "m".into()
            } else {
                "mm".into()
            }
        }
        Kind::Pressure => "N/mm²".into(),
        Kind::Other => unit(ascii),
    }
}

/// `x` (SI value) with its display unit (`qty(Kind::Force, 3976.1)` = `"3.98 kN"`); a
/// dimensionless kind without a unit.
pub fn qty(kind: Kind, x: f64) -> String {
    with_unit(num(kind, x), &display_unit(kind, x, ""))
}

/// `x` (SI value in the ASCII unit `ascii`, as the model carries it) formatted by the kind of that
/// unit, with its display unit.
pub fn of_unit(x: f64, ascii: &str) -> String {
    let kind = Kind::of_unit(ascii);
    with_unit(num(kind, x), &display_unit(kind, x, ascii))
}

/// A value and a limit in the same display unit (a length below 1 m and its limit both in mm when
/// either is), as `(value, limit)` with the unit on each.
pub fn pair(kind: Kind, value: f64, limit: f64, ascii: &str) -> (String, String) {
    let scale = if value.abs().max(limit.abs()) >= 1.0 {
        1.0
    } else {
        0.5
    };
    let u = display_unit(kind, scale, ascii);
    let n = |x: f64| match kind {
        Kind::Length if scale >= 1.0 => neg_zero(format!("{x:.2}")),
        Kind::Length => sig(x * 1e3, 3),
        _ => num(kind, x),
    };
    (with_unit(n(value), &u), with_unit(n(limit), &u))
}

/// A signed figure (`+0.0562`, `−3.15`): [`num`] with an explicit sign, the minus as U+2212.
pub fn signed(kind: Kind, x: f64) -> String {
    let s = num(kind, x);
    if s == "-" {
        s
    } else if let Some(rest) = s.strip_prefix('-') {
        format!("−{rest}")
    } else if s.chars().all(|c| c == '0' || c == '.') {
        s
    } else {
        format!("+{s}")
    }
}

fn with_unit(n: String, u: &str) -> String {
    if u.is_empty() || n == "-" {
        n
    } else {
        format!("{n} {u}")
    }
}

/// The environment variable of the reproducible-build convention: the date of the report, as whole
/// seconds since 1970-01-01 00:00 UTC (<https://reproducible-builds.org/specs/source-date-epoch/>).
pub const SOURCE_DATE_EPOCH: &str = "SOURCE_DATE_EPOCH";

/// The date printed in the report's title block, `YYYY-MM-DD` (UTC): the day of `SOURCE_DATE_EPOCH`
/// when it is set, else today's. A value that is not a whole number of seconds is an error naming it.
pub fn report_date() -> Result<String, String> {
    let secs = match std::env::var(SOURCE_DATE_EPOCH) {
        Ok(v) => v.trim().parse::<i64>().map_err(|_| {
            format!(
                "{SOURCE_DATE_EPOCH} = {v:?}: must be a whole number of seconds since 1970-01-01 00:00 UTC"
            )
        })?,
        Err(_) => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs() as i64),
    };
    Ok(date_of(secs))
}

/// The UTC calendar date `YYYY-MM-DD` of `secs` seconds since 1970-01-01 00:00 UTC (proleptic
/// Gregorian calendar; H. Hinnant's `civil_from_days`,
/// <https://howardhinnant.github.io/date_algorithms.html#civil_from_days>).
pub fn date_of(secs: i64) -> String {
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_of_known_epochs() {
        // `date -u -d @N +%F`: 0 -> 1970-01-01, 951782400 -> 2000-02-29 (a leap day of a century
        // leap year), 1798070400 -> 2026-12-24, -1 -> 1969-12-31.
        assert_eq!(date_of(0), "1970-01-01");
        assert_eq!(date_of(951_782_400), "2000-02-29");
        assert_eq!(date_of(1_798_070_400), "2026-12-24");
        assert_eq!(date_of(1_798_070_400 + 86_399), "2026-12-24");
        assert_eq!(date_of(-1), "1969-12-31");
    }

    #[test]
    fn significant_figures_round_half_away_and_carry() {
        // Rounding by hand: 3976.11 to 3 figures is 3980; 0.000052 is 5.20e-5; 9.996 carries to 10.0.
        assert_eq!(sig(3976.11, 3), "3980");
        assert_eq!(sig(0.000052, 3), "0.0000520");
        assert_eq!(sig(9.996, 3), "10.0");
        assert_eq!(sig(-0.13560, 3), "-0.136");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(sig(f64::NAN, 3), "-");
        assert_eq!(sig(123456.0, 3), "123000");
    }

    #[test]
    fn quantities_in_the_sheet_units() {
        // The seed report's figures: 1427.4 kg frame, 3976.1 N rope force, 1740 N m torque,
        // 0.13560 m/s^2 vibration, 0.3051811784249017 m/s^3 jerk, 27.2767 s trip, 0.00005 m runout.
        assert_eq!(qty(Kind::Mass, 1427.4), "1427 kg");
        assert_eq!(qty(Kind::Force, 3976.1111), "3.98 kN");
        assert_eq!(qty(Kind::Torque, 1740.0), "1.74 kN·m");
        assert_eq!(qty(Kind::Accel, 0.13560), "0.136 m/s²");
        assert_eq!(qty(Kind::Jerk, 0.3051811784249017), "0.305 m/s³");
        assert_eq!(qty(Kind::Time, 27.2767), "27.3 s");
        assert_eq!(qty(Kind::Time, 0.2391), "0.239 s");
        assert_eq!(qty(Kind::Length, 0.00005), "0.0500 mm");
        assert_eq!(qty(Kind::Length, 108.0), "108.00 m");
        assert_eq!(qty(Kind::Ratio, 12.00404), "12.004");
        assert_eq!(qty(Kind::Count, 6.0), "6");
        assert_eq!(qty(Kind::Pressure, 8.3676), "8.37 N/mm²");
        assert_eq!(qty(Kind::Power, 56_700.0), "56.7 kW");
    }

    #[test]
    fn ascii_units_become_unicode() {
        assert_eq!(unit("m/s^2"), "m/s²");
        assert_eq!(unit("m/s^3"), "m/s³");
        assert_eq!(unit("kg m^2"), "kg·m²");
        assert_eq!(unit("N m"), "N·m");
        assert_eq!(unit("N/mm^2"), "N/mm²");
        assert_eq!(of_unit(0.30, "m/s^2"), "0.300 m/s²");
        assert_eq!(of_unit(21058.0659, "N"), "21.1 kN");
        assert_eq!(of_unit(1.4167, "-"), "1.417");
    }

    #[test]
    fn signs_and_pairs() {
        assert_eq!(signed(Kind::Pressure, -3.1533), "−3.15");
        assert_eq!(signed(Kind::Ratio, 0.0562), "+0.056");
        assert_eq!(signed(Kind::Ratio, 0.0), "0.000");
        // A value and its limit below 1 m share one unit, mm (400 mm against 500 mm).
        let (v, l) = pair(Kind::Length, 0.4, 0.5, "m");
        assert_eq!((v.as_str(), l.as_str()), ("400 mm", "500 mm"));
    }
}
