//! The time unit's M, K_L and K_T of W mechanisms of one mesh at once, each value a lane
//! (docs/LOCKSTEP.md, item 1): [`super::model::MechanismModel`]'s `mass`,
//! `linear_stiffness` and `tangent` with the interior elements' frame-product blocks
//! ([`super::interior`]) on W lanes at value positions found once, the end elements' M and
//! K_L through their maps on lanes ([`super::map_lanes`]), and everything else — the end
//! elements' K_T, the hidden piston masses, the platform, the second-order ends' joint
//! terms — by each lane's own scalar code into its lane.
//!
//! Every entry sees the scalar assembly's additions in its order: elements in turn, a
//! limb's hidden mass after its elements, the platform last. Where the scalar code skips a
//! zero (`if v != 0.0`) a lane adds it: an entry starts at +0 and never becomes −0
//! (x + (−x) = +0 in round-to-nearest), and e + (±0) = e for every e but −0, so no bit
//! changes. Lane l's matrices are bit for bit case l's own.

use super::element::{AXIAL_SELECTOR, Coupling, Vec12};
use super::ends::{EndTangent, add_joint_stiffness, end_of};
use super::interior::FrameProducts;
use super::map_lanes::MapLanes;
use super::pass_lanes::LimbLanes;
use super::system::MechanismSystem;
use crate::solve::lanes::Lanes;
use crate::solve::lockstep::unit::LaneMatrix;

/// The lower triangle of an interior element's 12 × 12 global matrix.
const LOWER: usize = 78;

/// An interior element's system DOFs and the value positions of its lower triangle, in
/// `interior::scatter`'s order (rows, then columns up to the diagonal).
#[derive(Debug, Clone)]
struct InteriorPositions {
    cols: [usize; 12],
    positions: [usize; LOWER],
}

/// What the lane assembly keeps between units: the interior elements' positions on the
/// batch's pattern (made at the first unit), and the local displacements of a limb.
#[derive(Debug, Clone, Default)]
pub struct AssemblyLanes<const W: usize> {
    /// Per limb, per element: `Some` for an interior element.
    interior: Vec<Vec<Option<InteriorPositions>>>,
    /// Per limb, per element: `Some` for an end element (its map on lanes).
    maps: Vec<Vec<Option<MapLanes<W>>>>,
    locals: Vec<[Vec12; W]>,
    /// Each lane's end parts of the limb being assembled, written over limb by limb.
    ends: Vec<EndTangent>,
}

/// A limb frame's products on W lanes (`FrameProducts` lane by lane).
struct FrameLanes<const W: usize> {
    frame: [[Lanes<W>; 3]; 3],
    axial: [[Lanes<W>; 3]; 3],
    coupling: [[Lanes<W>; 3]; 3],
}

impl<const W: usize> FrameLanes<W> {
    fn of(products: [&FrameProducts; W]) -> Self {
        let lanes = |f: fn(&FrameProducts, usize, usize) -> f64| {
            std::array::from_fn(|i| std::array::from_fn(|j| products.map(|p| f(p, i, j))))
        };
        FrameLanes {
            frame: lanes(|p, i, j| p.frame[i][j]),
            axial: lanes(|p, i, j| p.axial[i][j]),
            coupling: lanes(|p, i, j| p.coupling[i][j]),
        }
    }
}

impl<const W: usize> AssemblyLanes<W> {
    /// The positions for these systems on `m`'s pattern, made at the first call; false
    /// when a lane's interior elements are not those positions' (flag or DOFs).
    fn prepare(&mut self, systems: [&MechanismSystem; W], m: &LaneMatrix<'_, W>) -> bool {
        if self.interior.is_empty() {
            let limbs = &systems[0].frozen.limbs;
            self.interior = limbs
                .iter()
                .map(|limb| {
                    let of = |e: &super::limb::FrozenElement| {
                        let cols: [usize; 12] = std::array::from_fn(|i| e.map.cols[i]);
                        let mut positions = [0; LOWER];
                        let mut p = 0;
                        for i in 0..12 {
                            for j in 0..=i {
                                positions[p] = m.position(cols[i], cols[j]);
                                p += 1;
                            }
                        }
                        InteriorPositions { cols, positions }
                    };
                    limb.elements
                        .iter()
                        .map(|e| e.interior.then(|| of(e)))
                        .collect()
                })
                .collect();
            self.maps = (0..limbs.len())
                .map(|i| {
                    let elements = &limbs[i].elements;
                    (0..elements.len())
                        .map(|k| {
                            let maps = systems.map(|s| &s.frozen.limbs[i].elements[k].map);
                            (!elements[k].interior).then(|| MapLanes::of(maps, m))
                        })
                        .collect()
                })
                .collect();
        }
        systems.iter().all(|s| {
            s.frozen.limbs.len() == self.interior.len()
                && s.frozen
                    .limbs
                    .iter()
                    .zip(&self.interior)
                    .all(|(limb, ours)| {
                        limb.elements.len() == ours.len()
                            && limb.elements.iter().zip(ours).all(|(e, p)| match p {
                                Some(p) => e.interior && e.map.cols[..12] == p.cols,
                                None => !e.interior,
                            })
                    })
        })
    }

