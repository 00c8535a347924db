//! The sweep: every case of a study (or of one shard) across cores with rayon, one
//! reused workspace per worker, results streamed through a bounded channel to the writer,
//! which flushes them in batches as complete part files. A failing case is a row; a crash
//! loses at most the batch in flight; `--resume` skips the cases already written.

pub mod progress;
pub mod stop;

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::case::result::{CaseResult, Status};
use crate::case::{self, Asked, Shared};
use crate::output::layout::{LayoutError, OutDir};
use crate::output::provenance::Provenance;
use crate::output::schema::table;
pub use crate::output::shard::Shard;
use crate::output::{parquet, tables};
use crate::solve::newmark::Workspace;
use crate::study::{ResolvedCase, Study};
use progress::Progress;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    pub threads: Option<usize>,
    pub shard: Shard,
    pub resume: bool,
    pub overwrite: bool,
    pub quiet: bool,
    /// Flush after this many cases …
    pub batch_cases: usize,
    /// … or this long after the last flush.
    pub batch_interval: Duration,
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub ok: usize,
    /// Cases that buckled at their static start (a finding: not a failure).
    pub buckled: usize,
    pub diverged: usize,
    pub failed: usize,
    /// Cases of this shard found already written.
    pub skipped: usize,
    /// Of those, how many had not ended ok.
    pub skipped_not_ok: usize,
    /// The signal that stopped the run early, if one did.
    pub stopped: Option<stop::Signal>,
    /// Cases cut or not started because of it (to run with `--resume`).
    pub not_run: usize,
    /// The first cases of this run that diverged or failed: (index, label, status,
    /// message), in the order they ended.
    pub not_ok: Vec<(usize, String, &'static str, String)>,
    pub wall_time_s: f64,
}

