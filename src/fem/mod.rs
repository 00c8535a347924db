//! The finite-element model: the beam element, the DOF layout, frozen limbs with their
//! transfer maps and the second-order joint map of their ends, and the assembled
//! mechanism model.
//!
//! Index loops mirror the formulas of MODEL.md, so `needless_range_loop` is allowed here.
#![allow(clippy::needless_range_loop)]

pub mod algebra;
pub mod assembly_lanes;
pub mod buckling;
pub mod damping;
pub mod dofs;
pub mod element;
pub mod element_lanes;
pub mod element_map;
pub mod ends;
pub mod force_lanes;
pub mod frozen_element;
pub mod interior;
pub mod joint;
pub mod joint_lanes;
pub mod limb;
pub mod load;
pub mod load_lanes;
pub mod map_lanes;
pub mod modal;
pub mod model;
pub mod observed;
pub mod pass;
pub mod pass_lanes;
pub mod states;
pub mod statics;
pub mod stress;
pub mod stress_lanes;
pub mod system;
pub mod tangent_change;
pub mod tangent_change_lanes;
pub mod tangent_change_pass;
