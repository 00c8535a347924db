//! The symbolic half of the row-run LLᵀ: the elimination order (chains towards the
//! densely coupled DOFs, those last), L's rows as runs of columns, and the plan of the
//! factorisation's dot products as contiguous segments; built once per structure.

use crate::solve::matrix::Pattern;

/// A run of consecutive columns `col..col + len` of one row of L, stored from `pos`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Run {
    pub(super) col: u32,
    pub(super) pos: u32,
    pub(super) len: u32,
}

/// A contiguous part of a factorisation dot product: `len` entries from positions `a`
/// (row i) and `b` (row j) of L.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Segment {
    pub(super) a: u32,
    pub(super) b: u32,
    pub(super) len: u32,
}

/// The structure of L for one pattern and the plan that fills it.
#[derive(Debug)]
pub struct RowLltStructure {
    pub(super) n: usize,
    /// `order[new] = old`: the elimination order.
    pub(super) order: Vec<u32>,
    /// Row i of L occupies positions `row_ptr[i]..row_ptr[i + 1]`, its diagonal last.
    pub(super) row_ptr: Vec<u32>,
    /// Column of every position.
    pub(super) cols: Vec<u32>,
    /// Row i's off-diagonal runs: `runs[run_ptr[i]..run_ptr[i + 1]]`.
    pub(super) run_ptr: Vec<u32>,
    pub(super) runs: Vec<Run>,
    /// Position in L of every stored entry of the pattern (lower triangle, its order).
    pub(super) a_to_l: Vec<u32>,
    /// Off-diagonal position p's dot product: `segments[seg_ptr[p]..seg_ptr[p + 1]]`.
    pub(super) seg_ptr: Vec<u32>,
    pub(super) segments: Vec<Segment>,
}

/// Per row (or column) of L, its strictly off-diagonal columns (rows), ascending.
type RowPatterns = Vec<Vec<u32>>;

/// The symbolic factorisation (strict lower column patterns of L) in a given order.
fn column_patterns(pattern: &Pattern, position: &[u32]) -> Vec<Vec<u32>> {
    let n = pattern.n;
    let mut lower: Vec<Vec<u32>> = vec![Vec::new(); n];
    for col in 0..n {
        for &row in &pattern.row_idx[pattern.col_ptr[col] + 1..pattern.col_ptr[col + 1]] {
            let (a, b) = (position[row], position[col]);
            lower[a.min(b) as usize].push(a.max(b));
        }
    }
    let mut children: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut mark = vec![u32::MAX; n];
    let mut patterns: Vec<Vec<u32>> = Vec::with_capacity(n);
    for j in 0..n {
        let mut rows = Vec::new();
        let mut add = |i: u32, rows: &mut Vec<u32>| {
            if i as usize != j && mark[i as usize] != j as u32 {
                mark[i as usize] = j as u32;
                rows.push(i);
            }
        };
        for &i in &lower[j] {
            add(i, &mut rows);
        }
        for &c in &children[j] {
            for &i in &patterns[c as usize] {
                add(i, &mut rows);
            }
        }
        rows.sort_unstable();
        if let Some(&parent) = rows.first() {
            children[parent as usize].push(j as u32);
        }
        patterns.push(rows);
    }
    patterns
}

/// Symmetric adjacency of the pattern, without the diagonal.
fn adjacency(pattern: &Pattern) -> Vec<Vec<u32>> {
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); pattern.n];
    for col in 0..pattern.n {
        for &row in &pattern.row_idx[pattern.col_ptr[col] + 1..pattern.col_ptr[col + 1]] {
            adj[row].push(col as u32);
            adj[col].push(row as u32);
        }
    }
    adj
}

