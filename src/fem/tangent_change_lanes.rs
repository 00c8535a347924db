//! ΔK x = (K_T(q) − K_T(q_ref)) x of W mechanisms of one mesh at once, each value a lane:
//! the tangent refinement's products ([`super::tangent_change`]) with one lane pass per
//! limb ([`super::tangent_change_pass`]) and its caches and per-lane parts here. The
//! per-end parts (e(q), H q, J x, Jᵀ f, H : f_net) run per lane in the scalar code. Each
//! lane's reference state (its unit's factorised K_T) is its own system's scalar cache,
//! copied into the lanes when it changes; the current state is computed in the pass at a
//! new q. Every addition happens in the scalar order, so lane l is bit for bit case l's
//! `tangent_change_mul` (tests/lanes.rs).

use super::joint::{JointQuadratic, MAX_JOINT_VARS, to_global, to_local};
use super::pass_lanes::LimbLanes;
use super::system::MechanismSystem;
use super::tangent_change::{Ends, Key};
use super::tangent_change_pass::{EndLanes, StatesLanes, pass};
use crate::mechanism::geometry::LIMBS;
use crate::solve::lanes::LaneVec;

/// The batch's ΔK caches for one time unit: every element's states in lanes, and per
/// lane the ends at both states and the key of the current one.
#[derive(Debug, Clone)]
pub struct ChangeLanes<const W: usize> {
    /// Per limb, per element.
    states: Vec<Vec<StatesLanes<W>>>,
    current: [Key; W],
    current_ends: [[Option<Ends>; LIMBS]; W],
    reference_ends: [[Option<Ends>; LIMBS]; W],
    /// Lanes whose reference is not yet in the lanes this unit.
    stale: [bool; W],
    q: LaneVec<W>,
    x: LaneVec<W>,
    out: LaneVec<W>,
}

impl<const W: usize> ChangeLanes<W> {
    /// Empty caches for limbs of this shape and n DOFs.
    pub fn new(limbs: &[LimbLanes<W>], n: usize) -> Self {
        let zero = StatesLanes {
            now_b: [[0.0; W]; 12],
            then_b: [[0.0; W]; 12],
            now_n: [0.0; W],
            then_n: [0.0; W],
            ea_l: [0.0; W],
        };
        ChangeLanes {
            states: limbs
                .iter()
                .map(|l| vec![zero.clone(); l.elements.len()])
                .collect(),
            current: std::array::from_fn(|_| Key::default()),
            current_ends: [[None; LIMBS]; W],
            reference_ends: [[None; LIMBS]; W],
            stale: [true; W],
            q: LaneVec::zeros(n),
            x: LaneVec::zeros(n),
            out: LaneVec::zeros(n),
        }
    }

    /// A new unit: no state held.
    pub fn invalidate(&mut self) {
        self.current = std::array::from_fn(|_| Key::default());
        self.stale = [true; W];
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
            self.reference_ends[l].copy_from_slice(ends);
        }
    }

    /// `out[l] = (K_T(q[l]) − K_T(q_ref[l])) x[l]` for every lane whose `x[l]` and
    /// `out[l]` are given, with lane l's frozen unit (`limbs` its lanes) and end-node
    /// loads, bit for bit lane l's `tangent_change_mul`.
    pub fn mul(
        &mut self,
        limbs: &[LimbLanes<W>],
        systems: [&MechanismSystem; W],
        (q, q_ref): ([&[f64]; W], [&[f64]; W]),
        x: [Option<&[f64]>; W],
        out: [Option<&mut [f64]>; W],
    ) {
        self.take_references(systems, q_ref);
        let which: [bool; W] = std::array::from_fn(|l| x[l].is_some());
        let fresh =
            (0..W).any(|l| which[l] && !self.current[l].holds(q[l], systems[l].joint_loads()));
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
            self.limb(limb, i, systems, q, x, fresh);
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
                    false => *key = Key::default(),
                }
            }
        }
    }

    /// Limb i's element pass in lanes and each given lane's end terms.
    fn limb(
        &mut self,
        limb: &LimbLanes<W>,
        i: usize,
        systems: [&MechanismSystem; W],
        q: [&[f64]; W],
        x: [Option<&[f64]>; W],
        fresh: bool,
    ) {
        let frozen = systems.map(|s| &s.frozen.limbs[i]);
        let joints: [Option<&[JointQuadratic; 2]>; W] = frozen.map(|f| f.joints.as_ref());
        let given = |l: usize| joints[l].zip(x[l]);
        if fresh {
            for l in 0..W {
                // The ends at the new state (their stiffness follows from the pass).
                self.current_ends[l][i] = given(l).map(|(j, _)| Ends {
                    state: frozen[l].end_state(j, q[l]),
                    stiffness: [[[0.0; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 2],
                });
            }
        }
        let mut offsets: EndLanes<W> = [[[0.0; W]; 6]; 2];
        let mut px: [EndLanes<W>; 2] = [[[[0.0; W]; 6]; 2]; 2];
        for l in 0..W {
            let Some((joints, x)) = given(l) else {
                continue;
            };
            let states = [&self.current_ends[l][i], &self.reference_ends[l][i]];
            for (k, ends) in states.into_iter().enumerate() {
                let Some(ends) = ends else { continue };
                for j in 0..2 {
                    let y = joints[j].jacobian_mul(&ends.state.at[j], x);
                    let local = to_local(&frozen[l].frame, &y);
                    for r in 0..6 {
                        px[k][j][r][l] = local[r];
                        if k == 0 {
                            offsets[j][r][l] = ends.state.offset[j][r];
                        }
                    }
                }
            }
        }
        let second = joints[0].is_some();
        let (forces, products) = pass(
            limb,
            &mut self.states[i],
            (&self.q, &self.x),
            fresh,
            second.then_some((&offsets, &px)),
            &mut self.out,
        );
        for l in 0..W {
            let Some((joints, x)) = given(l) else {
                continue;
            };
            let (Some(now), Some(then)) =
                (&mut self.current_ends[l][i], &self.reference_ends[l][i])
            else {
                continue;
            };
            if fresh {
                let forces: [[f64; 6]; 2] =
                    std::array::from_fn(|j| std::array::from_fn(|r| forces[j][r][l]));
                let loads = &systems[l].joint_loads()[i];
                now.stiffness = frozen[l].joint_stiffness(joints, &forces, loads);
            }
            for j in 0..2 {
                let end = &joints[j];
                let column = |p: &EndLanes<W>| -> [f64; 6] { std::array::from_fn(|r| p[j][r][l]) };
                let f_now = to_global(&frozen[l].frame, &column(&products[0]));
                let f_then = to_global(&frozen[l].frame, &column(&products[1])).map(|v| -v);
                for (at, f) in [(&now.state.at[j], &f_now), (&then.state.at[j], &f_then)] {
                    let terms = end.jacobian_transpose(at, f);
                    for v in 0..end.n {
                        self.out[end.cols[v]][l] += terms[v];
                    }
                }
                let y = end.vars(x);
                for a in 0..end.n {
                    let s = |b: usize| now.stiffness[j][a][b] - then.stiffness[j][a][b];
                    self.out[end.cols[a]][l] += (0..end.n).map(|b| s(b) * y[b]).sum::<f64>();
                }
            }
        }
    }
}
