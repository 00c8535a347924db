//! Chaos indicators (MODEL.md §9) on plain time series: the 0–1 test and the dominant
//! frequency so far. The tangent and twin Lyapunov exponents, Rosenstein's estimate,
//! Poincaré sections and the labels join them with the indicators issue.

pub mod spectrum;
pub mod zero_one;