    /// Lane l of `mass`, `linear`, `tangent` += system l's M, K_L and K_T(q[l]) (the
    /// nonlinear K_T with its end-node loads), for W nonlinear systems whose limbs are
    /// `limbs`; false, nothing added, when their elements are not this assembly's.
    pub fn assemble(
        &mut self,
        limbs: &[LimbLanes<W>],
        systems: [&MechanismSystem; W],
        q: [&[f64]; W],
        (mut mass, mut linear, mut tangent): (
            LaneMatrix<'_, W>,
            LaneMatrix<'_, W>,
            LaneMatrix<'_, W>,
        ),
    ) -> bool {
        if !self.prepare(systems, &mass) {
            return false;
        }
        for (i, limb) in limbs.iter().enumerate() {
            let scalar = systems.map(|s| &s.frozen.limbs[i]);
            let frame = FrameLanes::of(scalar.map(|s| &s.products));
            for (k, e) in limb.elements.iter().enumerate() {
                match &self.interior[i][k] {
                    Some(p) => {
                        let (m, kl) = (&e.mass, &e.k_l);
                        scatter(&frame, |r, c| m[r][c], None, &p.positions, mass.values);
                        scatter(&frame, |r, c| kl[r][c], None, &p.positions, linear.values);
                    }
                    None => {
                        let map = self.maps[i][k].as_mut().expect("an end element's map");
                        if map.refresh(scalar.map(|s| &s.elements[k].map)) {
                            map.scatter(&e.mass, Coupling::Groups, mass.values);
                            map.scatter(&e.k_l, Coupling::Groups, linear.values);
                            continue;
                        }
                        for (l, s) in scalar.iter().enumerate() {
                            let e = &s.elements[k];
                            e.scatter_matrix(&s.products, &e.mass, None, &mut mass.lane(l));
                            let k_l = &e.matrices.k_l;
                            e.scatter_matrix(&s.products, k_l, None, &mut linear.lane(l));
                        }
                    }
                }
            }
            for (l, s) in scalar.iter().enumerate() {
                s.add_hidden_mass(&mut mass.lane(l));
            }
            self.add_limb_tangent(i, limb, &frame, systems, q, &mut tangent);
        }
        for (l, s) in systems.iter().enumerate() {
            s.model.add_platform_mass(&s.frozen, &mut mass.lane(l));
            s.note_tangent_loads();
        }
        true
    }

    /// Limb i's share of `tangent`: `MechanismModel::tangent`'s for one limb, per lane.
    fn add_limb_tangent(
        &mut self,
        i: usize,
        limb: &LimbLanes<W>,
        frame: &FrameLanes<W>,
        systems: [&MechanismSystem; W],
        q: [&[f64]; W],
        tangent: &mut LaneMatrix<'_, W>,
    ) {
        let scalar = systems.map(|s| &s.frozen.limbs[i]);
        let count = limb.elements.len();
        self.locals.resize(count, [[0.0; 12]; W]);
        for (l, s) in scalar.iter().enumerate() {
            let mut k = 0;
            s.visit_locals(q[l], |_, d| {
                self.locals[k][l] = *d;
                k += 1;
            });
        }
        let second_order = scalar[0].joints.is_some();
        for (k, e) in limb.elements.iter().enumerate() {
            if second_order && end_of(k, count).is_some() {
                continue; // with the ends' joint terms below
            }
            let locals = &self.locals[k];
            let Some(p) = &self.interior[i][k] else {
                for (l, s) in scalar.iter().enumerate() {
                    let e = &s.elements[k];
                    let (kt, rank_one) = e.matrices.tangent_parts(&locals[l], true);
                    let rank_one = rank_one.as_ref().map(|(s, b)| (*s, b));
                    e.scatter_matrix(&s.products, &kt, rank_one, &mut tangent.lane(l));
                }
                continue;
            };
            // N and b = s_ax + Gδ per lane, as `tangent_parts` makes them.
            let mut n = [0.0; W];
            let mut b = [[0.0; W]; 12];
            for (l, s) in scalar.iter().enumerate() {
                let (axial, gd) = s.elements[k].matrices.axial_force_and_g_delta(&locals[l]);
                n[l] = axial;
                for r in 0..12 {
                    b[r][l] = AXIAL_SELECTOR[r] + gd[r];
                }
            }
            let scale = std::array::from_fn(|w| e.axial_rigidity[w] / e.length[w]);
            let (k_b, g) = (&e.k_b, &e.g);
            let entry =
                |r: usize, c: usize| std::array::from_fn(|w| k_b[r][c][w] + n[w] * g[r][c][w]);
            scatter(
                frame,
                entry,
                Some((scale, &b)),
                &p.positions,
                tangent.values,
            );
        }
        if second_order {
            self.add_end_tangents(i, systems, q, tangent);
        }
    }
}

