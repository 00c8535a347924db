//! A batch's time-unit start (docs/LOCKSTEP.md, item 1). Each live lane is frozen at the
//! unit's start by its own system. When the systems have a lane kernel for it, the unit's
//! M, K_L and K_T of all lanes are assembled at once into lane matrices ([`LaneMatrix`]);
//! C = a_M M + a_K K_L, D = a0 M + a1 C and K* = K_T + D follow as lane sums with the
//! scalar `assemble_unit`'s operations; each live lane's matrices are written back to its
//! workspace (its fallback factorisation, full Newton and the tangent's norm read them
//! there); and K* is factorised from the lanes as they are. Without the kernel each lane
//! assembles its own, as alone. Either way every lane's matrices are bit for bit its own.

use super::{Batch, LaneSystem, UnitForces};
use crate::solve::constants::NewmarkConstants;
use crate::solve::factor::{LltError, LltKind};
use crate::solve::lanes::{LaneVec, Lanes};
use crate::solve::matrix::{LowerTriangle, Pattern, SymMatrix};
use crate::solve::step::assemble_unit_matrices;
use crate::solve::workspace::Workspace;

use super::products::interleave_values;

/// W symmetric matrices on one pattern as lanes: `values[k][l]` is matrix l's value at
/// position k, lower triangle, as [`crate::solve::matrix::SparseSymmetric`] holds it.
pub struct LaneMatrix<'a, const W: usize> {
    pattern: &'a Pattern,
    pub values: &'a mut [Lanes<W>],
}

impl<'a, const W: usize> LaneMatrix<'a, W> {
    pub fn new(pattern: &'a Pattern, values: &'a mut [Lanes<W>]) -> Self {
        LaneMatrix { pattern, values }
    }

    /// The value position of entry (row, col), whichever triangle it is named in.
    pub fn position(&self, row: usize, col: usize) -> usize {
        self.pattern.assembly_position(row.max(col), row.min(col))
    }

    /// Lane `lane` as a scalar assembler: the scalar code adds into it exactly as into
    /// its own sparse matrix.
    pub fn lane(&mut self, lane: usize) -> LaneSink<'_, W> {
        LaneSink {
            pattern: self.pattern,
            values: self.values,
            lane,
        }
    }
}

/// One lane of a [`LaneMatrix`] as an assembler (`Accumulate`, by [`LowerTriangle`]).
pub struct LaneSink<'b, const W: usize> {
    pattern: &'b Pattern,
    values: &'b mut [Lanes<W>],
    lane: usize,
}

impl<const W: usize> LowerTriangle for LaneSink<'_, W> {
    fn pattern(&self) -> &Pattern {
        self.pattern
    }

    fn add_at(&mut self, k: usize, value: f64) {
        self.values[k][self.lane] += value;
    }
}

/// The unit's K_L, K_T and D of a batch in lanes (its M and C are `Batch::unit`'s, its
/// K* the factorisation's values).
#[derive(Debug)]
pub struct UnitAssembly<const W: usize> {
    linear: LaneVec<W>,
    tangent: LaneVec<W>,
    dynamic: LaneVec<W>,
}

impl<const W: usize> UnitAssembly<W> {
    pub fn new(nnz: usize) -> Self {
        UnitAssembly {
            linear: LaneVec::zeros(nnz),
            tangent: LaneVec::zeros(nnz),
            dynamic: LaneVec::zeros(nnz),
        }
    }
}

/// Lane `l` of `from` into the sparse matrix `to`.
fn write_back<const W: usize>(from: &[Lanes<W>], l: usize, to: &mut SymMatrix) {
    let SymMatrix::Sparse(to) = to else {
        unreachable!("a batch holds sparse matrices only");
    };
    for (t, f) in to.values.iter_mut().zip(from) {
        *t = f[l];
    }
}

