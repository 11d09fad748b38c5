//! The named design axes: what each entry of a combination's variable vector `x` means, declared
//! once. The numerics (Nelder–Mead, the SQP, clarabel) work on positional `Vec<f64>`; everything
//! that gives an entry a meaning (decoding a design, naming a bound, pricing it, the Pareto levels,
//! the corner stage, the frame rounding) goes through a [`Layout`] and its [`Axis`] list.

use super::explain::{BoundItem, Side, Source};
use super::Bounds;
use crate::motion::Jerks;
use crate::problem::{Design, Problem};
use serde::Serialize;

/// One continuous design variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The car frame's mass \[kg\].
    FrameMass,
    /// One jerk for the four corners of the profile \[m/s³\].
    Jerk,
    /// The jerk of one corner of the profile, 1 to 4 in the order of [`Jerks`] \[m/s³\].
    CornerJerk(usize),
    /// The counterweight balance ratio `q` [-]: an axis of the sensitivities only, when
    /// `design.balance` is a range and the recommendation sits on one of its ends (the search
    /// takes each balance value as a combination of its own).
    Balance,
}

impl Axis {
    /// The key under `design.` that bounds it (`frame_mass`, `jerk`, `balance`).
    pub fn key(self) -> &'static str {
        match self {
            Axis::FrameMass => "frame_mass",
            Axis::Jerk | Axis::CornerJerk(_) => "jerk",
            Axis::Balance => "balance",
        }
    }

    /// The jerk corner (1 to 4) of a corner axis.
    pub fn corner(self) -> Option<usize> {
        match self {
            Axis::CornerJerk(c) => Some(c),
            _ => None,
        }
    }

    /// Whether it is a jerk (uniform or one corner's).
    pub fn is_jerk(self) -> bool {
        matches!(self, Axis::Jerk | Axis::CornerJerk(_))
    }

    /// Unit of the variable.
    pub fn unit(self) -> &'static str {
        match self {
            Axis::FrameMass => "kg",
            Axis::Jerk | Axis::CornerJerk(_) => "m/s^3",
            Axis::Balance => "-",
        }
    }

    /// The natural amount of a priced statement, in the variable's unit: 100 kg of frame, 0.1 m/s³
    /// of jerk, 0.01 of balance ratio.
    pub fn natural_step(self) -> f64 {
        match self {
            Axis::FrameMass => 100.0,
            Axis::Jerk | Axis::CornerJerk(_) => 0.1,
            Axis::Balance => 0.01,
        }
    }

    /// The typed bounds `design.<key> = [lo, hi]` of the problem (`None`: `design.balance` absent).
    pub fn typed_bounds(self, problem: &Problem) -> Option<[f64; 2]> {
        let d = &problem.design;
        match self {
            Axis::FrameMass => Some(d.frame_mass),
            Axis::Jerk | Axis::CornerJerk(_) => Some(d.jerk),
            Axis::Balance => d.balance,
        }
    }

    /// Its bounds as `solve` lists them among the binding items, and what sets each (a typed
    /// bound, the traction window of the combination `w`, a flight-time limit); `[lo, hi]` is its
    /// side of the priced box (the search box, or the balance range when the balance ratio is
    /// priced). A new axis declares here what sets its bounds; the sensitivities read it.
    pub fn bounds_set(
        self,
        problem: &Problem,
        w: &FrameWindow,
        [box_lo, box_hi]: [f64; 2],
    ) -> (AxisBound, AxisBound) {
        let tol = 1e-9;
        let named = |item: BoundItem, source, room| AxisBound { item, source, room };
        let (key, corner) = (self.key(), self.corner());
        let typed = |side| BoundItem::Typed { key, corner, side };
        let [lo, hi] = self.typed_bounds(problem).unwrap_or([box_lo, box_hi]);
        match self {
            Axis::FrameMass => {
                let lower = if box_lo > lo + tol {
                    named(
                        BoundItem::TractionMin {
                            condition: w
                                .traction_min_condition
                                .as_deref()
                                .unwrap_or("traction")
                                .into(),
                        },
                        Source::TractionMin { kg: box_lo },
                        Room::Closed,
                    )
                } else {
                    named(
                        typed(Side::Lower),
                        Source::FrameTyped {
                            bound_kg: lo,
                            traction_min_kg: w.traction_min_kg,
                        },
                        Room::To(
                            w.traction_min_kg
                                .map_or(0.0, |t| t + TRACTION_BOUND_SLACK_KG),
                        ),
                    )
                };
                let upper = if box_hi < hi - tol {
                    if w.traction_max_kg.is_some_and(|t| t < w.safety_max_kg) {
                        named(
                            BoundItem::TractionMax {
                                condition: w
                                    .traction_max_condition
                                    .as_deref()
                                    .unwrap_or("traction")
                                    .into(),
                            },
                            Source::TractionMax { kg: box_hi },
                            Room::Closed,
                        )
                    } else {
                        named(
                            BoundItem::SafetyMax,
                            Source::SafetyMax {
                                kg: w.safety_max_kg,
                            },
                            w.traction_max_kg.map_or(Room::Open, Room::To),
                        )
                    }
                } else {
                    let phys = w
                        .traction_max_kg
                        .map_or(w.safety_max_kg, |t| t.min(w.safety_max_kg));
                    named(
                        typed(Side::Upper),
                        Source::FrameTyped {
                            bound_kg: hi,
                            traction_min_kg: None,
                        },
                        Room::To(phys),
                    )
                };
                (lower, upper)
            }
            Axis::Jerk | Axis::CornerJerk(_) => {
                let lower = if box_lo > lo + tol {
                    named(
                        BoundItem::FlightTimeJerk { corner },
                        Source::FlightTimeJerk { jerk: box_lo },
                        Room::To(lo),
                    )
                } else {
                    named(
                        typed(Side::Lower),
                        Source::JerkTyped { value: lo },
                        Room::Open,
                    )
                };
                let upper = named(
                    typed(Side::Upper),
                    Source::JerkTyped { value: hi },
                    Room::Open,
                );
                (lower, upper)
            }
            Axis::Balance => (
                named(
                    typed(Side::Lower),
                    Source::BalanceTyped { value: lo },
                    Room::Open,
                ),
                named(
                    typed(Side::Upper),
                    Source::BalanceTyped { value: hi },
                    Room::Open,
                ),
            ),
        }
    }
}