/// The order that eliminates the `dense` DOFs last and every other DOF by decreasing
/// graph distance from them, one connected component (of the rest) after another: along
/// a chain hanging from the dense DOFs, eliminating the far end first adds no fill.
/// Components that do not touch a dense DOF keep their natural order.
fn chain_order(adj: &[Vec<u32>], dense: &[bool]) -> Vec<u32> {
    let n = adj.len();
    let mut distance = vec![u32::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for v in 0..n {
        if dense[v] {
            for &w in &adj[v] {
                if !dense[w as usize] && distance[w as usize] == u32::MAX {
                    distance[w as usize] = 1;
                    queue.push_back(w);
                }
            }
        }
    }
    while let Some(v) = queue.pop_front() {
        for &w in &adj[v as usize] {
            if !dense[w as usize] && distance[w as usize] == u32::MAX {
                distance[w as usize] = distance[v as usize] + 1;
                queue.push_back(w);
            }
        }
    }
    let mut component = vec![u32::MAX; n];
    let mut next = 0;
    for start in 0..n {
        if dense[start] || component[start] != u32::MAX {
            continue;
        }
        component[start] = next;
        let mut stack = vec![start as u32];
        while let Some(v) = stack.pop() {
            for &w in &adj[v as usize] {
                if !dense[w as usize] && component[w as usize] == u32::MAX {
                    component[w as usize] = next;
                    stack.push(w);
                }
            }
        }
        next += 1;
    }
    let far_first = |v: u32| match distance[v as usize] {
        u32::MAX => 0,
        d => u32::MAX - d,
    };
    let mut order: Vec<u32> = (0..n as u32).filter(|&v| !dense[v as usize]).collect();
    order.sort_by_key(|&v| (component[v as usize], far_first(v), v));
    order.extend((0..n as u32).filter(|&v| dense[v as usize]));
    order
}

/// The candidate orders: no dense DOFs (natural order) and, for each of the highest
/// distinct degrees covering at most a quarter of the DOFs, those DOFs as the dense set.
fn candidate_orders(adj: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let n = adj.len();
    let mut candidates = vec![(0..n as u32).collect::<Vec<u32>>()];
    let mut degrees: Vec<usize> = adj.iter().map(Vec::len).collect();
    degrees.sort_unstable_by(|a, b| b.cmp(a));
    degrees.dedup();
    for &threshold in degrees.iter().take(6) {
        let dense: Vec<bool> = adj.iter().map(|a| a.len() >= threshold).collect();
        if dense.iter().filter(|&&d| d).count() * 4 > n {
            break;
        }
        candidates.push(chain_order(adj, &dense));
    }
    candidates
}

impl RowLltStructure {
    /// The structure for `pattern`, in the candidate order with the fewest entries of L
    /// (then the fewest runs); `extra` orders (e.g. faer's AMD, `order[new] = old`) join
    /// the candidates.
    pub fn new(pattern: &Pattern, extra: &[Vec<u32>]) -> Self {
        let adj = adjacency(pattern);
        // ((entries of L, runs), order, L's row patterns) of the best order so far.
        let mut best: Option<((usize, usize), Vec<u32>, RowPatterns)> = None;
        for order in candidate_orders(&adj)
            .into_iter()
            .chain(extra.iter().cloned())
        {
            let position = inverse(&order);
            let columns = column_patterns(pattern, &position);
            let rows = rows_of(&columns);
            let entries: usize = rows.iter().map(Vec::len).sum();
            let runs: usize = rows.iter().map(|r| runs_of(r).count()).sum();
            if best.as_ref().is_none_or(|b| (entries, runs) < b.0) {
                best = Some(((entries, runs), order, rows));
            }
        }
        let (_, order, rows) = best.expect("at least the natural order");
        Self::from_rows(pattern, order, rows)
    }

    fn from_rows(pattern: &Pattern, order: Vec<u32>, rows: Vec<Vec<u32>>) -> Self {
        let n = pattern.n;
        let (mut row_ptr, mut cols) = (vec![0u32], Vec::new());
        let (mut run_ptr, mut runs) = (vec![0u32], Vec::new());
        for (i, row) in rows.iter().enumerate() {
            let start = cols.len() as u32;
            for (first, len, offset) in runs_of(row) {
                runs.push(Run {
                    col: first,
                    pos: start + offset,
                    len,
                });
            }
            run_ptr.push(runs.len() as u32);
            cols.extend_from_slice(row);
            cols.push(i as u32);
            row_ptr.push(cols.len() as u32);
        }
        let find = |i: u32, j: u32| -> u32 {
            let (lo, hi) = (
                row_ptr[i as usize] as usize,
                row_ptr[i as usize + 1] as usize,
            );
            lo as u32 + cols[lo..hi].binary_search(&j).expect("an entry of L") as u32
        };
        let position = inverse(&order);
        let mut a_to_l = Vec::with_capacity(pattern.nnz());
        for col in 0..n {
            for &row in &pattern.row_idx[pattern.col_ptr[col]..pattern.col_ptr[col + 1]] {
                let (a, b) = (position[row], position[col]);
                a_to_l.push(find(a.max(b), a.min(b)));
            }
        }
        // Plan: L_ij (j < i) needs Σ_k L_ik L_jk over the columns k < j of both rows.
        let (mut seg_ptr, mut segments) = (vec![0u32], Vec::new());
        for i in 0..n {
            let (lo, diag) = (row_ptr[i] as usize, row_ptr[i + 1] as usize - 1);
            for p in lo..=diag {
                if p < diag {
                    let j = cols[p] as usize;
                    let (jlo, jdiag) = (row_ptr[j] as usize, row_ptr[j + 1] as usize - 1);
                    intersect(&cols, lo..p, jlo..jdiag, &mut segments);
                }
                seg_ptr.push(segments.len() as u32);
            }
        }
        RowLltStructure {
            n,
            order,
            row_ptr,
            cols,
            run_ptr,
            runs,
            a_to_l,
            seg_ptr,
            segments,
        }
    }

    /// Entries of L (the diagonal included).
    pub fn nnz(&self) -> usize {
        self.cols.len()
    }

    /// Contiguous column runs over all rows (fewer is faster).
    pub fn runs(&self) -> usize {
        self.runs.len()
    }

    pub fn n(&self) -> usize {
        self.n
    }
}

fn inverse(order: &[u32]) -> Vec<u32> {
    let mut position = vec![0u32; order.len()];
    for (new, &old) in order.iter().enumerate() {
        position[old as usize] = new as u32;
    }
    position
}

/// Row patterns (strictly below the diagonal, ascending) from column patterns.
fn rows_of(columns: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); columns.len()];
    for (j, column) in columns.iter().enumerate() {
        for &i in column {
            rows[i as usize].push(j as u32);
        }
    }
    rows
}

