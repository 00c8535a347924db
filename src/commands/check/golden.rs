//! The golden data of a study: per case the compared quantities (`cases.csv`) and the
//! platform's x, y, z phase series down-sampled (`series.csv`), plus `golden.json` with
//! provenance. Plain CSV so that a changed golden set reads as a diff in review; numbers
//! are written in Rust's shortest round-trip form, so they read back bit for bit.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::output::run::{Run, RunReadError};
use crate::output::schema::{T_S, cases, series, table};

/// At most this many series rows per case are kept.
pub const SERIES_POINTS: usize = 100;

/// The text quantities compared exactly.
pub const TEXTS: [&str; 5] = [
    cases::STATUS,
    cases::LLE_STATUS,
    "label_x",
    "label_y",
    "label_z",
];

/// The series columns compared by relative RMS.
pub const SERIES: [&str; 6] = [
    series::STATE[0],
    series::STATE[1],
    series::STATE[2],
    series::STATE[6],
    series::STATE[7],
    series::STATE[8],
];

/// One case of a golden set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GoldenCase {
    pub label: String,
    pub case_id: String,
    pub texts: BTreeMap<String, String>,
    pub numbers: BTreeMap<String, f64>,
    /// Per series column, the down-sampled values (and `t_s`).
    pub series: BTreeMap<String, Vec<f64>>,
}

/// `golden.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoldenMeta {
    pub study_name: String,
    pub study_hash: String,
    pub kedsweep_version: String,
    pub git_revision: Option<String>,
    pub case_count: usize,
    pub series_points_per_case: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct GoldenSet {
    pub meta: GoldenMeta,
    /// By case label, in study order.
    pub cases: Vec<GoldenCase>,
}