/// Frame mass added above the exact traction minimum for the search's lower bound \[kg\]: at the exact
/// minimum the governing ratio equals `e^(f α)` and rounding may put it a few 1e-16 on the failing side.
pub const TRACTION_BOUND_SLACK_KG: f64 = 1e-6;

/// The frame-mass window of one (rope, count): `[traction minimum, rope-safety maximum]` \[kg\], and
/// the traction conditions setting the traction ends (exact, see [`crate::traction::frame_window`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameWindow {
    /// Smallest frame mass passing every traction condition \[kg\] (`None` without a counterweight,
    /// 0 when any frame passes).
    pub traction_min_kg: Option<f64>,
    /// Condition setting `traction_min_kg`.
    pub traction_min_condition: Option<String>,
    /// Largest frame mass passing every traction condition \[kg\] (finite only with a fixed
    /// counterweight).
    pub traction_max_kg: Option<f64>,
    /// Condition setting `traction_max_kg`.
    pub traction_max_condition: Option<String>,
    /// Largest frame mass meeting the required rope safety factor \[kg\].
    pub safety_max_kg: f64,
}

/// How far beyond a bound the evaluator may go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Room {
    /// Any distance (evaluations outside the design space are physically valid).
    Open,
    /// Up to this value of the variable (the physical or rule bound behind a typed one).
    To(f64),
    /// Not at all: the bound is itself physical (beyond it the design is invalid).
    Closed,
}

/// One side of an axis' box.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisBound {
    /// Which bound it is (as `Solution::binding` lists it when the design sits on it).
    pub item: BoundItem,
    /// What sets it (a typed bound, the traction minimum, ...).
    pub source: Source,
    /// How far it may be relaxed for evaluation.
    pub room: Room,
}

/// The layout of a combination's variable vector: what gives each entry its meaning. A vector never
/// says its layout itself (the numerics see positions only): whoever holds a vector holds its
/// layout too (the search state's memo keys, the solve's record of each combination's search, the
/// recommendation priced by the sensitivities).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Layout {
    /// `[frame mass, jerk]`: one jerk for the four corners.
    Uniform,
    /// `[frame mass, j1, j2, j3, j4]`: the corner stage (`design.jerk_mode = "corners"`).
    Corners,
}

/// Index of the frame mass in every layout.
pub const FRAME: usize = 0;
/// Index of the jerk in the [`Layout::Uniform`] layout.
pub const JERK: usize = 1;

const UNIFORM_AXES: [Axis; 2] = [Axis::FrameMass, Axis::Jerk];
const CORNER_AXES: [Axis; 5] = [
    Axis::FrameMass,
    Axis::CornerJerk(1),
    Axis::CornerJerk(2),
    Axis::CornerJerk(3),
    Axis::CornerJerk(4),
];

