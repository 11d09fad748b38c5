//! One file per table of the problem file: its raw mirror, its validated form, its rules and its
//! plausibility ranges.

pub mod design;
