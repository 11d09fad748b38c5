//! The registry of per-case metrics: one [`CaseMetric`] record per figure a case row shows, in
//! [`CASE_METRICS`]. Each record carries the metric's name (the key of `results.json`,
//! `simulation.json` and the `sweep.csv` header), its label in words, unit and sense, the limit key
//! and the [`ConstraintId`] it feeds (if it has a limit), the quantity kind it is formatted as, the
//! accessor that reads it from a [`CaseResult`], and where and how each table writer shows it
//! ([`Columns`]). [`super::evaluate`] builds the ride-quality constraints from the records that
//! carry a limit; simulate's case table, the report's ride-quality table and baseline comparison,
//! `sweep.csv` and `sweep.md` iterate the records that carry their column.
//!
//! A table's column order is its own (the tables predate the registry and keep their layout), so a
//! column carries its position in the table ([`Col::pos`]); a new metric takes the next free
//! position of each table it appears in.

use super::{CaseResult, ConstraintId, Evaluation, Sense};
use crate::problem::Limits;
use crate::quantity::Kind;

/// How a metric's value is read.
#[derive(Clone, Copy)]
pub enum Value {
    /// A figure of the case (in the metric's unit).
    Case(fn(&CaseResult) -> f64),
    /// A yes/no property of the case; each column names its two words ([`Col::words`]).
    Flag(fn(&CaseResult) -> bool),
    /// A figure of the design, the same in every case row of one evaluation (in the metric's unit).
    Design(fn(&Evaluation) -> f64),
}

/// The limit a metric is checked against and the constraint it feeds.
#[derive(Clone, Copy)]
pub struct MetricLimit {
    /// The problem key of the limit (`limits.vibration_pp`).
    pub key: &'static str,
    /// The constraint the metric's worst case over the runs feeds.
    pub constraint: ConstraintId,
    /// The limit's value in the validated problem (in the metric's unit).
    pub of: fn(&Limits) -> f64,
}

/// One column of one table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Col {
    /// Position among the table's columns (the tables are ordered by it) [-].
    pub pos: u8,
    /// Column heading (`sweep.csv`: the metric's id, not this).
    pub header: &'static str,
    /// Width of a fixed-width (console) column \[characters\].
    pub width: usize,
    /// Decimals written [-].
    pub decimals: usize,
    /// Factor from the metric's unit to the column's (1e3 for m → mm) [-].
    pub scale: f64,
    /// The cell joins the previous column's cell (`max / A95`) instead of starting one.
    pub joined: bool,
    /// The words of a flag: (true, false).
    pub words: (&'static str, &'static str),
}

impl Col {
    /// A column at `pos` headed `header`, `decimals` decimals, no scaling.
    pub const fn new(pos: u8, header: &'static str, decimals: usize) -> Col {
        Col {
            pos,
            header,
            width: 0,
            decimals,
            scale: 1.0,
            joined: false,
            words: ("true", "false"),
        }
    }

    /// The same column `width` characters wide.
    pub const fn width(mut self, width: usize) -> Col {
        self.width = width;
        self
    }

    /// The same column in a unit `scale` times the metric's.
    pub const fn scaled(mut self, scale: f64) -> Col {
        self.scale = scale;
        self
    }

    /// The same column sharing the previous column's cell.
    pub const fn joined(mut self) -> Col {
        self.joined = true;
        self
    }

    /// The same column writing a flag as `yes` or `no`.
    pub const fn words(mut self, yes: &'static str, no: &'static str) -> Col {
        self.words = (yes, no);
        self
    }
}

/// Where each table writer shows a metric (`None`: not in that table).
#[derive(Clone, Copy)]
pub struct Columns {
    /// `sweep.csv` (headed by the metric's id).
    pub csv: Option<Col>,
    /// `sweep.md`'s table.
    pub sweep_md: Option<Col>,
    /// `simulate`'s case table (fixed width).
    pub case_table: Option<Col>,
    /// The report's ride-quality table.
    pub ride: Option<Col>,
    /// The report's comparison with the baseline: the worst case of each design, as
    /// `worst <label>`, formatted as the metric's kind.
    pub baseline: Option<Col>,
}

const NONE: Columns = Columns {
    csv: None,
    sweep_md: None,
    case_table: None,
    ride: None,
    baseline: None,
};

