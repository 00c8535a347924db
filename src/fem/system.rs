//! The 4-UPS-UPU mechanism as a [`System`] for the integrator: the model, the
//! configuration of the current time unit, its Rayleigh coefficients, and the tangent
//! refinement's change of K_T within the unit, cached per state.
//!
//! The second-order joint map makes the restoring force depend on the load at the joint
//! nodes (MODEL.md §5): the system keeps the end-node loads of the last load time
//! (`load` and `begin_unit` set them; every force, product and K_T uses them), and those
//! of the last K_T it assembled, which is what the unit's factorisation holds (the tangent
//! refinement's reference).

use std::cell::{Cell, RefCell};

use super::damping::DampingParams;
use super::damping::{self, DampingError};
use super::ends::JointLoads;
use super::model::{Frozen, MechanismInputs, MechanismModel};
use super::observed::{self, ObservedStresses};
use super::stress::ElementStress;
use super::tangent_change::TangentChange;
use crate::solve::matrix::SymMatrix;
use crate::solve::system::{Dynamic, System};

pub struct MechanismSystem {
    pub model: MechanismModel,
    pub frozen: Frozen,
    /// ΔK = K_T(q) − K_T(q_ref) at the last states it was applied at (the tangent
    /// refinement's products).
    tangent_change: RefCell<TangentChange>,
    /// The elements' N and stresses at the last state a lockstep batch prepared them for
    /// (what the recorder reads; [`super::observed`]).
    observed: RefCell<ObservedStresses>,
    /// Each limb's load at its end nodes at the last load time.
    loads: JointLoads,
    /// The same at the last K_T assembled.
    tangent_loads: Cell<JointLoads>,
    /// A load vector for `begin_unit`, which needs only the end-node loads.
    scratch: Vec<f64>,
    /// a_M (1/s) and a_K (s) of C = a_M M + a_K K_L.
    pub a_m: f64,
    pub a_k: f64,
    /// The integrator's D, once it has said ([`System::set_dynamic`]): every unit's
    /// elements pre-sum it.
    dynamic: Option<Dynamic>,
}

impl MechanismSystem {
    /// The system at t = 0; fails only when modal damping finds too few modes.
    pub fn new(inputs: &MechanismInputs, damping: &DampingParams) -> Result<Self, DampingError> {
        Self::from_model(MechanismModel::new(inputs), damping)
    }

    /// The system of a model already built (e.g. for its modes).
    pub fn from_model(
        model: MechanismModel,
        damping: &DampingParams,
    ) -> Result<Self, DampingError> {
        let rayleigh = damping::coefficients(damping, &model)?;
        Ok(Self::with_rayleigh(model, rayleigh))
    }

    /// The system of a built model with its Rayleigh coefficients (a_M, a_K) already known.
    pub fn with_rayleigh(model: MechanismModel, (a_m, a_k): (f64, f64)) -> Self {
        let pose = model.pose(0.0);
        let frozen = model.freeze(&pose);
        let loads = model.joint_loads(&frozen, &pose);
        let model_n_dof = model.n_dof();
        MechanismSystem {
            model,
            frozen,
            tangent_change: RefCell::default(),
            observed: RefCell::default(),
            loads,
            tangent_loads: Cell::new(loads),
            scratch: vec![0.0; model_n_dof],
            a_m,
            a_k,
            dynamic: None,
        }
    }
}

impl MechanismSystem {
    /// The D its elements pre-sum, once the integrator has said it.
    pub fn dynamic(&self) -> Option<Dynamic> {
        self.dynamic
    }

    /// Each limb's load at its end nodes at the last load time (what the restoring force
    /// of the second-order joint map subtracts).
    pub fn joint_loads(&self) -> &JointLoads {
        &self.loads
    }

    /// The end-node loads of a load computed for this system elsewhere (the lockstep
    /// batch's lane load, `fem::load_lanes`), as `System::load` keeps them.
    pub(super) fn set_joint_loads(&mut self, loads: JointLoads) {
        self.loads = loads;
    }

    /// Notes that the K_T just assembled (outside `tangent`: the lockstep assembly) used
    /// this unit's end-node loads, as `tangent` does.
    pub(super) fn note_tangent_loads(&self) {
        self.tangent_loads.set(self.loads);
    }

