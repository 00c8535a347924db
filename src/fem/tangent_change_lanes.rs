//! ΔK x = (K_T(q) − K_T(q_ref)) x of W mechanisms of one mesh at once, each value a lane:
//! the tangent refinement's products ([`super::tangent_change`]) in one lane pass per limb.
//! The interior elements take (N − N_ref) G y + (EA/L)(b bᵀ − b_ref b_refᵀ) y; under the
//! second-order joint map the end elements take their full products at both states. The
//! per-end parts (e(q), H q, J x, Jᵀ f, H : f_net) run per lane in the scalar code. Each
//! lane's reference state (its unit's factorised K_T) is its own system's scalar cache,
//! copied into the lanes when it changes; the current state is computed in the pass at a
//! new q. Every addition happens in the scalar order, so lane l is bit for bit case l's
//! `tangent_change_mul` (tests/lanes.rs).

use super::element::{AXIAL_SELECTOR, GROUPS};
use super::ends::{end_of, node_rows};
use super::joint::{JointQuadratic, MAX_JOINT_VARS, to_global, to_local};
use super::pass_lanes::{ElementLanes, LimbLanes, group_mul};
use super::system::MechanismSystem;
use super::tangent_change::{Ends, Key};
use crate::mechanism::geometry::LIMBS;
use crate::solve::lanes::{LaneVec, Lanes};

type Vec12<const W: usize> = [Lanes<W>; 12];
/// An end node's six values on W lanes, for each of a limb's two ends.
type EndLanes<const W: usize> = [[Lanes<W>; 6]; 2];

/// One element's N and b at both states, and its EA/L, on W lanes.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct StatesLanes<const W: usize> {
    now_b: Vec12<W>,
    then_b: Vec12<W>,
    now_n: Lanes<W>,
    then_n: Lanes<W>,
    ea_l: Lanes<W>,
}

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

