//! ΔK x = (K_T(q) − K_T(q_ref)) x of W mechanisms of one mesh at once, each value a lane:
//! the tangent refinement's products ([`super::tangent_change`]) with one lane pass per
//! limb ([`super::tangent_change_pass`]) and its caches and per-end parts here: e(q), H q,
//! J x, Jᵀ f and H : f_net on lanes ([`super::joint_lanes`]). Each lane's reference state
//! (its unit's factorised K_T) is its own system's scalar cache, copied into the lanes
//! when it changes; the current state is computed in lanes at a new q. Every addition
//! happens in the scalar order, so lane l is bit for bit case l's `tangent_change_mul`
//! (tests/lanes.rs).

use super::joint::MAX_JOINT_VARS;
use super::joint_lanes::{Contracted, JointAtLanes, JointLanes, to_global, to_local};
use super::pass_lanes::LimbLanes;
use super::states::{Key, StatesLanes};
use super::system::MechanismSystem;
use super::tangent_change_pass::{EndLanes, pass};
use crate::solve::lanes::{LaneVec, Lanes, array_of};

/// A second-order limb's ends at one state on lanes (`tangent_change::Ends` per lane, but
/// for the offsets, which the pass reads at the current state only: `ChangeLanes::offsets`).
#[derive(Debug, Clone, Copy)]
struct EndsLanes<const W: usize> {
    at: [JointAtLanes<W>; 2],
    stiffness: [Contracted<W>; 2],
}