/// Why golden data cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    #[error("{0}: no golden data (golden.json, cases.csv, series.csv); create it with --update")]
    Missing(PathBuf),
    #[error("{path}: {why}")]
    Malformed { path: PathBuf, why: String },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl GoldenSet {
    /// The golden set of a finished run.
    pub fn of_run(run: &Run, numbers: &[&str]) -> Result<GoldenSet, RunReadError> {
        let mut cases = Vec::new();
        let columns: Vec<&str> = std::iter::once(T_S).chain(SERIES).collect();
        for row in 0..run.cases.rows {
            let id = run.case_ids()[row].clone();
            let mut case = GoldenCase {
                label: run.labels()[row].clone(),
                case_id: id.clone(),
                ..GoldenCase::default()
            };
            for t in TEXTS {
                case.texts.insert(t.into(), run.text(t, row).to_string());
            }
            for n in numbers {
                case.numbers.insert((*n).into(), run.number(n, row));
            }
            let series = run.rows_of(table::SERIES, row, Some(&columns))?;
            let stride = series.rows.div_ceil(SERIES_POINTS).max(1);
            for column in std::iter::once(T_S).chain(SERIES) {
                let values = series.numbers(column).ok_or_else(|| RunReadError::Column {
                    path: run.root.clone(),
                    table: table::SERIES.into(),
                    column: column.into(),
                })?;
                case.series.insert(
                    column.into(),
                    values.iter().step_by(stride).copied().collect(),
                );
            }
            cases.push(case);
        }
        // In study order: the run reader sorts its cases by index.
        Ok(GoldenSet {
            meta: GoldenMeta {
                study_name: run.manifest.study_name.clone(),
                study_hash: run.manifest.study_hash.clone(),
                kedsweep_version: run.manifest.kedsweep_version.clone(),
                git_revision: run.manifest.git_revision.clone(),
                case_count: run.cases.rows,
                series_points_per_case: SERIES_POINTS,
            },
            cases,
        })
    }

    /// Writes the three files into `dir` (each staged and renamed into place).
    pub fn write(&self, dir: &Path) -> Result<(), GoldenError> {
        let fail = |path: &Path| {
            let path = path.to_path_buf();
            move |source| GoldenError::Write { path, source }
        };
        std::fs::create_dir_all(dir).map_err(fail(dir))?;
        let numbers: Vec<&String> = self
            .cases
            .first()
            .map_or(vec![], |c| c.numbers.keys().collect());
        let mut head: Vec<String> = vec!["label".into(), "case_id".into()];
        head.extend(TEXTS.iter().map(|t| t.to_string()));
        head.extend(numbers.iter().map(|n| n.to_string()));
        let mut rows = vec![head];
        for c in &self.cases {
            let mut row = vec![c.label.clone(), c.case_id.clone()];
            row.extend(TEXTS.iter().map(|t| c.texts[*t].clone()));
            row.extend(numbers.iter().map(|n| format!("{}", c.numbers[*n])));
            rows.push(row);
        }
        let cases = csv_text(&rows);
        let mut head: Vec<String> = vec!["label".into(), "t_s".into()];
        head.extend(SERIES.iter().map(|s| s.to_string()));
        let mut rows = vec![head];
        for c in &self.cases {
            for i in 0..c.series["t_s"].len() {
                let mut row = vec![c.label.clone(), format!("{}", c.series["t_s"][i])];
                row.extend(SERIES.iter().map(|s| format!("{}", c.series[*s][i])));
                rows.push(row);
            }
        }
        let series = csv_text(&rows);
        let meta = serde_json::to_string_pretty(&self.meta).expect("plain data serialises") + "\n";
        for (name, text) in [
            ("cases.csv", cases),
            ("series.csv", series),
            ("golden.json", meta),
        ] {
            let path = dir.join(name);
            let staging = dir.join(format!(".{name}.partial"));
            std::fs::write(&staging, text).map_err(fail(&staging))?;
            std::fs::rename(&staging, &path).map_err(fail(&path))?;
        }
        Ok(())
    }

    /// Reads a golden set written by [`GoldenSet::write`].
    pub fn read(dir: &Path) -> Result<GoldenSet, GoldenError> {
        let meta_path = dir.join("golden.json");
        if !meta_path.is_file() {
            return Err(GoldenError::Missing(dir.to_path_buf()));
        }
        let malformed = |path: &Path, why: String| GoldenError::Malformed {
            path: path.to_path_buf(),
            why,
        };
        let text = std::fs::read_to_string(&meta_path)
            .map_err(|e| malformed(&meta_path, e.to_string()))?;
        let meta: GoldenMeta =
            serde_json::from_str(&text).map_err(|e| malformed(&meta_path, e.to_string()))?;
        let cases_path = dir.join("cases.csv");
        let mut cases: Vec<GoldenCase> = Vec::new();
        let mut reader = csv::Reader::from_path(&cases_path)
            .map_err(|e| malformed(&cases_path, e.to_string()))?;
        let headers: Vec<String> = reader
            .headers()
            .map_err(|e| malformed(&cases_path, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(|e| malformed(&cases_path, e.to_string()))?;
            let mut case = GoldenCase::default();
            for (name, cell) in headers.iter().zip(record.iter()) {
                match name.as_str() {
                    "label" => case.label = cell.into(),
                    "case_id" => case.case_id = cell.into(),
                    n if TEXTS.contains(&n) => {
                        case.texts.insert(n.into(), cell.into());
                    }
                    n => {
                        let v: f64 = cell.parse().map_err(|_| {
                            malformed(
                                &cases_path,
                                format!("line {}: {n} = {cell:?} is not a number", line + 2),
                            )
                        })?;
                        case.numbers.insert(n.into(), v);
                    }
                }
            }
            cases.push(case);
        }
        let series_path = dir.join("series.csv");
        let mut reader = csv::Reader::from_path(&series_path)
            .map_err(|e| malformed(&series_path, e.to_string()))?;
        let headers: Vec<String> = reader
            .headers()
            .map_err(|e| malformed(&series_path, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(|e| malformed(&series_path, e.to_string()))?;
            let label = record.get(0).unwrap_or_default();
            let case = cases.iter_mut().find(|c| c.label == label).ok_or_else(|| {
                malformed(
                    &series_path,
                    format!("line {}: case {label:?} is not in cases.csv", line + 2),
                )
            })?;
            for (name, cell) in headers.iter().zip(record.iter()).skip(1) {
                let v: f64 = cell.parse().map_err(|_| {
                    malformed(
                        &series_path,
                        format!("line {}: {name} = {cell:?} is not a number", line + 2),
                    )
                })?;
                case.series.entry(name.clone()).or_default().push(v);
            }
        }
        Ok(GoldenSet { meta, cases })
    }
}

fn csv_text(rows: &[Vec<String>]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.write_record(row).expect("writing to memory cannot fail");
    }
    String::from_utf8(w.into_inner().expect("writing to memory cannot fail"))
        .expect("the cells are UTF-8")
}