/// One per-case metric.
#[derive(Clone, Copy)]
pub struct CaseMetric {
    /// The name in `results.json`/`simulation.json` (a field of the case or design record) and in
    /// the `sweep.csv` header.
    pub id: &'static str,
    /// The metric in words (the report's baseline comparison writes `worst <label>`).
    pub label: &'static str,
    /// Unit of the value (ASCII SI: `m/s^2`, `kg`, `-`).
    pub unit: &'static str,
    /// Which way is worse: a larger value for `Max`, a smaller for `Min`.
    pub sense: Sense,
    /// The quantity kind the renderers format it as.
    pub kind: Kind,
    /// The limit and the constraint it feeds, if it is checked.
    pub limit: Option<MetricLimit>,
    /// How the value is read.
    pub value: Value,
    /// The tables that show it.
    pub columns: Columns,
}

impl CaseMetric {
    /// The value in case `c` of evaluation `ev` (a flag as 1 or 0).
    pub fn number(&self, ev: &Evaluation, c: &CaseResult) -> f64 {
        match self.value {
            Value::Case(f) => f(c),
            Value::Flag(f) => f64::from(u8::from(f(c))),
            Value::Design(f) => f(ev),
        }
    }

    /// The value of a case figure (`None` for a flag or a design figure).
    pub fn case_value(&self, c: &CaseResult) -> Option<f64> {
        match self.value {
            Value::Case(f) => Some(f(c)),
            Value::Flag(_) | Value::Design(_) => None,
        }
    }

    /// The cell of column `col` in case `c` of evaluation `ev`: the value scaled to the column's
    /// unit to its decimals, or a flag's word.
    pub fn cell(&self, col: &Col, ev: &Evaluation, c: &CaseResult) -> String {
        match self.value {
            Value::Flag(f) => {
                if f(c) {
                    col.words.0.to_string()
                } else {
                    col.words.1.to_string()
                }
            }
            _ => format!("{:.*}", col.decimals, self.number(ev, c) * col.scale),
        }
    }
}

/// The metrics of one table (`which` picks its column) with their columns, in the table's order.
pub fn columns(which: fn(&Columns) -> Option<Col>) -> Vec<(&'static CaseMetric, Col)> {
    let mut v: Vec<(&'static CaseMetric, Col)> = CASE_METRICS
        .iter()
        .filter_map(|m| which(&m.columns).map(|c| (m, c)))
        .collect();
    v.sort_by_key(|(_, c)| c.pos);
    v
}

/// The metric named `id`.
pub fn by_id(id: &str) -> Option<&'static CaseMetric> {
    CASE_METRICS.iter().find(|m| m.id == id)
}

const fn metric(
    id: &'static str,
    label: &'static str,
    unit: &'static str,
    kind: Kind,
    value: Value,
    columns: Columns,
) -> CaseMetric {
    CaseMetric {
        id,
        label,
        unit,
        sense: Sense::Max,
        kind,
        limit: None,
        value,
        columns,
    }
}

const fn limited(mut m: CaseMetric, limit: MetricLimit) -> CaseMetric {
    m.limit = Some(limit);
    m
}

