//! kedsweep: parameter studies of flexible parallel robots.
//!
//! The pipeline, in the order data moves:
//! - [`study`]: a TOML study file → a validated [`study::Study`] of resolved, identified
//!   cases (grids, explicit cases, samples); [`plan`] prints them;
//! - [`mechanism`]: the rigid motion of the 4-UPS-UPU mechanism (trajectories with exact
//!   derivatives, inverse kinematics);
//! - [`fem`]: the beam element, the limbs frozen per time unit with their joint maps
//!   (second order for nonlinear cases), the assembled model, statics, modes, damping;
//!   [`duffing`]: the reference oscillator;
//! - [`solve`]: the factorisation, Newmark with modified Newton, and what rides along a
//!   step (tangent-method Lyapunov vectors, the twin);
//! - [`simulate`] runs one case, [`sweep`] runs a study's cases in parallel and records
//!   them, [`chaos`] computes the indicators and decides what they mean (the λ₁
//!   convergence rule, the label decision table), [`output`] writes and reads Parquet;
//! - the commands on top: [`cli`], [`modes`], [`analyze`], [`status`], [`figures`]
//!   (the paper's figures and REPRODUCTION.md), [`check`] (golden data);
//! - small shared pieces: [`vec3`], [`rng`], [`reference`](mod@reference) (closed-form test problems).
//!
//! `docs/MODEL.md` is the model; `README.md` the user's guide.

pub mod case;
pub mod chaos;
pub mod cli;
pub mod commands;
pub mod duffing;
pub mod fem;
pub mod mechanism;
pub mod output;
pub mod plot;
pub mod reference;
pub mod reproduction;
pub mod rng;
pub mod solve;
pub mod study;
pub mod sweep;
pub mod vec3;
