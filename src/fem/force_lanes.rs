//! The restoring force f_int(q) − (Q(q) − Q) + D q of W mechanisms of one mesh at once,
//! each value a lane: [`super::model::MechanismModel::restoring_force`] with the element passes on W
//! lanes ([`LimbLanes::add_restoring_force`]) and the joint map's per-end parts (e(q),
//! H q and (H q)ᵀ f_net) on lanes too ([`super::joint_lanes`]). Every addition into the
//! force happens in the scalar order, so lane l's
//! force is bit for bit case l's own (issue 18's lockstep integrator, docs/LOCKSTEP.md).
//! Built once per time unit from the frozen systems; the `LaneSystem` of a mechanism,
//! which also prepares the recorder's element stresses at each converged state
//! ([`super::stress_lanes`], kept in each system's [`super::observed`] values).

use super::assembly_lanes::AssemblyLanes;
use super::joint_lanes::{JointLanes, to_global, to_local};
use super::observed::ObservedStresses;
use super::pass_lanes::LimbLanes;
use super::stress_lanes::StressLanes;
use super::system::MechanismSystem;
use super::tangent_change_lanes::ChangeLanes;
use crate::mechanism::geometry::LIMBS;
use crate::mechanism::kinematics::Pose;
use crate::solve::lanes::{LaneVec, Lanes, array_of};
use crate::solve::lockstep::LaneSystem;
use crate::solve::lockstep::unit::LaneMatrix;
use crate::solve::system::Dynamic;

/// A unit's frozen mechanisms of one mesh as lanes.
#[derive(Debug, Clone)]
pub struct MechanismLanes<const W: usize> {
    pub(super) limbs: Vec<LimbLanes<W>>,
    /// The tangent refinement's ΔK caches (`fem::tangent_change_lanes`).
    change: ChangeLanes<W>,
    /// The unit assembly's positions (`fem::assembly_lanes`).
    assembly: AssemblyLanes<W>,
    /// Each limb's two ends under the second-order joint map, on lanes.
    ends: Vec<Option<[JointLanes<W>; 2]>>,
    hidden_dofs: [[usize; 3]; LIMBS],
    platform_start: usize,
    hidden_mass: [Lanes<W>; LIMBS],
    platform_mass: Lanes<W>,
    platform_inertia: [[Lanes<W>; 3]; 3],
    /// One limb's element forces and stresses on lanes for the observers (`fem::stress_lanes`).
    locals: Vec<StressLanes<W>>,
    /// One limb's element accelerations on lanes, and the load Q (`fem::load_lanes`).
    pub(super) accelerations: Vec<[Lanes<W>; 12]>,
    pub(super) q_load: LaneVec<W>,
}

impl<const W: usize> MechanismLanes<W> {
    /// `None` unless the W systems share one mesh and are nonlinear (the lane element
    /// kernel is the nonlinear one).
    pub fn of(systems: [&MechanismSystem; W]) -> Option<Self> {
        let first = &systems[0];
        let limbs = (0..LIMBS)
            .map(|i| LimbLanes::of(systems.map(|s| &s.frozen.limbs[i])))
            .collect::<Option<Vec<_>>>()?;
        let ends = (0..LIMBS)
            .map(|i| {
                let joints = systems.map(|s| s.frozen.limbs[i].joints.as_ref());
                if joints.iter().all(Option::is_none) {
                    return Some(None);
                }
                let joints = joints.iter().copied().collect::<Option<Vec<_>>>()?;
                let end = |j: usize| JointLanes::of(std::array::from_fn(|l| &joints[l][j]));
                Some(Some([end(0)?, end(1)?]))
            })
            .collect::<Option<Vec<_>>>()?;
        let mut lanes = MechanismLanes {
            change: ChangeLanes::new(&limbs, &ends, first.model.n_dof()),
            ends,
            assembly: AssemblyLanes::default(),
            limbs,
            hidden_dofs: std::array::from_fn(|i| first.frozen.limbs[i].hidden_dofs),
            platform_start: first.model.layout.platform().start,
            hidden_mass: [[0.0; W]; LIMBS],
            platform_mass: [0.0; W],
            platform_inertia: [[[0.0; W]; 3]; 3],
            locals: Vec::new(),
            accelerations: Vec::new(),
            q_load: LaneVec::zeros(first.model.n_dof()),
        };
        lanes.refresh(systems).then_some(lanes)
    }