impl Summary {
    pub fn any_failed(&self) -> bool {
        self.diverged + self.failed + self.skipped_not_ok > 0
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Layout(#[from] LayoutError),
    #[error("cannot write results to {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot start {threads} worker threads: {message}")]
    Threads { threads: usize, message: String },
}

/// A name unique to this process and batch: shard, run start, process, sequence.
fn part_name(shard: Shard, run: &str, seq: usize) -> String {
    format!("{}{run}-{seq:06}.parquet", shard.part_prefix())
}

/// How many diverged or failed cases the summary names.
pub const NOT_OK_LISTED: usize = 5;

/// Writes one batch: series and limbs first, the cases part last (the batch's commit).
fn flush(
    out: &OutDir,
    study: &Study,
    provenance: &Provenance,
    shard: Shard,
    run: &str,
    seq: usize,
    batch: &mut Vec<CaseResult>,
) -> Result<(), RunError> {
    let hash = &out.manifest.study_hash;
    if batch.is_empty() {
        return Ok(());
    }
    batch.sort_by_key(|r| r.index);
    let rows: Vec<(&ResolvedCase, &CaseResult)> =
        batch.iter().map(|r| (&study.cases[r.index], r)).collect();
    let name = part_name(shard, run, seq);
    let staging = out.staging();
    let write = |name_of_table: &str, b: arrow_array::RecordBatch| {
        let dir = out.table(name_of_table);
        let groups = match name_of_table {
            table::SERIES => parquet::Groups::ByCase,
            _ => parquet::Groups::Rows,
        };
        parquet::write_part(&b, &staging, &dir, &name, groups).map_err(|source| RunError::Write {
            path: dir.join(&name),
            source,
        })
    };
    if study.output.series {
        write(
            table::SERIES,
            tables::series_batch(
                &rows,
                tables::metadata(table::SERIES, hash, &study.name, provenance),
            ),
        )?;
    }
    write(
        table::LIMBS,
        tables::limbs_batch(
            &rows,
            tables::metadata(table::LIMBS, hash, &study.name, provenance),
        ),
    )?;
    write(
        table::SECTIONS,
        tables::sections_batch(
            &rows,
            tables::metadata(table::SECTIONS, hash, &study.name, provenance),
        ),
    )?;
    write(
        table::LYAPUNOV,
        tables::lyapunov_batch(
            &rows,
            tables::metadata(table::LYAPUNOV, hash, &study.name, provenance),
        ),
    )?;
    write(
        table::CASES,
        tables::cases_batch(
            &study.declared_columns(),
            &rows,
            tables::metadata(table::CASES, hash, &study.name, provenance),
        ),
    )?;
    batch.clear();
    Ok(())
}

/// Runs the study (or its shard) into `options.out`.
pub fn run(study: &Study, options: &RunOptions) -> Result<Summary, RunError> {
    let threads = options.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let provenance = Provenance::of_this_process(threads, options.shard);
    let out = OutDir::prepare(
        &options.out,
        study,
        options.shard,
        options.resume,
        options.overwrite,
        &provenance,
    )?;
    let mine: Vec<&ResolvedCase> = study
        .cases
        .iter()
        .filter(|c| options.shard.contains(c.index))
        .collect();
    let mut summary = Summary::default();
    let todo: Vec<&ResolvedCase> = mine
        .iter()
        .filter(|c| match out.done.get(&c.case_id) {
            Some(status) => {
                summary.skipped += 1;
                summary.skipped_not_ok += !matches!(status.as_str(), "ok" | "buckled") as usize;
                false
            }
            None => true,
        })
        .copied()
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Threads {
            threads,
            message: e.to_string(),
        })?;
    let run_id = format!(
        "{:x}{:05x}",
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_millis())
            .unwrap_or(0),
        std::process::id() & 0xfffff
    );
    let shared = Shared::default();
    let asked = Asked {
        indicators: &study.indicators,
        every: study.output.every,
        cancel: Some(stop::flag()),
    };
    let mut progress = Progress::new(todo.len() as u64, options.quiet);
    let (tx, rx) = mpsc::sync_channel::<CaseResult>(2 * threads);
    let mut batch = Vec::new();
    let mut seq = 0;
    let mut last_flush = Instant::now();
    let write = |seq: usize, batch: &mut Vec<CaseResult>| {
        flush(&out, study, &provenance, options.shard, &run_id, seq, batch)
    };
    let written = std::thread::scope(|scope| -> Result<(), RunError> {
        scope.spawn(|| {
            pool.install(|| {
                todo.par_iter().for_each_init(
                    || None::<Workspace>,
                    |workspace, case| {
                        if stop::requested().is_some() {
                            return; // a clean stop: start no further case
                        }
                        let result = case::run(case, asked, workspace, &shared);
                        let _ = tx.send(result);
                    },
                );
            });
            drop(tx);
        });
        for result in rx {
            if stop::requested().is_some() && was_cut(study, &result) {
                continue; // cut by the stop: `--resume` runs it again
            }
            match result.status {
                Status::Ok => summary.ok += 1,
                Status::Buckled => summary.buckled += 1,
                Status::Diverged => summary.diverged += 1,
                Status::Failed => summary.failed += 1,
            }
            let bad = matches!(result.status, Status::Diverged | Status::Failed);
            if bad && summary.not_ok.len() < NOT_OK_LISTED {
                let label = study.cases[result.index].label.clone();
                let first_line = result.message.lines().next().unwrap_or("").to_string();
                summary
                    .not_ok
                    .push((result.index, label, result.status.name(), first_line));
            }
            progress.case(bad);
            batch.push(result);
            if batch.len() >= options.batch_cases || last_flush.elapsed() >= options.batch_interval
            {
                write(seq, &mut batch)?;
                seq += 1;
                last_flush = Instant::now();
            }
        }
        write(seq, &mut batch)
    });
    progress.finish();
    written?;
    summary.wall_time_s = progress.elapsed().as_secs_f64();
    summary.stopped = stop::requested();
    if summary.stopped.is_some() {
        let done = summary.ok + summary.buckled + summary.diverged + summary.failed;
        summary.not_run = todo.len() - done;
    }
    Ok(summary)
}

/// Whether a case that arrived after a stop request ended before its duration (cut at a
/// step, or ended early on its own: either way it runs again on `--resume`, which gives
/// the same values).
fn was_cut(study: &Study, result: &CaseResult) -> bool {
    let sim = &study.cases[result.index].params.simulation;
    let last_step = sim.steps() as f64 * sim.dt;
    result.record.end_time_s < last_step * (1.0 - 1e-12)
}
