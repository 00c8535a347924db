//! Chaos indicators (MODEL.md §9) on plain time series: the 0–1 test, the dominant
//! frequency and Poincaré sections so far. The tangent and twin Lyapunov exponents,
//! Rosenstein's estimate and the labels join them with the indicators issue.

pub mod rosenstein;
pub mod sections;
pub mod spectrum;
pub mod zero_one;