    /// Writes a new unit's frozen systems into these lanes in place; false when they do
    /// not share these lanes' mesh or are not nonlinear.
    pub fn refresh(&mut self, systems: [&MechanismSystem; W]) -> bool {
        let first = &systems[0].model;
        let same = systems.iter().all(|s| {
            s.model.nonlinear
                && s.model.second_order() == first.second_order()
                && s.model.layout.platform().start == self.platform_start
                && (0..LIMBS).all(|i| s.frozen.limbs[i].hidden_dofs == self.hidden_dofs[i])
        });
        if !same {
            return false;
        }
        for (i, limb) in self.limbs.iter_mut().enumerate() {
            if !limb.refresh(systems.map(|s| &s.frozen.limbs[i])) {
                return false;
            }
            let joints = systems.map(|s| s.frozen.limbs[i].joints.as_ref());
            let fits = match &mut self.ends[i] {
                None => joints.iter().all(Option::is_none),
                Some(ends) => {
                    joints.iter().all(Option::is_some) && {
                        let of = |j: usize| std::array::from_fn(|l| &joints[l].unwrap()[j]);
                        ends[0].refresh(of(0)) && ends[1].refresh(of(1))
                    }
                }
            };
            if !fits {
                return false;
            }
        }
        self.change.invalidate();
        for (w, s) in systems.iter().enumerate() {
            for i in 0..LIMBS {
                self.hidden_mass[i][w] = s.frozen.limbs[i].hidden_mass;
            }
            self.platform_mass[w] = s.model.platform_mass;
            for k in 0..3 {
                for m in 0..3 {
                    self.platform_inertia[k][m][w] = s.frozen.platform_inertia[k][m];
                }
            }
        }
        true
    }