impl<const W: usize> EndsLanes<W> {
    const ZERO: Self = EndsLanes {
        at: [JointAtLanes::ZERO; 2],
        stiffness: [[[[0.0; W]; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 2],
    };
}

/// The batch's ΔK caches for one time unit: every element's states in lanes, and per
/// lane the ends at both states and the key of the current one.
#[derive(Debug, Clone)]
pub struct ChangeLanes<const W: usize> {
    /// Per limb, per element.
    states: Vec<Vec<StatesLanes<W>>>,
    current: [Key; W],
    /// Per limb, its ends on lanes (second-order limbs), at the current state and at the
    /// reference.
    current_ends: Vec<Option<EndsLanes<W>>>,
    reference_ends: Vec<Option<EndsLanes<W>>>,
    /// Per limb, the current ends' offsets Λ e(q) in the limb frame.
    offsets: Vec<EndLanes<W>>,
    /// Per limb, the current ends' forces at their end nodes as the restoring force left
    /// them, their stiffness due from these when `stiffness_due`.
    forces: Vec<EndLanes<W>>,
    stiffness_due: bool,
    /// Whether the restoring force records the current states here (set by the first
    /// product: a batch without tangent vectors records nothing).
    recording: bool,
    /// Products that computed the lanes' current states afresh.
    fresh_passes: u64,
    /// Lanes whose reference is not yet in the lanes this unit.
    stale: [bool; W],
    q: LaneVec<W>,
    x: LaneVec<W>,
    out: LaneVec<W>,
}

impl<const W: usize> ChangeLanes<W> {
    /// Empty caches for limbs of this shape, their ends `ends`, and n DOFs.
    pub fn new(limbs: &[LimbLanes<W>], ends: &[Option<[JointLanes<W>; 2]>], n: usize) -> Self {
        let no_ends: Vec<Option<EndsLanes<W>>> = ends
            .iter()
            .map(|e| e.as_ref().map(|_| EndsLanes::ZERO))
            .collect();
        ChangeLanes {
            states: limbs
                .iter()
                .map(|l| vec![StatesLanes::ZERO; l.elements.len()])
                .collect(),
            current: std::array::from_fn(|_| Key::default()),
            current_ends: no_ends.clone(),
            reference_ends: no_ends,
            offsets: vec![[[[0.0; W]; 6]; 2]; limbs.len()],
            forces: vec![[[[0.0; W]; 6]; 2]; limbs.len()],
            stiffness_due: false,
            recording: false,
            fresh_passes: 0,
            stale: [true; W],
            q: LaneVec::zeros(n),
            x: LaneVec::zeros(n),
            out: LaneVec::zeros(n),
        }
    }

    /// A new unit: no state held.
    pub fn invalidate(&mut self) {
        self.current.iter_mut().for_each(Key::clear);
        self.stale = [true; W];
    }

    /// How many products computed the lanes' current states afresh, not from the cache
    /// or a restoring force's record.
    pub fn fresh_passes(&self) -> u64 {
        self.fresh_passes
    }

    /// Whether the restoring force is to record its states ([`Self::record_ends`],
    /// [`Self::record_keys`]; the elements' into [`Self::states_of`]).
    pub(super) fn recording(&self) -> bool {
        self.recording
    }

    /// Limb i's element states, for a restoring force to record the current ones.
    pub(super) fn states_of(&mut self, limb: usize) -> &mut [StatesLanes<W>] {
        &mut self.states[limb]
    }

    /// Limb i's ends at the restoring force's state: e and H q, Λ e in the limb frame,
    /// and the end elements' forces at their end nodes.
    pub(super) fn record_ends(
        &mut self,
        limb: usize,
        at: [JointAtLanes<W>; 2],
        offsets: EndLanes<W>,
        forces: EndLanes<W>,
    ) {
        if let Some(now) = &mut self.current_ends[limb] {
            now.at = at;
        }
        self.offsets[limb] = offsets;
        self.forces[limb] = forces;
    }

    /// After a restoring force recorded every limb at q (lane l system l's state, with
    /// its end-node loads): the current state of every lane, the joint stiffness due.
    pub(super) fn record_keys(&mut self, systems: [&MechanismSystem; W], q: &[Lanes<W>]) {
        for (l, key) in self.current.iter_mut().enumerate() {
            key.set_from(q.iter().map(|v| v[l]), systems[l].joint_loads());
        }
        self.stiffness_due = true;
    }

    /// Each reference the lanes do not hold copied in from its system's scalar cache.
    fn take_references(&mut self, systems: [&MechanismSystem; W], q_ref: [&[f64]; W]) {
        for (l, system) in systems.iter().enumerate() {
            let (cache, loads_ref) = system.tangent_change_parts();
            let mut cache = cache.borrow_mut();
            let changed = cache.reference_at(&system.frozen, q_ref[l], &loads_ref);
            if !(changed || self.stale[l]) {
                continue;
            }
            self.stale[l] = false;
            let (entries, ends) = cache.reference();
            let states = self.states.iter_mut().flatten();
            for (s, entry) in states.zip(entries) {
                s.then_n[l] = entry.reference.n;
                for i in 0..12 {
                    s.then_b[i][l] = entry.reference.b[i];
                }
                s.ea_l[l] = entry.ea_l;
            }
            for (lanes, end) in self.reference_ends.iter_mut().zip(ends) {
                if let (Some(lanes), Some(end)) = (lanes, end) {
                    for j in 0..2 {
                        lanes.at[j].set_lane(l, &end.state.at[j]);
                        for (row, from) in lanes.stiffness[j].iter_mut().zip(&end.stiffness[j]) {
                            for (v, f) in row.iter_mut().zip(from) {
                                v[l] = *f;
                            }
                        }
                    }
                }
            }
        }
    }

    /// `out[l] = (K_T(q[l]) − K_T(q_ref[l])) x[l]` for every lane whose `x[l]` and
    /// `out[l]` are given, with lane l's frozen unit (`limbs` its lanes) and end-node
    /// loads, bit for bit lane l's `tangent_change_mul`. On x86-64 with AVX2 the whole
    /// product is compiled for it (its per-end lane terms too, not only the pass; no FMA,
    /// so the same bits).
    pub fn mul(
        &mut self,
        unit: (&[LimbLanes<W>], &[Option<[JointLanes<W>; 2]>]),
        systems: [&MechanismSystem; W],
        states: ([&[f64]; W], [&[f64]; W]),
        x: [Option<&[f64]>; W],
        out: [Option<&mut [f64]>; W],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.mul_avx2(unit, systems, states, x, out) };
        }
        self.mul_any(unit, systems, states, x, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn mul_avx2(
        &mut self,
        unit: (&[LimbLanes<W>], &[Option<[JointLanes<W>; 2]>]),
        systems: [&MechanismSystem; W],
        states: ([&[f64]; W], [&[f64]; W]),
        x: [Option<&[f64]>; W],
        out: [Option<&mut [f64]>; W],
    ) {
        self.mul_any(unit, systems, states, x, out)
    }

    #[inline(always)]
    fn mul_any(
        &mut self,
        (limbs, ends): (&[LimbLanes<W>], &[Option<[JointLanes<W>; 2]>]),
        systems: [&MechanismSystem; W],
        (q, q_ref): ([&[f64]; W], [&[f64]; W]),
        x: [Option<&[f64]>; W],
        out: [Option<&mut [f64]>; W],
    ) {
        self.take_references(systems, q_ref);
        let which: [bool; W] = std::array::from_fn(|l| x[l].is_some());
        self.recording = true;
        let fresh =
            (0..W).any(|l| which[l] && !self.current[l].holds(q[l], systems[l].joint_loads()));
        if !fresh && self.stiffness_due {
            for (i, (limb, ends)) in limbs.iter().zip(ends).enumerate() {
                if let (Some(joints), Some(now)) = (ends, &mut self.current_ends[i]) {
                    stiffness(
                        limb,
                        joints,
                        i,
                        &self.forces[i],
                        systems,
                        &mut now.stiffness,
                    );
                }
            }
        }
        // A fresh pass computes the stiffness from its own forces.
        self.stiffness_due = false;
        self.fresh_passes += u64::from(fresh);
        for l in 0..W {
            for (i, v) in self.x.iter_mut().enumerate() {
                v[l] = x[l].map_or(0.0, |x| x[i]);
            }
            if fresh {
                for (v, q) in self.q.iter_mut().zip(q[l]) {
                    v[l] = *q;
                }
            }
        }
        self.out.fill([0.0; W]);
        for (i, limb) in limbs.iter().enumerate() {
            self.limb(limb, ends[i].as_ref(), i, systems, fresh);
        }
        for (l, o) in out.into_iter().enumerate() {
            if let Some(o) = o {
                for (o, v) in o.iter_mut().zip(self.out.iter()) {
                    *o = v[l];
                }
            }
        }
        if fresh {
            // A fresh pass wrote every lane's current state: the lanes given hold theirs
            // now, the others none.
            for (l, key) in self.current.iter_mut().enumerate() {
                match which[l] {
                    true => key.set(q[l], systems[l].joint_loads()),
                    false => key.clear(),
                }
            }
        }
    }

    /// Limb i's element pass and, under the second-order map (`joints`), its end terms,
    /// in lanes (`self.q` holds the state when `fresh`, `self.x` the directions).
    #[inline(always)]
    fn limb(
        &mut self,
        limb: &LimbLanes<W>,
        joints: Option<&[JointLanes<W>; 2]>,
        i: usize,
        systems: [&MechanismSystem; W],
        fresh: bool,
    ) {
        let inputs = (&self.q[..], &self.x[..]);
        let states = &mut self.states[i];
        let Some(joints) = joints else {
            pass(limb, states, inputs, fresh, None, &mut self.out);
            return;
        };
        let (Some(now), Some(then)) = (&mut self.current_ends[i], &self.reference_ends[i]) else {
            unreachable!("a second-order limb's ends are kept at both states");
        };
        let frame = &limb.frame;
        if fresh {
            // The ends at the new state (their stiffness follows from the pass).
            now.at = [joints[0].at(&self.q), joints[1].at(&self.q)];
            self.offsets[i] = [
                to_local(frame, &now.at[0].offset),
                to_local(frame, &now.at[1].offset),
            ];
        }
        let mut px: [EndLanes<W>; 2] = [[[[0.0; W]; 6]; 2]; 2];
        for (k, ends) in [&*now, then].into_iter().enumerate() {
            for j in 0..2 {
                px[k][j] = to_local(frame, &joints[j].jacobian_mul(&ends.at[j], &self.x));
            }
        }
        let ends = Some((&self.offsets[i], &px));
        let (forces, products) = pass(limb, states, inputs, fresh, ends, &mut self.out);
        if fresh {
            stiffness(limb, joints, i, &forces, systems, &mut now.stiffness);
        }
        let out = &mut self.out;
        for (j, end) in joints.iter().enumerate() {
            let f_now = to_global(frame, &products[0][j]);
            let global_then = to_global(frame, &products[1][j]);
            let f_then: [Lanes<W>; 6] = array_of(|r| array_of(|w| -global_then[r][w]));
            for (at, f) in [(&now.at[j], &f_now), (&then.at[j], &f_then)] {
                let terms = end.jacobian_transpose(at, f);
                for v in 0..end.n {
                    let o = &mut out[end.cols[v]];
                    for l in 0..W {
                        o[l] += terms[v][l];
                    }
                }
            }
            let y = end.vars(&self.x);
            let (s_now, s_then) = (&now.stiffness[j], &then.stiffness[j]);
            for a in 0..end.n {
                let mut sum = [-0.0; W];
                for b in 0..end.n {
                    for l in 0..W {
                        sum[l] += (s_now[a][b][l] - s_then[a][b][l]) * y[b][l];
                    }
                }
                let o = &mut out[end.cols[a]];
                for l in 0..W {
                    o[l] += sum[l];
                }
            }
        }
    }
}

/// Limb i's joint stiffness `H : f_net` at both ends on lanes from its end elements'
/// forces there (local), lane l with system l's end-node loads, into `into`.
#[inline(always)]
fn stiffness<const W: usize>(
    limb: &LimbLanes<W>,
    joints: &[JointLanes<W>; 2],
    i: usize,
    forces: &EndLanes<W>,
    systems: [&MechanismSystem; W],
    into: &mut [Contracted<W>; 2],
) {
    for (j, into) in into.iter_mut().enumerate() {
        let f = to_global(&limb.frame, &forces[j]);
        let f_net: [Lanes<W>; 6] =
            array_of(|r| array_of(|l| f[r][l] - systems[l].joint_loads()[i][j][r]));
        joints[j].contract_into(&f_net, into);
    }
}
