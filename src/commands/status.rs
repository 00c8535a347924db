//! `kedsweep status OUT`: how far a run is, per shard — cases ok, failed (any status but
//! ok and buckled) and missing — the cases that did not end ok with their messages, the
//! command that retries them, and the shard lists to resubmit (`--array=` of a Slurm job
//! array).

use std::path::Path;

use crate::output::layout::{LayoutError, OutDir};
use crate::study::{LoadOptions, Study};

#[derive(Debug, Clone, PartialEq)]
pub struct ShardStatus {
    pub shard: usize,
    pub cases: usize,
    pub ok: usize,
    pub failed: usize,
    pub missing: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RunStatus {
    pub study: String,
    pub shard_count: usize,
    pub shards: Vec<ShardStatus>,
    /// The provenance of the run that created the directory.
    pub created_by: Option<crate::output::provenance::Provenance>,
    /// The cases that did not end ok or buckled, in index order.
    pub not_ok: Vec<NotOk>,
    /// Every study that contributed, first to last.
    pub studies: Vec<crate::output::provenance::Contribution>,
    pub out: std::path::PathBuf,
}

/// A case that did not end ok.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NotOk {
    pub index: usize,
    pub case_id: String,
    pub label: String,
    pub status: String,
    /// The first line of its message.
    pub message: String,
}

impl RunStatus {
    /// Shards with missing cases, as a Slurm `--array=` list.
    pub fn resubmit(&self) -> String {
        let list: Vec<String> = self
            .shards
            .iter()
            .filter(|s| s.missing > 0)
            .map(|s| s.shard.to_string())
            .collect();
        list.join(",")
    }

    pub fn total(&self, f: impl Fn(&ShardStatus) -> usize) -> usize {
        self.shards.iter().map(f).sum()
    }

    /// The statuses to retry, as `--retry` takes them (empty: nothing to retry).
    pub fn retry_statuses(&self) -> String {
        let mut words: Vec<&str> = self.not_ok.iter().map(|c| c.status.as_str()).collect();
        words.sort();
        words.dedup();
        words.join(",")
    }

    /// The command that retries the cases not ok (on one machine).
    pub fn retry_command(&self) -> Option<String> {
        let statuses = self.retry_statuses();
        (!statuses.is_empty()).then(|| {
            let out = self.out.display();
            format!("kedsweep run {out}/study.toml --out {out} --retry {statuses}")
        })
    }

    /// Shards with missing cases or cases to retry, as a Slurm `--array=` list.
    pub fn resubmit_with_retry(&self) -> String {
        let n = self.shard_count;
        let list: Vec<String> = self
            .shards
            .iter()
            .filter(|s| s.missing > 0 || self.not_ok.iter().any(|c| c.index % n == s.shard))
            .map(|s| s.shard.to_string())
            .collect();
        list.join(",")
    }
}

