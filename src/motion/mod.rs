//! Jerk-limited rest-to-rest motion profile (seven phases). IMPLEMENTATION PENDING (motion helper).

use serde::Serialize;

/// Corner jerks of the profile [m/s³]: `[j1, j2, j3, j4]` — j1 starts the acceleration, j2 ends it,
/// j3 starts the deceleration, j4 ends it. All strictly positive (magnitudes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Jerks(pub [f64; 4]);

impl Jerks {
    /// The same jerk at all four corners [m/s³].
    pub fn uniform(j: f64) -> Jerks {
        Jerks([j; 4])
    }

    /// True when all four corner jerks are equal.
    pub fn is_uniform(&self) -> bool {
        self.0.iter().all(|&j| j == self.0[0])
    }
}
