//! Chaos indicators (MODEL.md §9) on time series: the 0–1 test, the dominant frequency
//! and line spectrum, Poincaré sections, Rosenstein's λ₁, the labels, all of them on one
//! series (`series`), and the λ₁ convergence rule (`convergence`). No model knowledge: the
//! tangent-method exponents ride with the integrator (`solve::tangent`).

pub mod convergence;
pub mod dimension;
pub mod label;
pub mod lines;
pub mod log_sum;
pub mod neighbours;
pub mod period;
pub mod rosenstein;
pub mod sections;
pub mod series;
pub mod spectrum;
pub mod zero_one;
