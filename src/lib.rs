//! kedsweep: parameter studies of flexible parallel robots.
//!
//! The pipeline, in the order data moves:
//! - [`study`]: a TOML study file → a validated [`study::Study`] of resolved, identified
//!   cases (grids, explicit cases, samples);
//! - [`mechanism`]: the rigid motion of the 4-UPS-UPU mechanism (trajectories with exact
//!   derivatives);
//! - [`plan`]: what `kedsweep plan` prints.
//!
//! `docs/MODEL.md` is the model; `README.md` the user's guide.

pub mod analyze;
pub mod chaos;
pub mod check;
pub mod cli;
pub mod duffing;
pub mod fem;
pub mod figures;
pub mod mechanism;
pub mod modes;
pub mod output;
pub mod plan;
pub mod reference;
pub mod rng;
pub mod simulate;
pub mod solve;
pub mod status;
pub mod study;
pub mod sweep;
pub mod vec3;
