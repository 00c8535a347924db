//! Chaos indicators (MODEL.md §9) on time series: the 0–1 test, the dominant frequency,
//! Poincaré sections, Rosenstein's λ₁, the labels, and all of them on one series
//! (`series`), and the tangent method for discrete maps (`map_exponents`). The Newmark
//! tangent-method exponents live with the integrator (`solve::tangent`).

pub mod convergence;
pub mod label;
pub mod lines;
pub mod map_exponents;
pub mod rosenstein;
pub mod sections;
pub mod series;
pub mod spectrum;
pub mod zero_one;