    /// `out = f_int(q) − (Q(q) − Q) + D q` per lane, lane l with system l's frozen unit,
    /// end-node loads and `d[l]`; once the tangent's products ask, the elements' states
    /// and the ends recorded at q for them ([`super::states`]). On x86-64 with AVX2 the
    /// whole force is compiled for it (its ends' lane terms too, not only the element
    /// pass; no FMA, so the same bits).
    pub fn restoring_force(
        &mut self,
        systems: [&MechanismSystem; W],
        q: &[Lanes<W>],
        d: [Dynamic; W],
        out: &mut [Lanes<W>],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.restoring_force_avx2(systems, q, d, out) };
        }
        self.restoring_force_any(systems, q, d, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn restoring_force_avx2(
        &mut self,
        systems: [&MechanismSystem; W],
        q: &[Lanes<W>],
        d: [Dynamic; W],
        out: &mut [Lanes<W>],
    ) {
        self.restoring_force_any(systems, q, d, out)
    }

    #[inline(always)]
    fn restoring_force_any(
        &mut self,
        systems: [&MechanismSystem; W],
        q: &[Lanes<W>],
        d: [Dynamic; W],
        out: &mut [Lanes<W>],
    ) {
        out.fill([0.0; W]);
        // The element passes apply the D each lane's elements pre-summed: it must be d.
        for (system, d) in systems.iter().zip(&d) {
            assert_eq!(
                system.dynamic(),
                Some(*d),
                "a lane's elements pre-summed another D"
            );
        }
        let recording = self.change.recording();
        for (i, limb) in self.limbs.iter().enumerate() {
            let states = recording.then(|| self.change.states_of(i));
            let Some(ends) = &self.ends[i] else {
                limb.add_restoring_force(q, None, out, states);
                continue;
            };
            // Each lane's ends at q: e(z) and H z, and e in the limb frame.
            let frame = &limb.frame;
            let at = [ends[0].at(q), ends[1].at(q)];
            let offsets = [
                to_local(frame, &at[0].offset),
                to_local(frame, &at[1].offset),
            ];
            let end_forces = limb.add_restoring_force(q, Some(&offsets), out, states);
            for (j, end) in ends.iter().enumerate() {
                let global = to_global(frame, &end_forces[j]);
                let f_net: [Lanes<W>; 6] =
                    array_of(|r| array_of(|l| global[r][l] - systems[l].joint_loads()[i][j][r]));
                let terms = end.jacobian_transpose(&at[j], &f_net);
                for v in 0..end.n {
                    let o = &mut out[end.cols[v]];
                    for l in 0..W {
                        o[l] += terms[v][l];
                    }
                }
            }
            if recording {
                self.change.record_ends(i, at, offsets, end_forces);
            }
        }
        if recording {
            self.change.record_keys(systems, q);
        }
        self.add_lumped_mass(d.map(|d| d.d_m), q, out);
    }

    /// The tangent refinement's lane products that computed their state afresh
    /// ([`ChangeLanes::fresh_passes`]).
    pub fn tangent_change_fresh_passes(&self) -> u64 {
        self.change.fresh_passes()
    }

    /// Each lane `live[l]`'s element forces and stresses at its state (lane l of `q`)
    /// into system l's observed values, tagged by that state.
    pub fn prepare_observation(
        &mut self,
        systems: [&MechanismSystem; W],
        q: &[Lanes<W>],
        live: [bool; W],
    ) {
        let mut caches: [std::cell::RefMut<'_, ObservedStresses>; W] =
            systems.map(|s| s.observed().borrow_mut());
        for (l, cache) in caches.iter_mut().enumerate() {
            if live[l] {
                cache.begin(q.iter().map(|x| x[l]));
            }
        }
        let (limbs, ends, locals) = (&self.limbs, &self.ends, &mut self.locals);
        for (i, limb) in limbs.iter().enumerate() {
            let offsets = ends[i].as_ref().map(|ends| {
                let frame = &limb.frame;
                [
                    to_local(frame, &ends[0].at(q).offset),
                    to_local(frame, &ends[1].at(q).offset),
                ]
            });
            locals.resize(limb.elements.len(), StressLanes::ZERO);
            limb.element_stresses(q, offsets.as_ref(), locals);
            for (l, cache) in caches.iter_mut().enumerate() {
                if live[l] {
                    for element in locals.iter() {
                        let (n, stress) = element.lane(l);
                        cache.push(n, stress);
                    }
                }
            }
        }
    }

    /// `out += d_m M_lumped q` per lane (the scalar `lumped_mass_mul`'s order).
    #[inline(always)]
    fn add_lumped_mass(&self, d_m: Lanes<W>, x: &[Lanes<W>], out: &mut [Lanes<W>]) {
        for (i, dofs) in self.hidden_dofs.iter().enumerate() {
            for &h in dofs {
                for w in 0..W {
                    out[h][w] += d_m[w] * self.hidden_mass[i][w] * x[h][w];
                }
            }
        }
        let p = self.platform_start;
        for k in 0..3 {
            let i = &self.platform_inertia[k];
            for w in 0..W {
                out[p + k][w] += d_m[w] * self.platform_mass[w] * x[p + k][w];
                out[p + 3 + k][w] += d_m[w]
                    * (i[0][w] * x[p + 3][w] + i[1][w] * x[p + 4][w] + i[2][w] * x[p + 5][w]);
            }
        }
    }
}

impl<const W: usize> LaneSystem<W> for MechanismSystem {
    type UnitLanes = MechanismLanes<W>;

    fn unit_lanes(slot: &mut Option<MechanismLanes<W>>, systems: [&Self; W]) {
        let refreshed = slot.as_mut().is_some_and(|lanes| lanes.refresh(systems));
        if !refreshed {
            *slot = MechanismLanes::of(systems);
        }
    }

    fn restoring_force_lanes(
        unit: &mut MechanismLanes<W>,
        systems: [&Self; W],
        q: &[Lanes<W>],
        d: [Dynamic; W],
        out: &mut [Lanes<W>],
    ) {
        unit.restoring_force(systems, q, d, out);
    }

    fn assemble_unit_lanes(
        unit: &mut MechanismLanes<W>,
        systems: [&Self; W],
        q: [&[f64]; W],
        matrices: (LaneMatrix<'_, W>, LaneMatrix<'_, W>, LaneMatrix<'_, W>),
    ) -> bool {
        let MechanismLanes {
            limbs, assembly, ..
        } = unit;
        assembly.assemble(limbs, systems, q, matrices)
    }

    fn tangent_change_lanes(
        unit: &mut MechanismLanes<W>,
        systems: [&Self; W],
        states: ([&[f64]; W], [&[f64]; W]),
        x: [Option<&[f64]>; W],
        out: [Option<&mut [f64]>; W],
    ) -> bool {
        let MechanismLanes {
            limbs,
            change,
            ends,
            ..
        } = unit;
        change.mul((limbs, ends), systems, states, x, out);
        true
    }

    fn load_lanes(
        unit: &mut MechanismLanes<W>,
        systems: &mut [&mut Self; W],
        t: f64,
        mut out: [Option<&mut [f64]>; W],
    ) -> bool {
        let poses: [Pose; W] = std::array::from_fn(|l| systems[l].model.pose(t));
        let loads = unit.load(systems.each_ref().map(|s| &**s), poses.each_ref());
        for (l, out) in out.iter_mut().enumerate() {
            if let Some(out) = out {
                out.iter_mut()
                    .zip(unit.q_load.iter())
                    .for_each(|(o, v)| *o = v[l]);
                systems[l].set_joint_loads(loads[l]);
            }
        }
        true
    }

    fn prepare_observation_lanes(
        unit: &mut MechanismLanes<W>,
        systems: [&Self; W],
        q: &[Lanes<W>],
        live: [bool; W],
    ) {
        unit.prepare_observation(systems, q, live);
    }
}
