//! The structure every matrix of a model shares: the lower triangle in compressed
//! columns (faer's symbolic view), and the position of each entry in the values, through
//! a lookup table that assembly reads thousands of times per time unit.

use faer::sparse::SymbolicSparseColMatRef;

/// The structure (lower triangle, compressed columns) shared by every matrix of a model.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Pattern {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
    /// Position of (row ≥ col) in the values at `row·(row + 1)/2 + col`, for n ≤
    /// [`DIRECT_INDEX_MAX`] (assembly adds thousands of entries per time unit; a lookup
    /// table beats a search).
    direct: Option<Direct>,
    /// `row_idx` as u32, for the products (a sixth less memory traffic per entry).
    rows_u32: Vec<u32>,
}

/// The largest n with a direct position table (n(n + 1)/2 entries of 2 or 4 bytes: at
/// most 8 MiB).
pub const DIRECT_INDEX_MAX: usize = 2048;

/// The lower triangle's position table: 2 bytes an entry when the positions fit (at
/// 180 DOF 32 kB, which stays in L1 through an assembly; 4 bytes: 64 kB, which did not),
/// else 4. `MAX` marks an entry outside the structure.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Direct {
    Short(Vec<u16>),
    Long(Vec<u32>),
}

impl Pattern {
    /// From structural entries (i, j) in any order, either triangle; the diagonal is
    /// always included.
    pub fn from_entries(n: usize, entries: impl IntoIterator<Item = (usize, usize)>) -> Self {
        let mut columns: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
        for (i, j) in entries {
            let (row, col) = if i >= j { (i, j) } else { (j, i) };
            columns[col].push(row);
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for mut rows in columns {
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend(rows);
            col_ptr.push(row_idx.len());
        }
        let direct = (n <= DIRECT_INDEX_MAX).then(|| {
            let mut table = vec![u32::MAX; n * (n + 1) / 2];
            for col in 0..n {
                let range = col_ptr[col]..col_ptr[col + 1];
                for (k, &row) in range.clone().zip(&row_idx[range]) {
                    table[row * (row + 1) / 2 + col] = k as u32;
                }
            }
            if row_idx.len() < usize::from(u16::MAX) {
                Direct::Short(
                    table
                        .iter()
                        .map(|&k| k.min(u32::from(u16::MAX)) as u16)
                        .collect(),
                )
            } else {
                Direct::Long(table)
            }
        });
        let rows_u32 = row_idx
            .iter()
            .map(|&r| u32::try_from(r).expect("fewer than 2³² DOFs"))
            .collect();
        Pattern {
            n,
            col_ptr,
            row_idx,
            direct,
            rows_u32,
        }
    }

    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Position of entry (row ≥ col) for an assembly into the structure: panics when the
    /// entry is outside it (a model whose `structure` misses an entry it assembles).
    pub(super) fn assembly_position(&self, row: usize, col: usize) -> usize {
        self.position(row, col)
            .unwrap_or_else(|| panic!("entry ({row}, {col}) is outside the model's structure"))
    }

    /// Position of entry (row ≥ col) in the value array.
    pub(super) fn position(&self, row: usize, col: usize) -> Option<usize> {
        match &self.direct {
            Some(Direct::Short(table)) => {
                let k = table[row * (row + 1) / 2 + col];
                return (k != u16::MAX).then_some(usize::from(k));
            }
            Some(Direct::Long(table)) => {
                let k = table[row * (row + 1) / 2 + col];
                return (k != u32::MAX).then_some(k as usize);
            }
            None => {}
        }
        let rows = &self.row_idx[self.col_ptr[col]..self.col_ptr[col + 1]];
        rows.binary_search(&row).ok().map(|k| self.col_ptr[col] + k)
    }

    /// Column j's entries below the diagonal: (rows, their value positions). The
    /// diagonal is every column's first entry (rows sorted, i ≥ j, always present).
    pub(super) fn below_diagonal(&self, j: usize) -> (&[u32], std::ops::Range<usize>) {
        let range = self.col_ptr[j] + 1..self.col_ptr[j + 1];
        (&self.rows_u32[range.clone()], range)
    }

    pub fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stored entry found at its place by each table and by the search, and an
    /// entry outside the structure by none: a random pattern of 300 DOFs, read through the
    /// 2-byte table, the 4-byte one (forced) and the search (no table).
    #[test]
    fn every_position_table_finds_what_the_search_finds() {
        let mut rng = crate::rng::SplitMix64::new(9);
        let n = 300;
        let entries: Vec<(usize, usize)> = (0..3000)
            .map(|_| {
                (
                    (rng.next_f64() * n as f64) as usize,
                    (rng.next_f64() * n as f64) as usize,
                )
            })
            .collect();
        let short = Pattern::from_entries(n, entries.iter().copied());
        assert!(matches!(short.direct, Some(Direct::Short(_))));
        let mut long = short.clone();
        let Some(Direct::Short(table)) = &short.direct else {
            unreachable!()
        };
        long.direct = Some(Direct::Long(
            table
                .iter()
                .map(|&k| {
                    if k == u16::MAX {
                        u32::MAX
                    } else {
                        u32::from(k)
                    }
                })
                .collect(),
        ));
        let mut search = short.clone();
        search.direct = None;
        let mut found = 0;
        for row in 0..n {
            for col in 0..=row {
                let at = search.position(row, col);
                assert_eq!(short.position(row, col), at, "({row}, {col})");
                assert_eq!(long.position(row, col), at, "({row}, {col})");
                if let Some(k) = at {
                    assert_eq!(
                        (
                            short.row_idx[k],
                            k >= short.col_ptr[col] && k < short.col_ptr[col + 1]
                        ),
                        (row, true)
                    );
                    found += 1;
                }
            }
        }
        assert_eq!(found, short.nnz());
    }
}
