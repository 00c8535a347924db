//! The sweep: every case of a study (or of one shard) across cores with rayon, one
//! reused workspace per worker, results streamed through a bounded channel to the writer,
//! which flushes them in batches as complete part files. A failing case is a row; a crash
//! loses at most the batch in flight; `--resume` skips the cases already written.

pub mod cost;
pub mod progress;
pub mod schedule;
pub mod stop;
pub mod work;

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::case::batch::LaneWorkspaces;

use crate::case::result::{CaseResult, Status};
use crate::case::{Asked, Shared};
use crate::output::layout::{LayoutError, OutDir};
use crate::output::provenance::{Provenance, RunRecord};
use crate::output::schema::table;
pub use crate::output::shard::Shard;
use crate::output::{extend, lock, parquet, replace, tables};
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
    /// A wall-clock limit per case, s, over the study's `simulation.max_wall_time`.
    pub case_timeout: Option<f64>,
    /// Statuses whose cases run again, their rows replaced (`--retry failed,diverged`).
    pub retry: Vec<String>,
    /// Cases per core in lockstep (`--lanes`: 1, 2, 4 or 8; 1 runs every case alone).
    pub lanes: usize,
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub ok: usize,
    /// Cases that buckled at their static start (a finding: not a failure).
    pub buckled: usize,
    pub diverged: usize,
    pub failed: usize,
    /// Cases stopped at their wall-clock limit.
    pub timeout: usize,
    /// Cases of this shard found already written.
    pub skipped: usize,
    /// Of those, how many had not ended ok.
    pub skipped_not_ok: usize,
    /// Cases run again by `--retry` (their old rows replaced).
    pub retried: usize,
    /// The signal that stopped the run early, if one did.
    pub stopped: Option<stop::Signal>,
    /// Cases cut or not started because of it (to run with `--resume`).
    pub not_run: usize,
    /// The first cases of this run that diverged, failed or timed out: (index, label, status,
    /// message), in the order they ended.
    pub not_ok: Vec<(usize, String, &'static str, String)>,
    /// Cases given to lockstep batches (`--lanes`), of those run.
    pub in_lockstep: usize,
    pub wall_time_s: f64,
}

impl Summary {
    pub fn any_failed(&self) -> bool {
        self.not_ok_count() + self.skipped_not_ok > 0
    }

    /// Cases of this run that diverged, failed or timed out.
    pub fn not_ok_count(&self) -> usize {
        self.diverged + self.failed + self.timeout
    }

