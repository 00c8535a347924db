//! The mechanism's rigid motion: trajectory expressions with exact derivatives.

pub mod expression;
pub mod trajectory;
