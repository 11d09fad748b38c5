//! The named design axes on every shipped problem: each axis' typed bounds are the problem's
//! `design.*` bounds, every searched box lies inside them per axis (the screen only cuts the frame
//! to the traction and safety window and the jerk to the flight-time bound), the corner box spans
//! `design.jerk` on every corner, and the decoded design carries the vector's values.

use hoistopt::optimize::axes::{Axis, Layout, FRAME, JERK};
use hoistopt::optimize::solve::{design_at, screen};
use hoistopt::problem::Problem;

#[test]
fn every_axis_box_lies_inside_the_problem_bounds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let mut boxes = 0;
    for path in &paths {
        let p = Problem::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let d = &p.design;
        assert_eq!(Axis::FrameMass.typed_bounds(&p), Some(d.frame_mass));
        assert_eq!(Axis::Jerk.typed_bounds(&p), Some(d.jerk));
        assert_eq!(Axis::CornerJerk(3).typed_bounds(&p), Some(d.jerk));
        assert_eq!(Axis::Balance.typed_bounds(&p), d.balance);
        let (combos, _) = screen(&p);
        for c in &combos {
            let Some(b) = &c.bounds else { continue };
            boxes += 1;
            for (i, axis) in Layout::Uniform.axes().iter().enumerate() {
                let [lo, hi] = axis.typed_bounds(&p).unwrap();
                assert!(
                    b.lo[i] >= lo && b.hi[i] <= hi && b.lo[i] <= b.hi[i],
                    "{}: {axis:?} box [{}, {}] outside [{lo}, {hi}]",
                    path.display(),
                    b.lo[i],
                    b.hi[i]
                );
            }
            // Only a flight-time limit raises the jerk's lower end; its upper end is the typed one.
            assert_eq!(b.hi[JERK], d.jerk[1], "{}", path.display());
            let corners = Layout::Corners.bounds_from_uniform(b, d.jerk);
            for (i, axis) in Layout::Corners.axes().iter().enumerate() {
                let expect = if axis.is_jerk() {
                    (d.jerk[0], d.jerk[1])
                } else {
                    (b.lo[i], b.hi[i])
                };
                assert_eq!((corners.lo[i], corners.hi[i]), expect, "{axis:?}");
            }
            let mid: Vec<f64> = b.lo.iter().zip(&b.hi).map(|(l, h)| 0.5 * (l + h)).collect();
            let design = design_at(Layout::Uniform, &c.rope, c.rope_count, c.balance, &mid);
            assert_eq!(design.frame_mass, mid[FRAME]);
            assert_eq!(design.jerks.0, [mid[JERK]; 4]);
            assert_eq!(Layout::Uniform.encode(&design), mid);
        }
    }
    assert!(
        boxes > 0,
        "no searched combination over {} problems",
        paths.len()
    );
}
