//! What rides along an integration besides its observer (MODEL.md §9): tangent vectors
//! (linearised steps) and a twin (a second nonlinear copy), both on the unit's
//! factorisation. One trait: the integrator starts them at t = 0, lets one of them put its
//! right-hand side beside the step's own products and first solve ([`Pending`]), and steps
//! them after each converged step.

use super::constants::NewmarkConstants;
use super::system::System;
use super::workspace::Workspace;

/// Something propagated along the integration of `S`.
pub trait Rider<S: System> {
    /// At t = 0 once q̈(0) is known, while the factorisation holds M.
    fn start(&mut self, _system: &S, _ws: &mut Workspace) {}
    /// Before a step: a right-hand side to form and solve with the step's own (the
    /// integrator takes the first rider's that offers one).
    fn prepare(&mut self, _k: &NewmarkConstants) -> Option<Pending<'_>> {
        None
    }
    /// After step `step` converged at time `t`: `ws.state` holds its start, `ws.next` its end.
    fn step(&mut self, system: &S, ws: &mut Workspace, k: &NewmarkConstants, step: u64, t: f64);
}

/// The first vector's step as far as the integrator took it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Prepared {
    Nothing,
    /// u, w of Step 5 in `work`, `work2`.
    Combinations,
    /// … and rhs = M u + C w in `rhs` (and in `x`).
    RightHandSide,
    /// … and `x` = K*⁻¹ rhs on the unit's factorisation.
    Solved,
}

/// A rider's coming step handed to the integrator (the first tangent vector's): it forms
/// `rhs = M u + C w` ([`Pending::set_right_hand_side`]) and solves `x` (a copy of rhs) with
/// its own first solve ([`Pending::solved`]).
pub struct Pending<'a> {
    pub u: &'a [f64],
    pub w: &'a [f64],
    pub(super) rhs: &'a mut [f64],
    pub x: &'a mut [f64],
    pub(super) state: &'a mut Prepared,
}

impl Pending<'_> {
    /// rhs = m_u + c_w (the lanes of M u and C w) and x = rhs, for the solve.
    pub fn set_right_hand_side(
        &mut self,
        m_u: impl Iterator<Item = f64>,
        c_w: impl Iterator<Item = f64>,
    ) {
        for (((b, x), m), c) in self.rhs.iter_mut().zip(self.x.iter_mut()).zip(m_u).zip(c_w) {
            *b = m + c;
            *x = *b;
        }
        *self.state = Prepared::RightHandSide;
    }

    /// Whether `x` holds the right-hand side, formed and not yet solved.
    pub fn awaits_solve(&self) -> bool {
        *self.state == Prepared::RightHandSide
    }

    /// Marks `x` solved.
    pub fn solved(&mut self) {
        debug_assert_eq!(*self.state, Prepared::RightHandSide);
        *self.state = Prepared::Solved;
    }

    /// After a refactorisation that came after its solve (full Newton): `x` back to a copy
    /// of rhs, to be solved on the factorisation the step ends with — the refinement takes
    /// x = F⁻¹ rhs for the F it refines on.
    pub fn unsolve(&mut self) {
        if *self.state == Prepared::Solved {
            self.x.copy_from_slice(self.rhs);
            *self.state = Prepared::RightHandSide;
        }
    }
}
