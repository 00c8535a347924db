//! The ΔK element pass of one limb on W lanes, the lane form of the kernel of
//! [`super::tangent_change`]'s `mul`:
//! - the interior elements' (N − N_ref) G y + (EA/L)(b bᵀ − b_ref b_refᵀ) y;
//! - with the second-order joint map, the end elements' full K_T products at both states;
//! - at a fresh state, the current N and b from q in the same pass.
//!
//! Each lane follows the scalar operation order (sums from −0.0, the same groupings), so
//! lane l is bit for bit the scalar kernel's. [`super::tangent_change_lanes`] drives it.

use super::element::GROUPS;
use super::element_lanes::{ElementLanes, group_mul};
use super::ends::{end_of, node_rows};
use super::pass_lanes::LimbLanes;
use super::states::StatesLanes;
use crate::solve::lanes::{Lanes, array_of};

type Vec12<const W: usize> = [Lanes<W>; 12];
/// An end node's six values on W lanes, for each of a limb's two ends.
pub(super) type EndLanes<const W: usize> = [[Lanes<W>; 6]; 2];

/// One limb's element pass of ΔK in lanes (the scalar `TangentChange::mul` kernel): the
/// current states from q at a fresh state; with `ends` (the second-order map: each end's
/// offset Λ e(q) and the directions' J x shares at both states), the end elements' full
/// products. Returns the end elements' forces at their end nodes (fresh) and their
/// products there at both states.
pub(super) fn pass<const W: usize>(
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
                let f = element.internal_force_with(&delta, n, &gd);
                forces[j] = array_of(|r| f[node_rows(j).start + r]);
            }
            state.set_now(n, &gd);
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
                    p[j] = array_of(|r| f[node_rows(j).start + r]);
                }
                array_of(|r| array_of(|w| f_now[r][w] - f_then[r][w]))
            }
        };
        let node_force: [Lanes<W>; 6] = array_of(|i| array_of(|w| carry[i][w] + f[i][w]));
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
