//! A finished run read back for plotting and reporting: its manifest, the cases table,
//! and per case — read on demand, that case's rows only — the platform's x, y, z
//! phase-plane series and section points. Memory is one case's series, whatever the
//! run's size.

use std::path::{Path, PathBuf};

use super::layout::{Manifest, OutDir};
use std::collections::BTreeSet;
use std::sync::Arc;

use super::read::{ReadError, Table, read_table_columns, read_table_where};
use super::schema::{self, CASE_ID, cases, sections, series, table};
use crate::study::one_case::CaseKey;

/// The platform coordinates of a run: displacement and velocity columns, axis name.
pub const AXES: [(&str, &str, &str); 3] = [
    (series::STATE[0], series::STATE[6], schema::AXES[0]),
    (series::STATE[1], series::STATE[7], schema::AXES[1]),
    (series::STATE[2], series::STATE[8], schema::AXES[2]),
];

/// Why a run cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum RunReadError {
    #[error(
        "{path} is not a finished kedsweep run ({why}); pass the --out directory of `kedsweep run`"
    )]
    NotARun { path: PathBuf, why: String },
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error("{path}: table `{table}` has no column `{column}` (written by another kedsweep?)")]
    Column {
        path: PathBuf,
        table: String,
        column: String,
    },
}

/// One phase-plane curve and its section points.
#[derive(Debug, Clone, Default)]
pub struct Phase {
    pub displacement: Vec<f64>,
    pub velocity: Vec<f64>,
    /// (value, velocity) at the section points of this coordinate.
    pub sections: Vec<(f64, f64)>,
    /// Which section those are: "velocity-zero" (preferred) or "stroboscopic"; none when
    /// the case has neither for this coordinate.
    pub section_kind: Option<&'static str>,
}

impl Phase {
    /// Whether the run recorded this coordinate (the Duffing model records only x).
    pub fn recorded(&self) -> bool {
        self.displacement.iter().any(|x| x.is_finite())
    }
}

/// A run read back.
pub struct Run {
    pub root: PathBuf,
    pub manifest: Manifest,
    pub cases: Table,
}

fn need<'a, T: ?Sized>(
    value: Option<&'a T>,
    root: &Path,
    table: &str,
    column: &str,
) -> Result<&'a T, RunReadError> {
    value.ok_or_else(|| RunReadError::Column {
        path: root.to_path_buf(),
        table: table.into(),
        column: column.into(),
    })
}

impl Run {
    /// The run at `root` with every case's row of the cases table.
    pub fn open(root: &Path) -> Result<Run, RunReadError> {
        Run::open_with(root, None)
    }

    /// The run at `root` with the rows of the cases that `keys` name (index or case id)
    /// only: what `figures --case` reads of a large run (two columns of every case, then
    /// those cases' rows).
    pub fn open_cases(root: &Path, keys: &[String]) -> Result<Run, RunReadError> {
        let dir = root.join(table::CASES);
        let ids = read_table_columns(&dir, Some(&[CASE_ID, cases::INDEX, cases::LABEL]))?;
        let (id, index) = (ids.texts(CASE_ID), ids.numbers(cases::INDEX));
        let label = ids.texts(cases::LABEL);
        let mut wanted = BTreeSet::new();
        if let (Some(id), Some(index), Some(label)) = (id, index, label) {
            for key in keys.iter().map(|k| CaseKey::new(k)) {
                for row in 0..ids.rows {
                    if key.names(&id[row], &label[row], index[row]) {
                        wanted.insert(id[row].clone());
                    }
                }
            }
        }
        Run::open_with(root, Some(&Arc::new(wanted)))
    }

    fn open_with(root: &Path, only: Option<&super::read::CaseSet>) -> Result<Run, RunReadError> {
        let not_a_run = |why: String| RunReadError::NotARun {
            path: root.to_path_buf(),
            why,
        };
        let out = OutDir::open(root).map_err(|e| not_a_run(e.to_string()))?;
        // In study order: the parts are written in completion order, which varies.
        let cases = read_table_where(&out.table(table::CASES), None, only)?.sorted_by(cases::INDEX);
        if cases.rows == 0 && only.is_none() {
            return Err(not_a_run("its cases table is empty".into()));
        }
        let run = Run {
            root: root.to_path_buf(),
            manifest: out.manifest,
            cases,
        };
        for column in [CASE_ID, cases::LABEL, cases::STATUS]
            .iter()
            .filter(|_| run.cases.rows > 0)
        {
            need(run.cases.texts(column), root, table::CASES, column)?;
        }
        Ok(run)
    }