impl Layout {
    /// The axes, in the order of the vector's entries.
    pub fn axes(self) -> &'static [Axis] {
        match self {
            Layout::Uniform => &UNIFORM_AXES,
            Layout::Corners => &CORNER_AXES,
        }
    }

    /// Number of variables.
    pub fn len(self) -> usize {
        self.axes().len()
    }

    /// Never empty (the frame mass is in every layout).
    pub fn is_empty(self) -> bool {
        false
    }

    /// Index of `axis` in the vector.
    pub fn index(self, axis: Axis) -> Option<usize> {
        self.axes().iter().position(|&a| a == axis)
    }

    /// The design of a combination (rope, count, balance ratio) at the variables `x`.
    pub fn decode(self, rope: &str, rope_count: u32, balance: Option<f64>, x: &[f64]) -> Design {
        debug_assert_eq!(x.len(), self.len(), "a {self:?} vector");
        let mut frame_mass = f64::NAN;
        let mut jerks = [f64::NAN; 4];
        for (axis, &v) in self.axes().iter().zip(x) {
            match axis {
                Axis::FrameMass => frame_mass = v,
                Axis::Jerk => jerks = [v; 4],
                Axis::CornerJerk(c) => jerks[c - 1] = v,
                Axis::Balance => {}
            }
        }
        Design {
            frame_mass,
            rope_count,
            rope: rope.to_string(),
            jerks: Jerks(jerks),
            balance,
        }
    }

    /// The variables of `design` (the inverse of [`Layout::decode`]; a uniform layout takes the
    /// first corner's jerk).
    pub fn encode(self, design: &Design) -> Vec<f64> {
        self.axes()
            .iter()
            .map(|axis| match axis {
                Axis::FrameMass => design.frame_mass,
                Axis::Jerk => design.jerks.0[0],
                Axis::CornerJerk(c) => design.jerks.0[c - 1],
                Axis::Balance => design.balance.unwrap_or(f64::NAN),
            })
            .collect()
    }

    /// The box of this layout from a combination's uniform box: the frame bounds kept, each
    /// jerk within `jerk = [lo, hi]` (`design.jerk`; for the uniform layout the uniform box's jerk
    /// bounds are kept, a flight-time limit included).
    pub fn bounds_from_uniform(self, uniform: &Bounds, jerk: [f64; 2]) -> Bounds {
        let side = |u: &[f64], j: f64| -> Vec<f64> {
            self.axes()
                .iter()
                .map(|axis| match axis {
                    Axis::FrameMass => u[FRAME],
                    Axis::Jerk => u[JERK],
                    Axis::CornerJerk(_) => j,
                    Axis::Balance => f64::NAN,
                })
                .collect()
        };
        Bounds {
            lo: side(&uniform.lo, jerk[0]),
            hi: side(&uniform.hi, jerk[1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decoding and encoding are inverse: the numbers come back bit for bit (no arithmetic in
    /// between), and a uniform vector sets the same jerk on the four corners.
    #[test]
    fn decode_and_encode_round_trip() {
        for (layout, x) in [
            (Layout::Uniform, vec![812.5, 0.9]),
            (Layout::Corners, vec![640.0, 0.8, 1.1, 0.95, 1.3]),
        ] {
            let d = layout.decode("R", 6, Some(0.45), &x);
            assert_eq!(layout.encode(&d), x, "{layout:?}");
            assert_eq!(d.frame_mass, x[FRAME]);
            assert_eq!(d.balance, Some(0.45));
            if layout == Layout::Uniform {
                assert_eq!(d.jerks.0, [x[JERK]; 4]);
            }
        }
    }

    /// Each layout names each variable once; the frame and uniform-jerk indices are the declared
    /// constants.
    #[test]
    fn axis_names_are_unique_and_indices_declared() {
        for layout in [Layout::Uniform, Layout::Corners] {
            let axes = layout.axes();
            for (i, a) in axes.iter().enumerate() {
                assert!(!axes[..i].contains(a), "{a:?} twice in {layout:?}");
            }
            let named: Vec<(&str, Option<usize>)> =
                axes.iter().map(|a| (a.key(), a.corner())).collect();
            for (i, n) in named.iter().enumerate() {
                assert!(!named[..i].contains(n), "{n:?} twice in {layout:?}");
            }
            assert_eq!(layout.index(Axis::FrameMass), Some(FRAME));
            assert_eq!(layout.len(), axes.len());
        }
        assert_eq!(Layout::Uniform.index(Axis::Jerk), Some(JERK));
        assert_eq!(Layout::Corners.index(Axis::CornerJerk(4)), Some(4));
    }

    /// The corner box keeps the frame bounds and puts every corner in `design.jerk`; the uniform
    /// box comes back unchanged.
    #[test]
    fn corner_bounds_keep_the_frame_and_span_the_typed_jerk() {
        let u = Bounds {
            lo: vec![500.0, 0.7],
            hi: vec![900.0, 1.5],
        };
        let c = Layout::Corners.bounds_from_uniform(&u, [0.5, 1.5]);
        assert_eq!(c.lo, vec![500.0, 0.5, 0.5, 0.5, 0.5]);
        assert_eq!(c.hi, vec![900.0, 1.5, 1.5, 1.5, 1.5]);
        assert_eq!(Layout::Uniform.bounds_from_uniform(&u, [0.5, 1.5]), u);
    }
}
