//! EN 81 standards (pending).
