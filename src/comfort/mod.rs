//! Pending: see the issue that introduces this module.