impl<const W: usize> Batch<W> {
    /// Starts the time unit at `t` for the lanes in `live`: frozen, assembled at their
    /// states and factorised (each result as the lane's own `factorise` gives it; `None`
    /// for a lane not live); the unit's lane data for the restoring force made when
    /// `nonlinear`, its M and C in lanes when `nonlinear` or tangents ride.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn begin_unit<S: LaneSystem<W>>(
        &mut self,
        systems: &mut [&mut S; W],
        lanes: &mut [&mut Workspace; W],
        forces: &mut UnitForces<W, S>,
        k: &NewmarkConstants,
        t: f64,
        live: [bool; W],
        riding: bool,
    ) -> [Option<Result<LltKind, LltError>>; W] {
        for l in (0..W).filter(|&l| live[l]) {
            let ws = &mut *lanes[l];
            ws.next.q.copy_from_slice(&ws.state.q);
            let rayleigh = systems[l].rayleigh();
            systems[l].set_dynamic(k.dynamic(rayleigh));
            systems[l].begin_unit(t);
        }
        let nonlinear = systems[0].nonlinear();
        if nonlinear {
            let by_lane: [&S; W] = std::array::from_fn(|l| &*systems[l]);
            S::unit_lanes(&mut forces.lanes, by_lane);
        }
        if self.assemble_in_lanes(systems, lanes, forces, k, live) {
            return self.factor.factorise_values(lanes, live);
        }
        for l in (0..W).filter(|&l| live[l]) {
            assemble_unit_matrices(&*systems[l], &mut *lanes[l], k);
        }
        if nonlinear || riding {
            let by_lane = |f: fn(&Workspace) -> &SymMatrix| std::array::from_fn(|l| f(lanes[l]));
            interleave_values(by_lane(|ws| &ws.mass), &mut self.unit.mass);
            interleave_values(by_lane(|ws| &ws.damping), &mut self.unit.damping);
        }
        self.factor.factorise_unit(lanes, live)
    }

    /// The unit's matrices of every lane by the systems' lane kernel, K* into the
    /// factorisation's values, each live lane's written back; false (nothing written)
    /// when the systems have no lane kernel for them.
    fn assemble_in_lanes<S: LaneSystem<W>>(
        &mut self,
        systems: &[&mut S; W],
        lanes: &mut [&mut Workspace; W],
        forces: &mut UnitForces<W, S>,
        k: &NewmarkConstants,
        live: [bool; W],
    ) -> bool {
        let Some(data) = forces.lanes.as_mut() else {
            return false;
        };
        let by_lane: [&S; W] = std::array::from_fn(|l| &*systems[l]);
        let q: [&[f64]; W] = std::array::from_fn(|l| &lanes[l].next.q[..]);
        let (mass, assembly, p) = (&mut self.unit.mass, &mut self.assembly, &*self.pattern);
        for m in [&mut mass[..], &mut assembly.linear, &mut assembly.tangent] {
            m.fill([0.0; W]);
        }
        let matrices = (
            LaneMatrix::new(p, mass),
            LaneMatrix::new(p, &mut assembly.linear),
            LaneMatrix::new(p, &mut assembly.tangent),
        );
        if !S::assemble_unit_lanes(data, by_lane, q, matrices) {
            return false;
        }
        let rayleigh: [(f64, f64); W] = std::array::from_fn(|l| systems[l].rayleigh());
        let (a_m, a_k) = (rayleigh.map(|r| r.0), rayleigh.map(|r| r.1));
        let (a0, a1) = (k.a[0], k.a[1]);
        let effective = self.factor.values_mut();
        let (m, c, a) = (&self.unit.mass, &mut self.unit.damping, &mut self.assembly);
        for i in 0..m.len() {
            let (m, kl, kt) = (&m[i], &a.linear[i], &a.tangent[i]);
            let (c, d, e) = (&mut c[i], &mut a.dynamic[i], &mut effective[i]);
            for w in 0..W {
                c[w] = a_m[w] * m[w] + a_k[w] * kl[w];
                d[w] = a0 * m[w] + a1 * c[w];
                e[w] = 1.0 * kt[w] + 1.0 * d[w];
            }
        }
        for l in (0..W).filter(|&l| live[l]) {
            let ws = &mut *lanes[l];
            write_back(&self.unit.mass, l, &mut ws.mass);
            write_back(&self.assembly.linear, l, &mut ws.linear);
            write_back(&self.unit.damping, l, &mut ws.damping);
            write_back(&self.assembly.dynamic, l, &mut ws.dynamic);
            write_back(&self.assembly.tangent, l, &mut ws.tangent);
            write_back(effective, l, &mut ws.effective);
            ws.coefficients = k.dynamic(rayleigh[l]);
            ws.rayleigh = rayleigh[l];
            ws.factored_at.copy_from_slice(&ws.next.q);
        }
        true
    }
}
