//! Longitudinal vibration simulator (model.md). WORK IN PROGRESS.

pub mod assembly;
pub mod basis;
pub mod integrator;

pub use assembly::{modal_frequencies, Galerkin, SpanState};
pub use integrator::{GenAlpha, Integrator};

/// Per-rope physical parameters of model.md §1.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RopeSystem {
    /// Suspended car mass per rope `m` (cabin + frame + load) / n [kg].
    pub m: f64,
    /// Rope linear density `rho` [kg/m].
    pub rho: f64,
    /// Rope axial stiffness `EA` [N].
    pub ea: f64,
    /// Kelvin–Voigt loss time `eta` [s].
    pub eta: f64,
    /// Compensation linear density per hoist rope `rho_c` [kg/m].
    pub rho_c: f64,
    /// Travel `H` [m].
    pub travel: f64,
    /// Span with the car at the top landing `l_top` [m].
    pub l_top: f64,
    /// Compensation hanging below the car at the bottom landing `l_pit` [m].
    pub l_pit: f64,
    /// Tension-device pull per rope `F` [N].
    pub f: f64,
    /// Car damper per rope `c_car` [N·s/m].
    pub c_car: f64,
}

impl RopeSystem {
    /// Effective car mass per rope `m_e = m + rho_c (l_pit + l_top + H − l)` at span `l` [kg].
    pub fn m_e(&self, l: f64) -> f64 {
        self.m + self.rho_c * (self.l_pit + self.l_top + self.travel - l)
    }
}

/// Default spectral radius at infinite frequency of the generalised-α scheme [-].
pub const DEFAULT_RHO_INF: f64 = 0.9;