    /// Cases of this run that ended, however.
    fn ended(&self) -> usize {
        self.ok + self.buckled + self.not_ok_count()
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
/// Cases being retried (`retried`) replace their old rows table by table
/// (`output::replace`, under the directory's exclusive lock); new cases add parts under
/// the shared lock, beside other shards.
fn flush(
    out: &OutDir,
    study: &Study,
    provenance: &Provenance,
    part: (Shard, &str, usize),
    retried: &HashSet<String>,
    batch: &mut Vec<CaseResult>,
) -> Result<(), RunError> {
    let (shard, run, seq) = part;
    let hash = &out.manifest.study_hash;
    if batch.is_empty() {
        return Ok(());
    }
    batch.sort_by_key(|r| r.index);
    let rows: Vec<(&ResolvedCase, &CaseResult)> =
        batch.iter().map(|r| (study.case_at(r.index), r)).collect();
    let name = part_name(shard, run, seq);
    let meta = |t: &str| tables::metadata(t, hash, &study.name, provenance);
    let mut parts = Vec::new();
    if study.output.series {
        parts.push((
            table::SERIES,
            tables::series_batch(&rows, meta(table::SERIES)),
        ));
    }
    parts.push((table::LIMBS, tables::limbs_batch(&rows, meta(table::LIMBS))));
    parts.push((
        table::SECTIONS,
        tables::sections_batch(&rows, meta(table::SECTIONS)),
    ));
    parts.push((
        table::LYAPUNOV,
        tables::lyapunov_batch(&rows, meta(table::LYAPUNOV)),
    ));
    parts.push((
        table::CASES,
        tables::cases_batch(&study.declared_columns(), &rows, meta(table::CASES)),
    ));
    let replacing: HashSet<String> = rows
        .iter()
        .map(|(c, _)| c.case_id.clone())
        .filter(|id| retried.contains(id))
        .collect();
    let failed = |path: std::path::PathBuf| move |source| RunError::Write { path, source };
    if replacing.is_empty() {
        let _lock = lock::shared(&out.root).map_err(failed(lock::path(&out.root)))?;
        for (t, b) in parts {
            let groups = parquet::Groups::of_table(t);
            parquet::write_part(&b, &out.staging(), &out.table(t), &name, groups)
                .map_err(failed(out.table(t).join(&name)))?;
        }
    } else {
        let _lock = lock::exclusive(&out.root).map_err(failed(lock::path(&out.root)))?;
        // Every table, also one this batch adds nothing to (series off): no old rows stay.
        for t in table::ALL {
            let add = parts
                .iter()
                .filter(|(p, _)| *p == t)
                .map(|(_, b)| (name.clone(), b.clone()))
                .collect();
            let change = replace::Change {
                drop: replacing.clone(),
                add,
                ..Default::default()
            };
            replace::apply(&out.root, t, &shard.part_prefix(), change)
                .map_err(failed(out.table(t)))?;
        }
    }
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
    let prepare = || {
        OutDir::prepare(
            &options.out,
            study,
            options.shard,
            options.resume,
            options.overwrite,
            &provenance,
        )
    };
    let out = match prepare() {
        // Another study's run: with --resume, extended to this one if they are compatible.
        Err(LayoutError::Mismatch { .. }) if options.resume => {
            extend::extend(&options.out, study, options.shard, &provenance)?;
            prepare()?
        }
        other => other?,
    };
    let mine: Vec<&ResolvedCase> = study
        .cases
        .iter()
        .filter(|c| options.shard.contains(c.index))
        .collect();
    let mut summary = Summary::default();
    let retried: HashSet<String> = mine
        .iter()
        .filter(|c| {
            out.done
                .get(&c.case_id)
                .is_some_and(|s| options.retry.contains(s))
        })
        .map(|c| c.case_id.clone())
        .collect();
    summary.retried = retried.len();
    let todo: Vec<&ResolvedCase> = mine
        .iter()
        .filter(|c| match out.done.get(&c.case_id) {
            Some(_) if retried.contains(&c.case_id) => true,
            Some(status) => {
                summary.skipped += 1;
                summary.skipped_not_ok += !crate::case::result::ended_fine(status) as usize;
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
    let record_name = format!(
        "{}{run_id}",
        options.shard.part_prefix().replacen("part-", "run-", 1)
    );
    out.record_run(
        &record_name,
        &RunRecord {
            provenance: provenance.clone(),
            ended_unix_s: None,
            cases: Default::default(),
            stopped_by: None,
        },
    )?;
    let shared = Shared::default();
    let asked = Asked {
        indicators: &study.indicators,
        every: study.output.every,
        cancel: Some(stop::flag()),
        time_limit_s: options.case_timeout,
    };
    let mut progress = Progress::new(todo.len() as u64, options.quiet);
    let (tx, rx) = mpsc::sync_channel::<CaseResult>(2 * threads);
    let mut batch = Vec::new();
    let mut seq = 0;
    let mut last_flush = Instant::now();
    let write = |seq: usize, batch: &mut Vec<CaseResult>| {
        let part = (options.shard, run_id.as_str(), seq);
        flush(&out, study, &provenance, part, &retried, batch)
    };
    let tangent = study.indicators.lyapunov.enabled;
    let work = schedule::order(work::group(&todo, &asked, options.lanes), threads, |w| {
        cost::batch_core_s(w.cases(), tangent, study.output.every)
    });
    summary.in_lockstep = work.iter().map(work::Work::in_lockstep).sum();
    let next = AtomicUsize::new(0);
    let written = std::thread::scope(|scope| -> Result<(), RunError> {
        scope.spawn(|| {
            // Each worker takes the next unit left (the schedule's order), so the list's
            // order is the order units start in.
            pool.broadcast(|_| {
                let (mut workspace, mut lanes) = (None::<Workspace>, LaneWorkspaces::default());
                while stop::requested().is_none() {
                    // a clean stop: start no further case
                    let Some(item) = work.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    for result in work::run(item, asked, &mut workspace, &mut lanes, &shared) {
                        let _ = tx.send(result);
                    }
                }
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
                Status::Timeout => summary.timeout += 1,
            }
            let bad = !result.status.is_fine();
            if bad && summary.not_ok.len() < NOT_OK_LISTED {
                let label = study.case_at(result.index).label.clone();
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
        summary.not_run = todo.len() - summary.ended();
    }
    out.record_run(&record_name, &summary.record(&provenance))?;
    // Staged files are gone once their batch landed: an empty .staging is not left
    // behind (a sibling shard that still writes recreates it).
    let _ = std::fs::remove_dir(out.staging());
    Ok(summary)
}

impl Summary {
    /// This run's record for `OUT/runs/`.
    fn record(&self, provenance: &Provenance) -> RunRecord {
        let cases = [
            ("ok", self.ok),
            ("buckled", self.buckled),
            ("diverged", self.diverged),
            ("failed", self.failed),
            ("timeout", self.timeout),
            ("retried", self.retried),
            ("already_done", self.skipped),
            ("not_run", self.not_run),
        ];
        RunRecord {
            provenance: provenance.clone(),
            ended_unix_s: Some(crate::output::provenance::now_unix_s()),
            cases: cases.iter().map(|(k, n)| (k.to_string(), *n)).collect(),
            stopped_by: self.stopped.map(|s| s.name().to_string()),
        }
    }
}

/// Whether a case that arrived after a stop request ended before its duration (cut at a
/// step, or ended early on its own: either way it runs again on `--resume`, which gives
/// the same values).
fn was_cut(study: &Study, result: &CaseResult) -> bool {
    let sim = &study.case_at(result.index).params.simulation;
    let last_step = sim.steps() as f64 * sim.dt;
    result.record.end_time_s < last_step * (1.0 - 1e-12)
}
