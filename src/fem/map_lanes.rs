//! An end element's map `A = Λ R` of W cases on lanes (or the second-order joint map's
//! `A_J = Λ (R + H q)`), and its `Aᵀ K A` scatter: the unit assembly's M, K_L and the end
//! elements' K_T at the joints ([`super::assembly_lanes`]), `ElementMap::scatter_matrix`
//! lane by lane. The lanes share A's columns;
//! each column's rows are the union of the lanes' non-zero rows (cases of other poses may
//! have an exact zero where another has none), a lane holding 0 where its own A has no
//! entry. So each lane does the scalar code's products and sums in its order with extra
//! terms of ±0 between them, and adds where the scalar code skips a zero. Neither changes
//! a bit: a KA entry starts at +0 and never becomes −0, so ±0 leaves it as it is; a pair's
//! sum changes at most the sign of a zero; and adding ±0 to a matrix entry, which is
//! never −0, leaves it (the argument of `assembly_lanes`).

use super::element::Coupling;
use super::element_map::{ElementMap, MAX_COLUMN_ENTRIES, MAX_ELEMENT_COLS};
use crate::solve::lanes::Lanes;
use crate::solve::lockstep::unit::LaneMatrix;

/// The most (a, b) pairs, a ≤ b, of an element's columns.
const PAIRS: usize = MAX_ELEMENT_COLS * (MAX_ELEMENT_COLS + 1) / 2;

/// One end element's A on lanes, with the value positions of its column pairs.
#[derive(Debug, Clone)]
pub(super) struct MapLanes<const W: usize> {
    cols: [usize; MAX_ELEMENT_COLS],
    n: usize,
    /// Each column's non-zero local rows (the same in every lane) and counts.
    rows: [[usize; MAX_COLUMN_ENTRIES]; MAX_ELEMENT_COLS],
    counts: [usize; MAX_ELEMENT_COLS],
    values: [[Lanes<W>; MAX_COLUMN_ENTRIES]; MAX_ELEMENT_COLS],
    /// The value position of each pair (a, b), a ≤ b, in the scalar loop's order.
    positions: [usize; PAIRS],
}

impl<const W: usize> MapLanes<W> {
    /// The lanes of `maps` (on `m`'s pattern), whose columns are those of `maps[0]`.
    pub(super) fn of(maps: [&ElementMap; W], m: &LaneMatrix<'_, W>) -> Self {
        let first = maps[0];
        let mut positions = [0; PAIRS];
        let mut p = 0;
        for a in 0..first.n {
            for b in a..first.n {
                positions[p] = m.position(first.cols[a], first.cols[b]);
                p += 1;
            }
        }
        let mut lanes = MapLanes {
            cols: first.cols,
            n: first.n,
            rows: [[0; MAX_COLUMN_ENTRIES]; MAX_ELEMENT_COLS],
            counts: [0; MAX_ELEMENT_COLS],
            values: [[[0.0; W]; MAX_COLUMN_ENTRIES]; MAX_ELEMENT_COLS],
            positions,
        };
        lanes.refresh(maps);
        lanes
    }

    /// Writes this unit's maps into the lanes: each column's rows are the union of the
    /// lanes' non-zero rows, in row order, and a lane without one of them holds 0 there.
    /// False when the maps' columns are not these lanes' or a union has more than
    /// `MAX_COLUMN_ENTRIES` rows (then each lane must scatter its own, and
    /// [`Self::scatter`] must not be used this unit).
    pub(super) fn refresh(&mut self, maps: [&ElementMap; W]) -> bool {
        if !maps
            .iter()
            .all(|m| m.n == self.n && m.cols[..m.n] == self.cols[..self.n])
        {
            return false;
        }
        for c in 0..self.n {
            let mut rows = [false; 12];
            for m in &maps {
                for &(r, _) in &m.entries[c][..m.counts[c]] {
                    rows[r] = true;
                }
            }
            let mut count = 0;
            for r in (0..12).filter(|&r| rows[r]) {
                if count == MAX_COLUMN_ENTRIES {
                    return false;
                }
                self.rows[c][count] = r;
                for (w, m) in maps.iter().enumerate() {
                    let entries = &m.entries[c][..m.counts[c]];
                    let at = entries.iter().find(|&&(row, _)| row == r);
                    self.values[c][count][w] = at.map_or(0.0, |&(_, v)| v);
                }
                count += 1;
            }
            self.counts[c] = count;
        }
        true
    }

    /// `values[cols, cols] += Aᵀ K A` on every lane for a K with entries only where
    /// `coupling` has them (M_e, K_L: `Groups`; an end element's K_T: `Tangent`):
    /// `ElementMap::scatter_matrix(k, coupling, ·)`.
    pub(super) fn scatter(
        &self,
        k: &[[Lanes<W>; 12]; 12],
        coupling: Coupling,
        values: &mut [Lanes<W>],
    ) {
        let mut ka = [[[0.0; W]; 12]; MAX_ELEMENT_COLS];
        for (c, column) in ka.iter_mut().enumerate().take(self.n) {
            for e in 0..self.counts[c] {
                let (r, v) = (self.rows[c][e], &self.values[c][e]);
                for &i in coupling.rows(r) {
                    for w in 0..W {
                        column[i][w] += k[i][r][w] * v[w];
                    }
                }
            }
        }
        let mut p = 0;
        for a in 0..self.n {
            for b in a..self.n {
                let mut sum = [-0.0; W];
                for e in 0..self.counts[a] {
                    let (r, v) = (self.rows[a][e], &self.values[a][e]);
                    for w in 0..W {
                        sum[w] += v[w] * ka[b][r][w];
                    }
                }
                let out = &mut values[self.positions[p]];
                for w in 0..W {
                    out[w] += sum[w];
                }
                p += 1;
            }
        }
    }
}
