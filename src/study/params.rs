//! The resolved parameters of one case: which model, and the physics' own parameter
//! types (mechanism, Duffing, integration, damping) with the defaults of MODEL.md.

use crate::duffing::DuffingParams;
use crate::fem::damping::DampingParams;
use crate::mechanism::params::MechanismParams;
use crate::solve::settings::SimulationParams;

/// Which built-in model a study simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// The 4-UPS-UPU parallel mechanism (MODEL.md §1–§8).
    Mechanism,
    /// The Duffing reference oscillator (MODEL.md §10).
    Duffing,
}

impl ModelKind {
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Mechanism => "4-ups-upu",
            ModelKind::Duffing => "duffing",
        }
    }
}

/// Everything that defines one case (the physics, the integration, the damping).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseParams {
    pub model: ModelKind,
    pub mechanism: MechanismParams,
    pub duffing: DuffingParams,
    pub simulation: SimulationParams,
    pub damping: DampingParams,
}

impl CaseParams {
    pub fn defaults_for(model: ModelKind) -> Self {
        CaseParams {
            model,
            mechanism: MechanismParams::default(),
            duffing: DuffingParams::default(),
            simulation: match model {
                ModelKind::Mechanism => SimulationParams::mechanism(),
                ModelKind::Duffing => SimulationParams::duffing(),
            },
            damping: DampingParams::default(),
        }
    }
}