/// One limb's element pass of ΔK in lanes (the scalar `TangentChange::mul` kernel): the
/// current states from q at a fresh state; with `ends` (the second-order map: each end's
/// offset Λ e(q) and the directions' J x shares at both states), the end elements' full
/// products. Returns the end elements' forces at their end nodes (fresh) and their
/// products there at both states.
fn pass<const W: usize>(
    limb: &LimbLanes<W>,
    states: &mut [StatesLanes<W>],
    inputs: (&[Lanes<W>], &[Lanes<W>]),
    fresh: bool,
    ends: Option<(&EndLanes<W>, &[EndLanes<W>; 2])>,
    out: &mut [Lanes<W>],
) -> (EndLanes<W>, [EndLanes<W>; 2]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { pass_avx2(limb, states, inputs, fresh, ends, out) };
    }
    pass_any(limb, states, inputs, fresh, ends, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pass_avx2<const W: usize>(
    limb: &LimbLanes<W>,
    states: &mut [StatesLanes<W>],
    inputs: (&[Lanes<W>], &[Lanes<W>]),
    fresh: bool,
    ends: Option<(&EndLanes<W>, &[EndLanes<W>; 2])>,
    out: &mut [Lanes<W>],
) -> (EndLanes<W>, [EndLanes<W>; 2]) {
    pass_any(limb, states, inputs, fresh, ends, out)
}

#[inline(always)]
fn pass_any<const W: usize>(
    limb: &LimbLanes<W>,
    states: &mut [StatesLanes<W>],
    (q, x): (&[Lanes<W>], &[Lanes<W>]),
    fresh: bool,
    ends: Option<(&EndLanes<W>, &[EndLanes<W>; 2])>,
    out: &mut [Lanes<W>],
) -> (EndLanes<W>, [EndLanes<W>; 2]) {
    let count = limb.elements.len();
    let zero6 = [[0.0; W]; 6];
    let mut forces = [zero6; 2];
    let mut products = [[zero6; 2]; 2];
    let gather_q = |k: usize| {
        if fresh {
            limb.gather(&limb.nodes[k], q)
        } else {
            zero6
        }
    };
    let (mut left_q, mut left_x) = (gather_q(0), limb.gather(&limb.nodes[0], x));
    let mut carry = zero6;
    for (e, (element, state)) in limb.elements.iter().zip(states.iter_mut()).enumerate() {
        let (right_q, right_x) = (gather_q(e + 1), limb.gather(&limb.nodes[e + 1], x));
        let end = ends.and_then(|parts| end_of(e, count).map(|j| (j, parts)));
        if fresh {
            let mut delta = join(&left_q, &right_q);
            if let Some((j, (offsets, _))) = end {
                add_at_end(&mut delta, j, &offsets[j]);
            }
            let (n, gd) = element.axial_force_and_g_delta(&delta);
            if let Some((j, _)) = end {
                let f = nonlinear_internal_force(element, &delta, n, &gd);
                forces[j] = std::array::from_fn(|r| f[node_rows(j).start + r]);
            }
            state.now_n = n;
            for i in 0..12 {
                for w in 0..W {
                    state.now_b[i][w] = AXIAL_SELECTOR[i] + gd[i][w];
                }
            }
        }
        let y = join(&left_x, &right_x);
        let f = match end {
            None => change_mul(state, element, &y),
            Some((j, (_, px))) => {
                let (mut y_now, mut y_then) = (y, y);
                add_at_end(&mut y_now, j, &px[0][j]);
                add_at_end(&mut y_then, j, &px[1][j]);
                let f_now = tangent_mul(&state.now_b, state.now_n, state.ea_l, element, &y_now);
                let f_then = tangent_mul(&state.then_b, state.then_n, state.ea_l, element, &y_then);
                for (p, f) in products.iter_mut().zip([&f_now, &f_then]) {
                    p[j] = std::array::from_fn(|r| f[node_rows(j).start + r]);
                }
                std::array::from_fn(|r| std::array::from_fn(|w| f_now[r][w] - f_then[r][w]))
            }
        };
        let node_force: [Lanes<W>; 6] =
            std::array::from_fn(|i| std::array::from_fn(|w| carry[i][w] + f[i][w]));
        limb.scatter(&limb.nodes[e], &node_force, out);
        carry.copy_from_slice(&f[6..]);
        (left_q, left_x) = (right_q, right_x);
    }
    limb.scatter(&limb.nodes[count], &carry, out);
    (forces, products)
}

#[inline(always)]
fn join<const W: usize>(left: &[Lanes<W>; 6], right: &[Lanes<W>; 6]) -> Vec12<W> {
    let mut d = [[0.0; W]; 12];
    d[..6].copy_from_slice(left);
    d[6..].copy_from_slice(right);
    d
}

/// `v[rows of end] += add`, per lane.
#[inline(always)]
fn add_at_end<const W: usize>(v: &mut Vec12<W>, end: usize, add: &[Lanes<W>; 6]) {
    for (i, r) in node_rows(end).enumerate() {
        for w in 0..W {
            v[r][w] += add[i][w];
        }
    }
}

/// Σ a b over 12 entries per lane, from −0.0 (the scalar `dot`).
#[inline(always)]
fn dot<const W: usize>(a: &Vec12<W>, b: &Vec12<W>) -> Lanes<W> {
    let mut sum = [-0.0; W];
    for i in 0..12 {
        for w in 0..W {
            sum[w] += a[i][w] * b[i][w];
        }
    }
    sum
}

/// The scalar `nonlinear_internal_force`: K_b δ + N (s_ax + Gδ).
#[inline(always)]
fn nonlinear_internal_force<const W: usize>(
    e: &ElementLanes<W>,
    delta: &Vec12<W>,
    n: Lanes<W>,
    gd: &Vec12<W>,
) -> Vec12<W> {
    let mut f = group_mul(&e.k_b, &GROUPS[1..], delta);
    for i in 0..12 {
        for w in 0..W {
            f[i][w] += n[w] * (AXIAL_SELECTOR[i] + gd[i][w]);
        }
    }
    f
}

/// ΔK_e y of an element whose map is the same at both states (the scalar `change_mul`).
#[inline(always)]
fn change_mul<const W: usize>(s: &StatesLanes<W>, e: &ElementLanes<W>, y: &Vec12<W>) -> Vec12<W> {
    let gy = group_mul(&e.g, &GROUPS[2..], y);
    let (b_now, b_then) = (dot(&s.now_b, y), dot(&s.then_b, y));
    let mut out = [[0.0; W]; 12];
    for w in 0..W {
        let (by, by_ref) = (s.ea_l[w] * b_now[w], s.ea_l[w] * b_then[w]);
        let dn = s.now_n[w] - s.then_n[w];
        for i in 0..12 {
            out[i][w] = dn * gy[i][w] + (by * s.now_b[i][w] - by_ref * s.then_b[i][w]);
        }
    }
    out
}

/// K_T,e y at one state (the scalar `tangent_change`'s `tangent_mul`).
#[inline(always)]
fn tangent_mul<const W: usize>(
    b: &Vec12<W>,
    n: Lanes<W>,
    ea_l: Lanes<W>,
    e: &ElementLanes<W>,
    y: &Vec12<W>,
) -> Vec12<W> {
    let mut out = group_mul(&e.k_b, &GROUPS[1..], y);
    let gy = group_mul(&e.g, &GROUPS[2..], y);
    let by = dot(b, y);
    for w in 0..W {
        let by = ea_l[w] * by[w];
        for i in 0..12 {
            out[i][w] += n[w] * gy[i][w] + by * b[i][w];
        }
    }
    out
}
