//! Sensitivities of `solve` on a real problem: the first-order price of a binding limit and of a
//! binding bound agrees with a re-solve of the problem with that limit or bound relaxed (an
//! independent method: the whole search again, no multipliers), and a rope count at the top of its
//! range is priced by the neighbour with one rope more.

use crate::hardening::Edit;
use hoistopt::assess::ConstraintId;
use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::explain::{Binding, BoundItem, Priced, Side};
use hoistopt::optimize::sensitivity::{Kind, PriceStatus, Sensitivity};
use hoistopt::optimize::solve::{solve, Solution, SolveStatus};
use hoistopt::problem::Problem;

/// The mid-rise shortest-flight problem made cheap: 20 m travel, one rope type, counts 4 to 5 (4 fail
/// the safety factor, so 5 is the top of the range and recommended), the loaded car up only, no
/// uncertainty, 3 modes at a 4 ms step, and a p-p limit (0.10 m/s² below) that binds (the smoothest jerk
/// that passes it sets the flight time). `vib` and `frame_lo` set the p-p limit and the frame
/// mass's lower bound.
fn problem(vib: f64, frame_lo: f64) -> Problem {
    let mut text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/midrise-60m-fast.toml"),
    )
    .unwrap();
    let edits: [(&str, String); 9] = [
        ("travel = 60.0", "travel = 20.0".into()),
        ("[uncertainty]\n", String::new()),
        ("rope_loss_time = [0.002, 0.005]", String::new()),
        (
            "ropes = [\"8x19S-FC-10\", \"8x19S-FC-11\", \"8x19S-FC-12\"]",
            "ropes = [\"8x19S-FC-11\"]".into(),
        ),
        ("rope_count = [3, 6]", "rope_count = [4, 5]".into()),
        (
            "load_fractions = [0.0, 1.0]",
            "load_fractions = [1.0]".into(),
        ),
        (
            "directions = [\"up\", \"down\"]",
            "directions = [\"up\"]".into(),
        ),
        ("vibration_pp = 0.12", format!("vibration_pp = {vib}")),
        (
            "frame_mass = [300.0, 1000.0]",
            format!("frame_mass = [{frame_lo}, 1000.0]"),
        ),
    ];
    for (from, to) in &edits {
        assert!(
            text.contains(from),
            "midrise-60m-fast.toml no longer has {from}"
        );
        text = text.replacen(from, to, 1);
    }
    text = text.edit_once(
        "[objective]",
        "[model]\nmodes = 3\ntime_step = 0.004\ntail = 1.0\n\n[objective]",
    );
    Problem::from_toml_str(&text).unwrap()
}

fn run(p: &Problem) -> Solution {
    let s = solve(p, &ComfortSettings::default(), &|_, _| {}, &|_| {}).unwrap();
    assert_eq!(s.status, SolveStatus::Feasible);
    s
}

fn item(s: &Solution, priced: Priced) -> &Sensitivity {
    s.sensitivities
        .iter()
        .find(|x| x.item == priced)
        .unwrap_or_else(|| panic!("no sensitivity {priced:?}: {:?}", s.sensitivities))
}

/// The typed bound `design.<key>` on `side` (no jerk corner).
fn typed(key: &'static str, side: Side) -> Priced {
    Priced::Bound(BoundItem::Typed {
        key,
        corner: None,
        side,
    })
}

/// Observed on this problem (p-p limit 0.10 m/s²): the p-p limit relaxed by 1 % re-solves to
/// -0.001773 s against the predicted -0.001687 s (5.1 %: the re-solve lands on the search's comfort
/// boundary, analysed at the simulator's rate, whose difference to the report's analysis varies by a
/// few 1e-4 relative between designs); the frame bound lowered by 20 kg to -0.005227 s against
/// -0.005133 s (1.8 %). About 3x the worse. (At limits of 0.09 and 0.095 m/s² the optimum sits on a
/// kink of the worst p-p against the jerk, where the largest p-p value passes from one pair of
/// half-cycles to another, and the price's own step check refuses it: its two steps disagree by 30
/// and 69 %.)
const RESOLVE_REL_TOL: f64 = 0.15;

#[test]
fn prices_agree_with_a_re_solve_with_the_item_relaxed() {
    let (vib, frame_lo) = (0.10, 300.0);
    let base = run(&problem(vib, frame_lo));
    let f0 = base.recommended_evaluation().objective;
    assert!(
        base.binding
            .contains(&Binding::Constraint(ConstraintId::VibrationPp)),
        "{:?}",
        base.binding
    );

    // The binding p-p limit: change per 1 % of the limit, negative (relaxing shortens the trip).
    let lim = item(&base, Priced::Limit(ConstraintId::VibrationPp));
    assert_eq!((lim.kind, lim.status), (Kind::Limit, PriceStatus::Priced));
    let per_pct = lim.change.unwrap();
    assert!(per_pct < 0.0, "{lim:?}");
    assert!(lim.check.as_ref().unwrap().passed, "{lim:?}");
    let relaxed = run(&problem(vib * 1.01, frame_lo));
    let got = relaxed.recommended_evaluation().objective - f0;
    let want = per_pct;
    assert!(
        ((got - want) / want).abs() < RESOLVE_REL_TOL,
        "p-p limit +1 %: re-solve {got} s, predicted {want} s"
    );

    // The frame mass's typed lower bound (the traction minimum is far below): per 100 kg.
    let b = item(&base, typed("frame_mass", Side::Lower));
    assert_eq!((b.kind, b.status), (Kind::Bound, PriceStatus::Priced));
    assert!(b.check.as_ref().unwrap().passed, "{b:?}");
    let per_kg = b.per_unit.unwrap();
    let lowered = run(&problem(vib, frame_lo - 20.0));
    let got = lowered.recommended_evaluation().objective - f0;
    let want = 20.0 * per_kg;
    assert!(
        ((got - want) / want).abs() < RESOLVE_REL_TOL,
        "frame bound -20 kg: re-solve {got} s, predicted {want} s"
    );

    // The rope count sits at the top of [4, 5]: one rope more is listed and priced by its best design.
    let n = item(&base, typed("rope_count", Side::Upper));
    assert_eq!(n.kind, Kind::Discrete);
    assert_eq!(base.recommended_evaluation().design.rope_count, 5);
    assert!(n.change.is_some(), "{n:?}");
    // The only rope type is not a bound.
    assert_eq!(
        item(&base, Priced::RopeTypes).status,
        PriceStatus::NotABound
    );
}
