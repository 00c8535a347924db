//! kedsweep: parameter studies of flexible parallel robots.
//!
//! The pipeline, bottom up (every import points down):
//! - [`vec3`], [`rng`]: small vectors and the seeded generator;
//! - [`mechanism`]: the 4-UPS-UPU mechanism's parameters, materials and trajectories, its
//!   rigid motion (trajectories with exact derivatives, inverse kinematics); [`chaos`]: the
//!   indicators on time series and the λ₁ convergence rule (no model knowledge);
//! - [`solve`]: integration settings, symmetric matrices, the cached LLᵀ of K*, Newmark with
//!   modified Newton, the static Newton, what rides along a step (tangent vectors, twin);
//! - [`fem`]: the beam element, limbs frozen per time unit with their joint maps, the
//!   assembled model, statics, modes, damping, stresses; [`duffing`]: the reference
//!   oscillator; [`reference`](mod@reference): closed-form test problems;
//! - [`study`]: a TOML study file → a validated [`study::Study`] of resolved, identified
//!   cases; the only module that knows TOML;
//! - [`case`]: one case from its parameters to its [`case::result::CaseResult`] (model
//!   built once, integration, recording, indicators, validity);
//! - [`output`]: the tables' schema (every column once), the Parquet writers, the output
//!   directory and the reader of a finished run; [`sweep`]: every case of a study across
//!   cores, streamed to the writer in batches, resumable;
//! - [`plot`]: phase-diagram sheets, bifurcation diagrams, λ₁ / regime maps;
//!   [`reproduction`]: the paper's claims, verdicts and REPRODUCTION.md; [`map`]: a run
//!   looked at as a sweep (`kedsweep map`);
//! - [`commands`]: one module per subcommand; [`cli`]: clap and the dispatch.
//!
//! `docs/MODEL.md` is the model; `README.md` the user's guide.

pub mod case;
pub mod chaos;
pub mod cli;
pub mod commands;
pub mod duffing;
pub mod fem;
pub mod map;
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
