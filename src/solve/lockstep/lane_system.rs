//! What a system gives the lockstep integrator to run its W cases' kernels in lanes (the
//! unit's data, the Newton restoring force, the step's load, the unit assembly, the
//! tangent's ΔK products, the observers' preparation), each lane bit for bit the scalar
//! kernel of its case; every kernel but the restoring force optional (`false`: each lane
//! runs its own).

use super::unit::LaneMatrix;
use crate::solve::lanes::Lanes;
use crate::solve::system::{Dynamic, System};

/// A system whose lockstep batches compute the Newton restoring force in lanes
/// (the scalar `System::restoring_force` of each lane, bit for bit); a system without a
/// lane kernel returns `None` from `unit_lanes` and each lane runs its own.
pub trait LaneSystem<const W: usize>: System + Sized {
    /// What the lane kernel needs of one time unit's frozen systems.
    type UnitLanes;
    /// After every lane's `begin_unit`: `slot` made to hold this unit's lane data (in
    /// place where it can), or `None` when these systems have no lane kernel.
    fn unit_lanes(slot: &mut Option<Self::UnitLanes>, systems: [&Self; W]);
    /// `out` = lane l's `restoring_force(q[..][l], d[l])` for every lane (the unit's lane
    /// data may keep what it computed on the way).
    fn restoring_force_lanes(
        unit: &mut Self::UnitLanes,
        systems: [&Self; W],
        q: &[Lanes<W>],
        d: [Dynamic; W],
        out: &mut [Lanes<W>],
    );
    /// Lane l of `mass`, `linear`, `tangent` += lane l's M, K_L and K_T(q[l]) for every
    /// lane, with every entry's additions in the scalar assembly's order (after every
    /// lane's `begin_unit` and `unit_lanes`); false, nothing added, when these systems
    /// have no lane kernel for it (each lane then assembles its own).
    fn assemble_unit_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&Self; W],
        _q: [&[f64]; W],
        _matrices: (LaneMatrix<'_, W>, LaneMatrix<'_, W>, LaneMatrix<'_, W>),
    ) -> bool {
        false
    }
    /// `out[l]` = lane l's `tangent_change_mul(q[l], q_ref[l], x[l])` for every lane with
    /// `x[l]` and `out[l]` given (`states` = (q, q_ref)); false when these systems have no
    /// lane kernel for it (each lane then runs its own).
    fn tangent_change_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&Self; W],
        _states: ([&[f64]; W], [&[f64]; W]),
        _x: [Option<&[f64]>; W],
        _out: [Option<&mut [f64]>; W],
    ) -> bool {
        false
    }
    /// `out[l]` = lane l's `load(t)` for every lane with `out[l]` given, each system
    /// keeping what its `load` keeps; false when these systems have no lane kernel for it
    /// (each lane then loads its own).
    fn load_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&mut Self; W],
        _t: f64,
        _out: [Option<&mut [f64]>; W],
    ) -> bool {
        false
    }
    /// Before the observers that [`Observer::reads_prepared`] see the converged states
    /// (lane l of `q` for each `live[l]`): what they read of each system, prepared in
    /// lanes (the mechanism: every element's N and stresses, which the sweep's recorder
    /// keeps extremes of). Nothing by default.
    fn prepare_observation_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&Self; W],
        _q: &[Lanes<W>],
        _live: [bool; W],
    ) {
    }
}
