//! Time integration: symmetric matrices on a fixed structure, the cached factorisation
//! of the effective stiffness, the `System` interface, and Newmark with modified Newton.

pub mod constants;
pub mod factor;
pub mod lanes;
pub mod lockstep;
pub mod matrix;
pub mod newmark;
pub mod outcome;
pub mod pattern;
pub mod refactorise;
pub mod rider;
pub mod row_llt;
pub mod settings;
pub mod statics;
pub mod stats;
pub mod step;
pub mod system;
pub mod tangent;
pub mod twin;
pub mod vector;
pub mod workspace;
