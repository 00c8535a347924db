//! An end element's map `A = Λ R` of W cases on lanes, and its `Aᵀ K A` scatter: the
//! unit assembly's M and K_L of the elements at the joints ([`super::assembly_lanes`]),
//! `ElementMap::scatter_matrix` with `Coupling::Groups` lane by lane. The lanes share A's
//! structure (its columns and each column's non-zero rows, checked each unit; where a
//! lane's differs, every lane of that element runs its own scalar code), so each lane
//! does the scalar code's products and sums in its order. Where the scalar code skips a
//! zero the lanes add it, which changes no bit (the argument of `assembly_lanes`).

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

    /// Writes this unit's maps into the lanes when they share these lanes' structure;
    /// whether they do (else each lane must scatter its own, and [`Self::scatter`] must
    /// not be used this unit).
    pub(super) fn refresh(&mut self, maps: [&ElementMap; W]) -> bool {
        let first = maps[0];
        let shared = maps.iter().all(|m| {
            m.n == self.n
                && m.cols[..m.n] == self.cols[..self.n]
                && (0..m.n).all(|c| {
                    m.counts[c] == first.counts[c]
                        && (0..m.counts[c]).all(|k| m.entries[c][k].0 == first.entries[c][k].0)
                })
        });
        if !shared {
            return false;
        }
        for c in 0..self.n {
            self.counts[c] = first.counts[c];
            for k in 0..first.counts[c] {
                self.rows[c][k] = first.entries[c][k].0;
                for (w, m) in maps.iter().enumerate() {
                    self.values[c][k][w] = m.entries[c][k].1;
                }
            }
        }
        true
    }

    /// `values[cols, cols] += Aᵀ K A` on every lane for a K with entries only within the
    /// DOF groups (M_e, K_L): `ElementMap::scatter_matrix(k, Coupling::Groups, ·)`.
    pub(super) fn scatter(&self, k: &[[Lanes<W>; 12]; 12], values: &mut [Lanes<W>]) {
        let mut ka = [[[0.0; W]; 12]; MAX_ELEMENT_COLS];
        for (c, column) in ka.iter_mut().enumerate().take(self.n) {
            for e in 0..self.counts[c] {
                let (r, v) = (self.rows[c][e], &self.values[c][e]);
                for &i in Coupling::Groups.rows(r) {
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