impl<const W: usize> AssemblyLanes<W> {
    /// Limb i's end elements' K_T and joint stiffness under the second-order map
    /// (`FrozenLimb::add_end_tangent` per lane): each lane's A_J and K_T,e, then both
    /// ends' scatters on lanes where the lanes' A_J share a structure, then each lane's
    /// joint stiffness, in the scalar order.
    fn add_end_tangents(
        &mut self,
        i: usize,
        systems: [&MechanismSystem; W],
        q: [&[f64]; W],
        tangent: &mut LaneMatrix<'_, W>,
    ) {
        self.ends.resize_with(W, EndTangent::empty);
        for (l, parts) in self.ends.iter_mut().enumerate() {
            let limb = &systems[l].frozen.limbs[i];
            let joints = limb.joints.as_ref().expect("one joint map in a batch");
            limb.end_tangent_into(joints, q[l], &systems[l].joint_loads()[i], parts);
        }
        let parts = &self.ends[..];
        let count = self.maps[i].len();
        for (j, k) in [0, count - 1].into_iter().enumerate() {
            let map = self.maps[i][k].as_mut().expect("an end element's map");
            if map.refresh(std::array::from_fn(|l| &parts[l].maps[j])) {
                let full = std::array::from_fn(|r| {
                    std::array::from_fn(|c| std::array::from_fn(|l| parts[l].matrices[j][r][c]))
                });
                map.scatter(&full, Coupling::Tangent, tangent.values);
            } else {
                for (l, p) in parts.iter().enumerate() {
                    let sink = &mut tangent.lane(l);
                    p.maps[j].scatter_matrix(&p.matrices[j], Coupling::Tangent, sink);
                }
            }
        }
        for (l, p) in parts.iter().enumerate() {
            let joints = systems[l].frozen.limbs[i].joints.as_ref();
            let joints = joints.expect("one joint map in a batch");
            add_joint_stiffness(joints, &p.stiffness, &mut tangent.lane(l));
        }
    }
}

/// `values[positions] += Λᵀ (k + scale · b bᵀ) Λ` of one interior element on W lanes:
/// `interior::scatter` lane by lane, `entry(r, c)` the element matrix's (r, c) on lanes.
#[inline(always)]
fn scatter<const W: usize>(
    frame: &FrameLanes<W>,
    entry: impl Fn(usize, usize) -> Lanes<W>,
    rank_one: Option<(Lanes<W>, &[Lanes<W>; 12])>,
    positions: &[usize; LOWER],
    values: &mut [Lanes<W>],
) {
    let (axial, coupling) = (&frame.axial, &frame.coupling);
    let mut global = [[[0.0; W]; 12]; 12];
    for bi in 0..4 {
        for bj in 0..=bi {
            let (i0, j0) = (3 * bi, 3 * bj);
            let (alpha, beta, c) = (entry(i0, j0), entry(i0 + 1, j0 + 1), entry(i0 + 1, j0 + 2));
            for i in 0..3 {
                for j in 0..3 {
                    let out = &mut global[i0 + i][j0 + j];
                    for w in 0..W {
                        let d = alpha[w] - beta[w];
                        let identity = if i == j { beta[w] } else { 0.0 };
                        out[w] = identity + d * axial[i][j][w] + c[w] * coupling[i][j][w];
                    }
                }
            }
        }
    }
    if let Some((scale, b)) = rank_one {
        // Λᵀ b: each of b's four 3-vectors back into {A} (a sum from −0.0, as `sum`).
        let f = &frame.frame;
        let g: [Lanes<W>; 12] = std::array::from_fn(|i| {
            let (part, m) = (i / 3, i % 3);
            let mut sum = [-0.0; W];
            for r in 0..3 {
                for w in 0..W {
                    sum[w] += f[r][m][w] * b[3 * part + r][w];
                }
            }
            sum
        });
        for i in 0..12 {
            for j in 0..=i {
                for w in 0..W {
                    global[i][j][w] += scale[w] * g[i][w] * g[j][w];
                }
            }
        }
    }
    let mut p = 0;
    for i in 0..12 {
        for j in 0..=i {
            let v = &mut values[positions[p]];
            for w in 0..W {
                v[w] += global[i][j][w];
            }
            p += 1;
        }
    }
}