/// Maximal runs of consecutive columns of a sorted row: (first column, length, offset).
fn runs_of(row: &[u32]) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        if k >= row.len() {
            return None;
        }
        let start = k;
        while k + 1 < row.len() && row[k + 1] == row[k] + 1 {
            k += 1;
        }
        k += 1;
        Some((row[start], (k - start) as u32, start as u32))
    })
}

/// The common columns of positions `a` and `b` (each sorted by column) as segments
/// contiguous in both.
fn intersect(
    cols: &[u32],
    a: std::ops::Range<usize>,
    b: std::ops::Range<usize>,
    out: &mut Vec<Segment>,
) {
    let (mut p, mut q) = (a.start, b.start);
    let mut open: Option<Segment> = None;
    while p < a.end && q < b.end {
        match cols[p].cmp(&cols[q]) {
            std::cmp::Ordering::Less => p += 1,
            std::cmp::Ordering::Greater => q += 1,
            std::cmp::Ordering::Equal => {
                let continues = open.is_some_and(|s| {
                    s.a + s.len == p as u32 && s.b + s.len == q as u32 && cols[p - 1] + 1 == cols[p]
                });
                match &mut open {
                    Some(s) if continues => s.len += 1,
                    _ => {
                        out.extend(open.take());
                        open = Some(Segment {
                            a: p as u32,
                            b: q as u32,
                            len: 1,
                        });
                    }
                }
                p += 1;
                q += 1;
            }
        }
    }
    out.extend(open);
}
