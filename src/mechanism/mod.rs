//! The mechanism's rigid motion: geometry, trajectory expressions with exact
//! derivatives, and the inverse kinematics of every pose.

pub mod expression;
pub mod geometry;
pub mod kinematics;
pub mod params;
pub mod presets;
pub mod trajectory;
