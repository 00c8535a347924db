//! `kedsweep status OUT`: how far a run is, per shard — cases ok, failed (diverged or
//! failed) and missing — and the shard list to resubmit (`--array=` of a Slurm job array).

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
    let dir = OutDir::open(out)?;
    let study = Study::load(
        &out.join("study.toml"),
        &LoadOptions {
            max_cases: u64::MAX,
            max_steps: u64::MAX,
            max_total_steps: u64::MAX,
        },
    )
    .map_err(|e| {
        StatusError::Study(format!(
            "{}: the resolved study does not load: {e}",
            out.display()
        ))
    })?;
    let n = shards.unwrap_or(dir.manifest.shard_count).max(1);
    let mut list: Vec<ShardStatus> = (0..n)
        .map(|shard| ShardStatus {
            shard,
            cases: 0,
            ok: 0,
            failed: 0,
            missing: 0,
        })
        .collect();
    for case in &study.cases {
        let s = &mut list[case.index % n];
        s.cases += 1;
        match dir.done.get(&case.case_id).map(String::as_str) {
            Some("ok") | Some("buckled") => s.ok += 1,
            Some(_) => s.failed += 1,
            None => s.missing += 1,
        }
    }
    Ok(RunStatus {
        study: study.name,
        shard_count: n,
        shards: list,
        created_by: dir.manifest.created_by.clone(),
    })
}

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
    match s.resubmit().as_str() {
        "" => out.push_str("complete: every case has a row\n"),
        list => out.push_str(&format!("resubmit: --array={list}\n")),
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
