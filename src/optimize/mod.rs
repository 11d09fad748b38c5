//! Design search: evaluation of designs and the optimiser.

pub mod evaluate;