    /// The rows of case `row` in `table` (its named columns only; `None`: all).
    pub fn rows_of(
        &self,
        table: &str,
        row: usize,
        columns: Option<&[&str]>,
    ) -> Result<Table, RunReadError> {
        let id = Arc::new(BTreeSet::from([self.case_ids()[row].clone()]));
        Ok(read_table_where(
            &self.root.join(table),
            columns,
            Some(&id),
        )?)
    }

    pub fn case_ids(&self) -> &[String] {
        self.cases.texts(CASE_ID).unwrap_or(&[])
    }

    pub fn labels(&self) -> &[String] {
        self.cases.texts(cases::LABEL).unwrap_or(&[])
    }

    /// A number of the cases table (NaN if missing or null).
    pub fn number(&self, column: &str, row: usize) -> f64 {
        self.cases.numbers(column).map_or(f64::NAN, |v| v[row])
    }

    /// A text of the cases table ("" if missing).
    pub fn text(&self, column: &str, row: usize) -> &str {
        self.cases.texts(column).map_or("", |v| &v[row])
    }

    /// The case rows matching an index, case id or label as `--case` gives it.
    pub fn find_case(&self, key: &str) -> Option<usize> {
        let key = CaseKey::new(key);
        (0..self.cases.rows).find(|&r| {
            key.names(
                self.text(CASE_ID, r),
                self.text(cases::LABEL, r),
                self.number(cases::INDEX, r),
            )
        })
    }

    /// The row of the case with these physical parameters (the paper's figures).
    pub fn find_paper_case(
        &self,
        trajectory: &str,
        material: &str,
        diameter_m: f64,
        platform_mass_kg: f64,
    ) -> Option<usize> {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
        (0..self.cases.rows).find(|&r| {
            self.text(&schema::parameter("trajectory"), r) == trajectory
                && self.text(&schema::parameter("material"), r) == material
                && close(self.number(&schema::parameter("diameter"), r), diameter_m)
                && close(
                    self.number(&schema::parameter("platform_mass"), r),
                    platform_mass_kg,
                )
        })
    }

    /// The phase-plane curves of x, y, z of one case, with their section points.
    pub fn phases(&self, row: usize) -> Result<[Phase; 3], RunReadError> {
        let mut out: [Phase; 3] = Default::default();
        let mut columns: Vec<&str> = AXES.iter().flat_map(|(x, v, _)| [*x, *v]).collect();
        let series = self.rows_of(table::SERIES, row, Some(&columns))?;
        columns = vec![sections::SECTION, sections::VALUE, sections::VELOCITY];
        let section_table = self.rows_of(table::SECTIONS, row, Some(&columns))?;
        for (phase, (x, v, axis)) in out.iter_mut().zip(AXES) {
            if series.rows > 0 {
                phase.displacement =
                    need(series.numbers(x), &self.root, table::SERIES, x)?.to_vec();
                phase.velocity = need(series.numbers(v), &self.root, table::SERIES, v)?.to_vec();
            }
            if let (Some(names), Some(values), Some(velocities)) = (
                section_table.texts(sections::SECTION),
                section_table.numbers(sections::VALUE),
                section_table.numbers(sections::VELOCITY),
            ) {
                for kind in ["velocity-zero", "stroboscopic"] {
                    let wanted = format!("{kind} {axis}");
                    phase.sections = (0..section_table.rows)
                        .filter(|&i| names[i] == wanted)
                        .map(|i| (values[i], velocities[i]))
                        .collect();
                    if !phase.sections.is_empty() {
                        phase.section_kind = Some(kind);
                        break;
                    }
                }
            }
        }
        Ok(out)
    }
}
