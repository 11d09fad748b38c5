//! Physical constants shared by the physics modules (one home each).

/// Standard gravity `g` [m/s²] (the value docs/model.md uses).
pub const G: f64 = 9.81;
