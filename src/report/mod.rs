//! Pending: see the issue that introduces this module.

pub mod html;
pub mod plot;