#[derive(Debug, thiserror::Error)]
pub enum StatusError {
    #[error(transparent)]
    Layout(#[from] LayoutError),
    #[error("{0}")]
    Study(String),
}

/// Reads OUT: its resolved study (for the cases), its manifest (for the shard count,
/// unless `shards` overrides it) and its cases parts.
pub fn read(out: &Path, shards: Option<usize>) -> Result<RunStatus, StatusError> {
    if !out.is_dir() {
        return Err(StatusError::Study(format!(
            "{} does not exist; pass the --out directory of a `kedsweep run` (by default results/<study name>)",
            out.display()
        )));
    }
    let dir = OutDir::open(out).map_err(|e| match e {
        LayoutError::Foreign { path, why } => StatusError::Study(format!(
            "{} is not the output directory of a `kedsweep run` ({why}); pass the --out directory of a run",
            path.display()
        )),
        e => StatusError::Layout(e),
    })?;
    let study = Study::load(&out.join("study.toml"), &LoadOptions::unlimited()).map_err(|e| {
        StatusError::Study(format!(
            "{}: the resolved study does not load: {e}",
            out.display()
        ))
    })?;
    let n = shards.unwrap_or(dir.manifest.shard_count).max(1);
    let messages = not_ok_messages(out, &dir)?;
    let mut list: Vec<ShardStatus> = (0..n)
        .map(|shard| ShardStatus {
            shard,
            cases: 0,
            ok: 0,
            failed: 0,
            missing: 0,
        })
        .collect();
    let mut not_ok = Vec::new();
    for case in &study.cases {
        let s = &mut list[case.index % n];
        s.cases += 1;
        match dir.done.get(&case.case_id).map(String::as_str) {
            Some(status) if crate::case::result::ended_fine(status) => s.ok += 1,
            Some(status) => {
                s.failed += 1;
                not_ok.push(NotOk {
                    index: case.index,
                    case_id: case.case_id.clone(),
                    label: case.label.clone(),
                    status: status.to_string(),
                    message: messages.get(&case.case_id).cloned().unwrap_or_default(),
                });
            }
            None => s.missing += 1,
        }
    }
    Ok(RunStatus {
        study: study.name,
        shard_count: n,
        shards: list,
        created_by: dir.manifest.created_by.clone(),
        not_ok,
        studies: dir.manifest.studies.clone(),
        out: out.to_path_buf(),
    })
}

/// `case_id → first line of its message` of the cases that did not end ok.
fn not_ok_messages(
    out: &Path,
    dir: &OutDir,
) -> Result<std::collections::HashMap<String, String>, StatusError> {
    use crate::output::schema::{CASE_ID, cases, table};
    if dir
        .done
        .values()
        .all(|s| crate::case::result::ended_fine(s))
    {
        return Ok(Default::default());
    }
    let t = crate::output::read::read_table_columns(
        &out.join(table::CASES),
        Some(&[CASE_ID, cases::MESSAGE]),
    )
    .map_err(LayoutError::from)?;
    let (ids, messages) = (
        t.texts(CASE_ID).unwrap_or(&[]),
        t.texts(cases::MESSAGE).unwrap_or(&[]),
    );
    Ok(ids
        .iter()
        .zip(messages)
        .map(|(id, m)| (id.clone(), m.lines().next().unwrap_or("").to_string()))
        .collect())
}

/// How many not-ok cases `status` lists in its text.
const LISTED: usize = 10;

pub fn to_json(s: &RunStatus) -> serde_json::Value {
    let shards: Vec<serde_json::Value> = s
        .shards
        .iter()
        .map(|x| serde_json::json!({ "shard": x.shard, "cases": x.cases, "ok": x.ok, "failed": x.failed, "missing": x.missing }))
        .collect();
    serde_json::json!({
        "study": s.study,
        "shard_count": s.shard_count,
        "cases": s.total(|x| x.cases),
        "ok": s.total(|x| x.ok),
        "failed": s.total(|x| x.failed),
        "missing": s.total(|x| x.missing),
        "complete": s.total(|x| x.missing) == 0,
        "resubmit": s.resubmit(),
        "shards": shards,
        "created_by": s.created_by,
        "not_ok": s.not_ok,
        "retry": s.retry_command(),
        "resubmit_retry": s.resubmit_with_retry(),
        "studies": s.studies,
        "runs": crate::output::layout::OutDir::runs(&s.out),
    })
}

pub fn to_text(s: &RunStatus) -> String {
    let mut out = format!(
        "study \"{}\": {} cases, {} ok, {} failed, {} missing ({} shard{})\nshard  cases  ok  failed  missing\n",
        s.study,
        s.total(|x| x.cases),
        s.total(|x| x.ok),
        s.total(|x| x.failed),
        s.total(|x| x.missing),
        s.shard_count,
        if s.shard_count == 1 { "" } else { "s" }
    );
    for x in &s.shards {
        out.push_str(&format!(
            "{:>5}  {:>5}  {:>2}  {:>6}  {:>7}\n",
            x.shard, x.cases, x.ok, x.failed, x.missing
        ));
    }
    if !s.not_ok.is_empty() {
        out.push_str(&format!("not ok ({}):\n", s.not_ok.len()));
        for c in s.not_ok.iter().take(LISTED) {
            out.push_str(&format!(
                "  case {} ({}) {}: {}\n",
                c.index, c.label, c.status, c.message
            ));
        }
        if s.not_ok.len() > LISTED {
            out.push_str(&format!(
                "  … and {} more (`kedsweep status {} --json` lists all)\n",
                s.not_ok.len() - LISTED,
                s.out.display()
            ));
        }
    }
    match s.resubmit().as_str() {
        "" => out.push_str("complete: every case has a row\n"),
        list => out.push_str(&format!("resubmit: --array={list}\n")),
    }
    if let Some(command) = s.retry_command() {
        out.push_str(&format!("retry: {command}\n"));
        if s.shard_count > 1 {
            out.push_str(&format!(
                "retry on Slurm: sbatch --array={} scripts/slurm/sweep.sbatch {}/study.toml {} {} --retry {}\n",
                s.resubmit_with_retry(),
                s.out.display(),
                s.out.display(),
                s.shard_count,
                s.retry_statuses()
            ));
        }
    }
    out
}

/// `kedsweep status OUT`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The output directory of a run.
    out: std::path::PathBuf,
    /// Report by this many shards (default: the shard count of the run).
    #[arg(long, value_name = "N")]
    shards: Option<usize>,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> super::Outcome {
    let status = read(&args.out, args.shards)?;
    if args.json {
        println!("{}", to_json(&status));
    } else {
        print!("{}", to_text(&status));
    }
    Ok(super::ExitCode::Success)
}