/// Every per-case metric. The ones with a limit feed their constraint, in this order.
pub static CASE_METRICS: &[CaseMetric] = &[
    metric(
        "per_rope_mass_kg",
        "suspended car mass per rope",
        "kg",
        Kind::Mass,
        Value::Case(|c| c.per_rope_mass_kg),
        Columns {
            csv: Some(Col::new(0, "", 6)),
            sweep_md: Some(Col::new(0, "m/rope [kg]", 1)),
            case_table: Some(Col::new(0, "m/rope", 1).width(8)),
            ride: Some(Col::new(0, "m/rope [kg]", 0)),
            baseline: None,
        },
    ),
    metric(
        "frame_mass_kg",
        "frame mass",
        "kg",
        Kind::Mass,
        Value::Design(|ev| ev.design.frame_mass),
        Columns {
            csv: Some(Col::new(1, "", 6)),
            ..NONE
        },
    ),
    metric(
        "flight_time_s",
        "flight time",
        "s",
        Kind::Time,
        Value::Case(|c| c.flight_time_s),
        Columns {
            csv: Some(Col::new(2, "", 6)),
            case_table: Some(Col::new(1, "T_s", 3).width(7)),
            ..NONE
        },
    ),
    limited(
        metric(
            "vibration_pp_max_mps2",
            "max p-p vibration",
            "m/s^2",
            Kind::Accel,
            Value::Case(|c| c.comfort.vibration_pp_max_mps2),
            Columns {
                csv: Some(Col::new(3, "", 6)),
                sweep_md: Some(Col::new(1, "p-p max [m/s²]", 4)),
                case_table: Some(Col::new(4, "pp_max", 4).width(8)),
                ride: Some(Col::new(1, "p-p max [m/s²]", 3)),
                baseline: Some(Col::new(0, "", 0)),
            },
        ),
        MetricLimit {
            key: "limits.vibration_pp",
            constraint: ConstraintId::VibrationPp,
            of: |l| l.vibration_pp,
        },
    ),
    limited(
        metric(
            "vibration_pp_a95_mps2",
            "A95 p-p vibration",
            "m/s^2",
            Kind::Accel,
            Value::Case(|c| c.comfort.vibration_pp_a95_mps2),
            Columns {
                csv: Some(Col::new(4, "", 6)),
                sweep_md: Some(Col::new(2, "A95 [m/s²]", 4)),
                case_table: Some(Col::new(5, "pp_A95", 4).width(8)),
                ride: Some(Col::new(2, "p-p A95 [m/s²]", 3)),
                baseline: Some(Col::new(1, "", 0)),
            },
        ),
        MetricLimit {
            key: "limits.vibration_a95",
            constraint: ConstraintId::VibrationA95,
            of: |l| l.vibration_a95,
        },
    ),
    limited(
        metric(
            "acceleration",
            "max car acceleration",
            "m/s^2",
            Kind::Accel,
            Value::Case(|c| c.comfort.accel_max_mps2.max(c.comfort.decel_max_mps2)),
            Columns {
                case_table: Some(Col::new(7, "a_max", 3).width(7)),
                baseline: Some(Col::new(3, "", 0)),
                ..NONE
            },
        ),
        MetricLimit {
            key: "limits.acceleration",
            constraint: ConstraintId::Acceleration,
            of: |l| l.acceleration,
        },
    ),
    metric(
        "vibration_pp_max_trip_mps2",
        "max p-p vibration over the whole trip",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.vibration_pp_max_trip_mps2),
        Columns {
            csv: Some(Col::new(5, "", 6)),
            ride: Some(Col::new(3, "p-p max whole trip [m/s²]", 3)),
            ..NONE
        },
    ),
    metric(
        "vibration_pp_a95_trip_mps2",
        "A95 p-p vibration over the whole trip",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.vibration_pp_a95_trip_mps2),
        Columns {
            csv: Some(Col::new(6, "", 6)),
            ..NONE
        },
    ),
    metric(
        "accel_max_mps2",
        "max acceleration",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.accel_max_mps2),
        Columns {
            csv: Some(Col::new(7, "", 6)),
            ride: Some(Col::new(6, "accel max / A95 [m/s²]", 3)),
            ..NONE
        },
    ),
    metric(
        "accel_a95_mps2",
        "A95 acceleration",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.accel_a95_mps2),
        Columns {
            csv: Some(Col::new(8, "", 6)),
            ride: Some(Col::new(7, "", 3).joined()),
            ..NONE
        },
    ),
    metric(
        "decel_max_mps2",
        "max deceleration",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.decel_max_mps2),
        Columns {
            csv: Some(Col::new(9, "", 6)),
            ride: Some(Col::new(8, "decel max / A95 [m/s²]", 3)),
            ..NONE
        },
    ),
    metric(
        "decel_a95_mps2",
        "A95 deceleration",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.decel_a95_mps2),
        Columns {
            csv: Some(Col::new(10, "", 6)),
            ride: Some(Col::new(9, "", 3).joined()),
            ..NONE
        },
    ),
    metric(
        "jerk_max_mps3",
        "max jerk",
        "m/s^3",
        Kind::Jerk,
        Value::Case(|c| c.comfort.jerk_max_mps3),
        Columns {
            csv: Some(Col::new(11, "", 6)),
            ride: Some(Col::new(10, "jerk max [m/s³]", 3)),
            ..NONE
        },
    ),
    metric(
        "velocity_max_mps",
        "max velocity",
        "m/s",
        Kind::Speed,
        Value::Case(|c| c.comfort.velocity_max_mps),
        Columns {
            csv: Some(Col::new(12, "", 6)),
            ride: Some(Col::new(11, "v max / V95 [m/s]", 3)),
            ..NONE
        },
    ),
    metric(
        "v95_mps",
        "V95 velocity",
        "m/s",
        Kind::Speed,
        Value::Case(|c| c.comfort.v95_mps),
        Columns {
            csv: Some(Col::new(13, "", 6)),
            ride: Some(Col::new(12, "", 3).joined()),
            ..NONE
        },
    ),
    metric(
        "peak_accel_vib_mps2",
        "peak vibration acceleration (unweighted)",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.peak_accel_vib_mps2),
        Columns {
            csv: Some(Col::new(14, "", 6)),
            sweep_md: Some(Col::new(3, "peak a_vib [m/s²]", 4)),
            case_table: Some(Col::new(2, "a_vib_pk", 4).width(9)),
            ride: Some(Col::new(13, "peak a_vib [m/s²]", 3)),
            baseline: Some(Col::new(2, "", 0)),
        },
    ),
    metric(
        "peak_disp_dyn_m",
        "peak dynamic displacement",
        "m",
        Kind::Length,
        Value::Case(|c| c.peak_disp_dyn_m),
        Columns {
            csv: Some(Col::new(15, "", 9)),
            sweep_md: Some(Col::new(4, "peak d_dyn [mm]", 3).scaled(1e3)),
            case_table: Some(Col::new(3, "d_dyn_mm", 3).width(8).scaled(1e3)),
            ride: Some(Col::new(14, "peak d_dyn [mm]", 3).scaled(1e3)),
            baseline: None,
        },
    ),
    metric(
        "max_tension_n",
        "largest rope tension at the sheave",
        "N",
        Kind::Force,
        Value::Case(|c| c.max_tension_n),
        Columns {
            csv: Some(Col::new(16, "", 3)),
            sweep_md: Some(Col::new(5, "T_max [kN]", 3).scaled(1e-3)),
            case_table: Some(Col::new(8, "Tmax_kN", 3).width(8).scaled(1e-3)),
            ..NONE
        },
    ),
    metric(
        "min_tension_n",
        "smallest rope tension at the sheave",
        "N",
        Kind::Force,
        Value::Case(|c| c.min_tension_n),
        Columns {
            csv: Some(Col::new(17, "", 3)),
            case_table: Some(Col::new(9, "Tmin_kN", 3).width(8).scaled(1e-3)),
            ..NONE
        },
    ),
    metric(
        "safety_factor",
        "rope safety factor",
        "-",
        Kind::Ratio,
        Value::Design(|ev| ev.safety.factor),
        Columns {
            csv: Some(Col::new(18, "", 4)),
            sweep_md: Some(Col::new(6, "S [-]", 2)),
            ..NONE
        },
    ),
    metric(
        "safety_required",
        "required rope safety factor",
        "-",
        Kind::Ratio,
        Value::Design(|ev| ev.safety.required),
        Columns {
            csv: Some(Col::new(19, "", 4)),
            ..NONE
        },
    ),
    metric(
        "slack",
        "a rope went slack",
        "-",
        Kind::Count,
        Value::Flag(|c| c.slack),
        Columns {
            csv: Some(Col::new(20, "", 0)),
            case_table: Some(Col::new(10, "slack", 0).width(5).words("YES", "no")),
            ..NONE
        },
    ),
    metric(
        "comfort_pass",
        "every ride-quality check passes",
        "-",
        Kind::Count,
        Value::Flag(|c| c.comfort.checks.iter().all(|k| k.pass)),
        Columns {
            case_table: Some(Col::new(11, "comfort", 0).width(7).words("pass", "FAIL")),
            ride: Some(Col::new(17, "pass", 0).words("pass", "**FAIL**")),
            ..NONE
        },
    ),
    metric(
        "vibration_pp_residual_max_mps2",
        "max residual p-p vibration",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.vibration_pp_residual_max_mps2),
        Columns {
            csv: Some(Col::new(21, "", 6)),
            sweep_md: Some(Col::new(7, "residual p-p max [m/s²]", 4)),
            case_table: Some(Col::new(6, "pp_resid", 4).width(8)),
            ride: Some(Col::new(4, "residual p-p max / A95 [m/s²]", 3)),
            baseline: None,
        },
    ),
    metric(
        "vibration_pp_residual_a95_mps2",
        "A95 residual p-p vibration",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.vibration_pp_residual_a95_mps2),
        Columns {
            csv: Some(Col::new(22, "", 6)),
            ride: Some(Col::new(5, "", 3).joined()),
            ..NONE
        },
    ),
    metric(
        "vibration_pp_residual_max_trip_mps2",
        "max residual p-p vibration over the whole trip",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.vibration_pp_residual_max_trip_mps2),
        Columns {
            csv: Some(Col::new(23, "", 6)),
            ..NONE
        },
    ),
    metric(
        "vibration_pp_residual_a95_trip_mps2",
        "A95 residual p-p vibration over the whole trip",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.vibration_pp_residual_a95_trip_mps2),
        Columns {
            csv: Some(Col::new(24, "", 6)),
            ..NONE
        },
    ),
    metric(
        "arrival_d_dyn_max_m",
        "largest dynamic displacement after arrival",
        "m",
        Kind::Length,
        Value::Case(|c| c.comfort.arrival_d_dyn_max_m.unwrap_or(f64::NAN)),
        Columns {
            case_table: Some(Col::new(12, "arr_ddyn_mm", 3).width(10).scaled(1e3)),
            ride: Some(Col::new(15, "arrival d_dyn max [mm] / p-p [m/s²]", 3).scaled(1e3)),
            ..NONE
        },
    ),
    metric(
        "arrival_vibration_pp_mps2",
        "p-p vibration after arrival",
        "m/s^2",
        Kind::Accel,
        Value::Case(|c| c.comfort.arrival_vibration_pp_mps2),
        Columns {
            case_table: Some(Col::new(13, "arr_pp", 4).width(8)),
            ride: Some(Col::new(16, "", 3).joined()),
            ..NONE
        },
    ),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Each table's positions are distinct (the order is well defined), and every joined cell
    /// follows a column of the same table.
    #[test]
    fn positions_distinct() {
        let tables: [fn(&Columns) -> Option<Col>; 5] = [
            |c| c.csv,
            |c| c.sweep_md,
            |c| c.case_table,
            |c| c.ride,
            |c| c.baseline,
        ];
        for t in tables {
            let cols = columns(t);
            for w in cols.windows(2) {
                assert!(w[0].1.pos < w[1].1.pos, "{} and {}", w[0].0.id, w[1].0.id);
            }
            assert!(cols.first().is_none_or(|(_, c)| !c.joined));
        }
    }

    /// Every constraint a metric feeds is fed by exactly one metric, each with a limit key under
    /// `limits.` and a case value (the constraint is the worst case over the runs), and the ids are
    /// unique.
    #[test]
    fn one_metric_per_constraint() {
        let limited: Vec<&CaseMetric> = CASE_METRICS.iter().filter(|m| m.limit.is_some()).collect();
        for m in &limited {
            let l = m.limit.expect("filtered");
            let n = limited
                .iter()
                .filter(|o| o.limit.is_some_and(|k| k.constraint == l.constraint))
                .count();
            assert_eq!(n, 1, "{} fed by {n} metrics", l.constraint);
            assert!(l.key.starts_with("limits."), "{}", l.key);
            assert!(matches!(m.value, Value::Case(_)), "{}", m.id);
        }
        // The three ride-quality constraints of the model (docs/model.md).
        let ids: Vec<ConstraintId> = limited
            .iter()
            .filter_map(|m| m.limit)
            .map(|l| l.constraint)
            .collect();
        assert_eq!(
            ids,
            [
                ConstraintId::VibrationPp,
                ConstraintId::VibrationA95,
                ConstraintId::Acceleration
            ]
        );
        for (i, m) in CASE_METRICS.iter().enumerate() {
            assert!(CASE_METRICS[..i].iter().all(|o| o.id != m.id), "{}", m.id);
        }
    }
}
