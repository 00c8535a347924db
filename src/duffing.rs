//! The Duffing reference model (MODEL.md §10), `m x'' + c x' + k1 x + k3 x³ = F cos(Ω t)`,
//! as a one-DOF [`System`]: it runs through the same Newmark, modified Newton and (later)
//! tangent and indicator code as the mechanism.

use crate::solve::matrix::{Accumulate, SymMatrix};
use crate::solve::system::System;

/// `m x'' + c x' + k1 x + k3 x³ = F cos(Ω t)` (MODEL.md §10).
#[derive(Debug, Clone, PartialEq)]
pub struct DuffingParams {
    /// m, kg (1).
    pub mass: f64,
    /// c, N·s/m (0.2).
    pub damping: f64,
    /// k1, N/m (−1).
    pub linear_stiffness: f64,
    /// k3, N/m³ (1).
    pub cubic_stiffness: f64,
    /// F, N (0.3).
    pub forcing_amplitude: f64,
    /// Ω, rad/s (1).
    pub forcing_frequency: f64,
    /// x(0), m (0).
    pub initial_displacement: f64,
    /// x'(0), m/s (0).
    pub initial_velocity: f64,
}

impl Default for DuffingParams {
    fn default() -> Self {
        DuffingParams {
            mass: 1.0,
            damping: 0.2,
            linear_stiffness: -1.0,
            cubic_stiffness: 1.0,
            forcing_amplitude: 0.3,
            forcing_frequency: 1.0,
            initial_displacement: 0.0,
            initial_velocity: 0.0,
        }
    }
}

#[derive(Debug, Clone)]
pub struct DuffingSystem {
    pub params: DuffingParams,
    /// With `nonlinear = false` the cubic term is dropped.
    pub nonlinear: bool,
}

impl System for DuffingSystem {
    fn n_dof(&self) -> usize {
        1
    }

    fn structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }

    fn nonlinear(&self) -> bool {
        self.nonlinear
    }

    fn begin_unit(&mut self, _t: f64) {}

    fn mass(&self, sink: &mut SymMatrix) {
        sink.add(0, 0, self.params.mass);
    }

    fn linear_stiffness(&self, sink: &mut SymMatrix) {
        sink.add(0, 0, self.params.linear_stiffness);
    }

    fn rayleigh(&self) -> (f64, f64) {
        (self.params.damping / self.params.mass, 0.0)
    }

    fn tangent(&self, q: &[f64], sink: &mut SymMatrix) {
        let cubic = if self.nonlinear {
            3.0 * self.params.cubic_stiffness * q[0] * q[0]
        } else {
            0.0
        };
        sink.add(0, 0, self.params.linear_stiffness + cubic);
    }

    fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        let x = q[0];
        let cubic = if self.nonlinear {
            self.params.cubic_stiffness * x * x * x
        } else {
            0.0
        };
        out[0] = self.params.linear_stiffness * x + cubic;
    }

    fn tangent_mul(&self, q: &[f64], x: &[f64], out: &mut [f64]) {
        let cubic = if self.nonlinear {
            3.0 * self.params.cubic_stiffness * q[0] * q[0]
        } else {
            0.0
        };
        out[0] = (self.params.linear_stiffness + cubic) * x[0];
    }

    /// κ uq wq + m uv wv with κ = |k1|, or |k3| when k1 = 0 (MODEL.md §9).
    fn lyapunov_inner(
        &self,
        u: (&[f64], &[f64]),
        w: (&[f64], &[f64]),
        _: &SymMatrix,
        _: &SymMatrix,
        _: &mut [f64],
    ) -> f64 {
        let p = &self.params;
        let kappa = if p.linear_stiffness != 0.0 {
            p.linear_stiffness.abs()
        } else {
            p.cubic_stiffness.abs()
        };
        kappa * u.0[0] * w.0[0] + p.mass * u.1[0] * w.1[0]
    }

    fn load(&mut self, t: f64, out: &mut [f64]) {
        out[0] = self.params.forcing_amplitude * (self.params.forcing_frequency * t).cos();
    }
}

/// One degree of freedom: no lane kernel (each lane runs its own restoring force).
impl<const W: usize> crate::solve::lockstep::LaneSystem<W> for DuffingSystem {
    type UnitLanes = ();

    fn unit_lanes(_: &mut Option<()>, _: [&Self; W]) {}

    fn restoring_force_lanes(
        _: &mut (),
        _: [&Self; W],
        _: &[crate::solve::lanes::Lanes<W>],
        _: [crate::solve::system::Dynamic; W],
        _: &mut [crate::solve::lanes::Lanes<W>],
    ) {
        unreachable!("no lane kernel: unit_lanes is None");
    }
}