    /// `visit(limb, N, stresses)` for every element at the state `q`, limb by limb in
    /// element order (prepared by a lockstep batch, or computed here).
    pub fn visit_element_stresses(&self, q: &[f64], visit: impl FnMut(usize, f64, ElementStress)) {
        let cache = self.observed.borrow();
        observed::visit_element_stresses(&self.frozen, self.model.nonlinear, &cache, q, visit);
    }

    /// Where a lockstep batch leaves this case's element stresses of a state.
    pub fn observed(&self) -> &RefCell<ObservedStresses> {
        &self.observed
    }

    /// How many of the tangent refinement's products computed their state afresh
    /// ([`TangentChange::fresh_passes`]).
    pub fn tangent_change_fresh_passes(&self) -> u64 {
        self.tangent_change.borrow().fresh_passes()
    }

    /// The tangent-change cache, the end-node loads of now and those of the K_T
    /// factorised (the two states' loads of `tangent_change_mul`).
    pub(super) fn tangent_change_parts(&self) -> (&RefCell<TangentChange>, JointLoads) {
        (&self.tangent_change, self.tangent_loads.get())
    }
}

impl System for MechanismSystem {
    fn n_dof(&self) -> usize {
        self.model.n_dof()
    }

    fn structure(&self) -> Vec<(usize, usize)> {
        let mut entries = Vec::new();
        for limb in &self.frozen.limbs {
            for e in &limb.elements {
                for a in 0..e.map.n {
                    for b in 0..e.map.n {
                        entries.push((e.map.cols[a], e.map.cols[b]));
                    }
                }
            }
        }
        let p = self.model.layout.platform();
        for i in p.clone() {
            for j in p.clone() {
                entries.push((i, j));
            }
        }
        entries
    }

    fn nonlinear(&self) -> bool {
        self.model.nonlinear
    }

    fn set_dynamic(&mut self, d: Dynamic) {
        self.dynamic = Some(d);
        self.frozen.presum(d);
    }

    fn begin_unit(&mut self, t: f64) {
        let pose = self.model.pose(t);
        self.model.refreeze(&mut self.frozen, &pose);
        if let Some(d) = self.dynamic {
            self.frozen.presum(d);
        }
        self.loads = self.model.load(&self.frozen, &pose, &mut self.scratch);
        self.tangent_change.get_mut().invalidate();
        self.observed.get_mut().invalidate();
    }

    fn mass(&self, sink: &mut SymMatrix) {
        self.model.mass(&self.frozen, sink);
    }

    fn linear_stiffness(&self, sink: &mut SymMatrix) {
        self.model.linear_stiffness(&self.frozen, sink);
    }

    fn rayleigh(&self) -> (f64, f64) {
        (self.a_m, self.a_k)
    }

    fn tangent(&self, q: &[f64], sink: &mut SymMatrix) {
        self.model.tangent(&self.frozen, q, &self.loads, sink);
        self.tangent_loads.set(self.loads);
    }

    fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        self.model.internal_force(&self.frozen, q, &self.loads, out);
    }

    fn tangent_mul(&self, q: &[f64], x: &[f64], out: &mut [f64]) {
        self.model.tangent_mul(&self.frozen, q, &self.loads, x, out);
    }

    fn restoring_force(
        &self,
        q: &[f64],
        _: &SymMatrix,
        d: Dynamic,
        out: &mut [f64],
        _: &mut [f64],
    ) {
        // Recorded for the tangent refinement's next product (fem::states).
        let mut cache = self.tangent_change.borrow_mut();
        let states = cache.recorder(&self.frozen, q, &self.loads);
        self.model
            .restoring_force(&self.frozen, q, &self.loads, d, out, states);
    }

    fn tangent_change_mul(
        &self,
        q: &[f64],
        q_ref: &[f64],
        x: &[f64],
        out: &mut [f64],
        _: &mut [f64],
    ) {
        let mut cache = self.tangent_change.borrow_mut();
        let loads = (&self.loads, &self.tangent_loads.get());
        cache.mul(&self.model, &self.frozen, q, q_ref, loads, x, out);
    }

    fn load(&mut self, t: f64, out: &mut [f64]) {
        let pose = self.model.pose(t);
        self.loads = self.model.load(&self.frozen, &pose, out);
    }
}
