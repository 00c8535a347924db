//! The sweep: every case of a study (or of one shard) across cores with rayon, one
//! reused workspace per worker, results streamed through a bounded channel to the writer,
//! which flushes them in batches as complete part files. A failing case is a row; a crash
//! loses at most the batch in flight; `--resume` skips the cases already written.

pub mod progress;
pub mod record;
pub mod result;
pub mod sections;
pub mod validity;

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use ndarray::ArrayView2;
use rayon::prelude::*;

use crate::chaos::convergence::{self, LleStatus};
use crate::chaos::label::Exponent;
use crate::chaos::sections::velocity_zero;
use crate::chaos::series::{LabelExponent, SeriesOptions, analyze_series_with};
use crate::fem::modal;
use crate::fem::model::MechanismModel;
use crate::output::layout::{LayoutError, OutDir};
use crate::output::{parquet, tables};
use crate::simulate;
use crate::solve::newmark::Workspace;
use crate::solve::tangent::{TangentSettings, Tangents};
use crate::solve::twin::{Twin, TwinSettings};
use crate::study::{Case, ModelKind, Study};
use progress::Progress;
use record::Recorder;
use result::{CaseResult, Coordinate, Lyapunov, REPORTED_MODES, Status};

/// `--shard I/N`: the cases with `index mod N = I`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text}: expected I/N with 0 ≤ I < N, e.g. 0/4");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    pub fn contains(&self, case_index: usize) -> bool {
        case_index % self.count == self.index
    }
}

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

/// A case's seed: its id read as hex.
fn seed_of(case: &Case) -> u64 {
    u64::from_str_radix(&case.case_id, 16).unwrap_or(0)
}

/// The tangent settings of a case, its seed from the case id.
fn tangents_for(case: &Case, study: &Study, n_dof: usize, transient: f64) -> Option<Tangents> {
    let l = &study.indicators.lyapunov;
    l.enabled.then(|| {
        Tangents::new(
            n_dof,
            l.vectors,
            TangentSettings {
                renorm_steps: l.renorm_steps as u64,
                transient,
                seed: seed_of(case),
            },
        )
    })
}

/// The twin of a case when `lyapunov.twin` asks for it, seeded like the tangents.
fn twin_for(case: &Case, study: &Study, n_dof: usize, transient: f64) -> Option<Twin> {
    let l = &study.indicators.lyapunov;
    (l.enabled && l.twin).then(|| {
        Twin::new(
            n_dof,
            TwinSettings {
                renorm_steps: l.renorm_steps as u64,
                transient,
                d0: l.d0,
                seed: seed_of(case),
            },
        )
    })
}

/// λ₁, its status by the rule of `chaos::convergence` and its batch-means error.
fn lyapunov_of(t: &Tangents, twin: Option<&Twin>, transient_s: f64) -> Lyapunov {
    let lle = t.estimate();
    let n = t.growth_logs.len();
    let interval = if n > 0 { t.window() / n as f64 } else { 0.0 };
    let status = convergence::status(lle, n, interval, &t.running);
    let note = convergence::explain(status, lle, n, interval, &t.running);
    let twin_per_s = twin.and_then(Twin::estimate);
    let note = match (twin.is_some() && twin_per_s.is_none(), note) {
        (true, Some(n)) => Some(format!("{n}; twin: no window counted")),
        (true, None) => Some("twin: no window counted".to_string()),
        (false, n) => n,
    };
    Lyapunov {
        lle_per_s: lle,
        status,
        standard_error: convergence::batch_means(&t.growth_logs, interval),
        note,
        transient_s,
        window_s: t.window(),
        running: t.running.clone(),
        twin_per_s,
    }
}

/// Series indicators and velocity-zero sections of the platform coordinates from the
/// recorded series; the labels use the tangent λ₁ only when it converged.
fn coordinates_of(
    series: ArrayView2<f64>,
    model: ModelKind,
    study: &Study,
    seed: u64,
    lyapunov: Option<&Lyapunov>,
) -> Vec<Coordinate> {
    let exponent = match lyapunov.and_then(|l| Some((l.lle_per_s?, l.status))) {
        Some((l, LleStatus::Converged)) => Exponent::Converged(l),
        _ => Exponent::None,
    };
    let options = SeriesOptions {
        seed,
        c_count: study.indicators.zero_one_c_count,
        exponent: LabelExponent::Given(exponent),
    };
    let names: &[&'static str] = match model {
        ModelKind::Mechanism => &["x", "y", "z"],
        ModelKind::Duffing => &["x"],
    };
    names
        .iter()
        .map(|&name| {
            let (xc, vc) = sections::columns(model, name).expect("a model coordinate");
            let (t, x, v) = (series.column(0), series.column(xc), series.column(vc));
            Coordinate {
                name,
                indicators: analyze_series_with(t, x, Some(v), &options).ok(),
                section: velocity_zero(t, x, v),
            }
        })
        .collect()
}

/// Integrates one case and gathers what the tables need; a panic becomes a failed row.
pub fn run_one(
    case: &Case,
    study: &Study,
    workspace: &mut Option<Workspace>,
    shared: &simulate::Shared,
) -> CaseResult {
    let started = Instant::now();
    let mechanism = case.params.model == ModelKind::Mechanism;
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        faer::set_global_parallelism(faer::Par::Seq);
        let model = mechanism.then(|| MechanismModel::new(case).ok()).flatten();
        let frequencies_hz = model.as_ref().and_then(|model| {
            let frozen = model.freeze(&model.pose(0.0));
            let modes = modal::modes(model, &frozen, None, REPORTED_MODES).ok()?;
            (modes.len() == REPORTED_MODES).then(|| std::array::from_fn(|k| modes[k].frequency_hz))
        });
        let n_dof = model.as_ref().map_or(1, |m| m.n_dof());
        let f1_hz = frequencies_hz.map(|f: [f64; REPORTED_MODES]| f[0]);
        let rate = simulate::decay_rate_at(case, model.as_ref(), f1_hz);
        let transient = simulate::transient_of(case, study.indicators.lyapunov.transient, rate);
        let mut tangents = tangents_for(case, study, n_dof, transient);
        let mut twin = twin_for(case, study, n_dof, transient);
        let mut recorder = Recorder::new(study.output.every)
            .stopping_on_yield(case.params.simulation.stop_on_yield);
        let run = simulate::run_case_with_tangents(
            case,
            workspace,
            shared,
            &mut recorder,
            simulate::Riders {
                tangents: tangents.as_mut(),
                twin: twin.as_mut(),
            },
        );
        (
            run,
            frequencies_hz,
            recorder,
            tangents
                .as_ref()
                .map(|t| lyapunov_of(t, twin.as_ref(), transient)),
        )
    }));
    let seed = seed_of(case);
    match attempt {
        Ok((run, frequencies_hz, record, lyapunov)) => {
            let (status, mut message) = CaseResult::status_of(&run);
            if let (Status::Ok, true, Some((limb, t))) =
                (status, record.stopped_on_yield(), record.first_yield())
            {
                message = format!(
                    "stopped at the first yield (simulation.stop_on_yield): limb {limb} at {t:.4} s"
                );
            }
            let series = record.series();
            let model = case.params.model;
            let coordinates = coordinates_of(series.view(), model, study, seed, lyapunov.as_ref());
            let forcing_period = (!mechanism)
                .then(|| 2.0 * std::f64::consts::PI / case.params.duffing.forcing_frequency);
            let sections = sections::configured(
                series.view(),
                &study.indicators.sections,
                model,
                forcing_period,
            );
            CaseResult {
                index: case.index,
                status,
                message,
                run,
                frequencies_hz,
                record,
                wall_time_s: started.elapsed().as_secs_f64(),
                lyapunov,
                coordinates,
                sections,
            }
        }
        Err(panic) => {
            *workspace = None; // it may be half-updated
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
            CaseResult {
                index: case.index,
                status: Status::Failed,
                message: format!("internal error: {}", what.unwrap_or_else(|| "panic".into())),
                run: simulate::CaseRun::failed(String::new()),
                frequencies_hz: None,
                record: Recorder::new(study.output.every),
                wall_time_s: started.elapsed().as_secs_f64(),
                lyapunov: None,
                coordinates: Vec::new(),
                sections: Vec::new(),
            }
        }
    }
}

/// A name unique to this process and batch: shard, run start, process, sequence.
fn part_name(shard: Shard, run: &str, seq: usize) -> String {
    format!(
        "{}{run}-{seq:06}.parquet",
        crate::output::layout::shard_prefix(shard)
    )
}

/// Writes one batch: series and limbs first, the cases part last (the batch's commit).
fn flush(
    out: &OutDir,
    study: &Study,
    hash: &str,
    shard: Shard,
    run: &str,
    seq: usize,
    batch: &mut Vec<CaseResult>,
) -> Result<(), RunError> {
    if batch.is_empty() {
        return Ok(());
    }
    batch.sort_by_key(|r| r.index);
    let rows: Vec<(&Case, &CaseResult)> =
        batch.iter().map(|r| (&study.cases[r.index], r)).collect();
    let name = part_name(shard, run, seq);
    let staging = out.staging();
    let write = |table: &str, b: arrow_array::RecordBatch| {
        let dir = out.table(table);
        parquet::write_part(&b, &staging, &dir, &name).map_err(|source| RunError::Write {
            path: dir.join(&name),
            source,
        })
    };
    if study.output.series {
        write(
            "series",
            tables::series_batch(&rows, tables::metadata("series", hash, &study.name)),
        )?;
    }
    write(
        "limbs",
        tables::limbs_batch(&rows, tables::metadata("limbs", hash, &study.name)),
    )?;
    write(
        "sections",
        tables::sections_batch(&rows, tables::metadata("sections", hash, &study.name)),
    )?;
    write(
        "lyapunov",
        tables::lyapunov_batch(&rows, tables::metadata("lyapunov", hash, &study.name)),
    )?;
    write(
        "cases",
        tables::cases_batch(&rows, tables::metadata("cases", hash, &study.name)),
    )?;
    batch.clear();
    Ok(())
}

/// Runs the study (or its shard) into `options.out`.
pub fn run(study: &Study, options: &RunOptions) -> Result<Summary, RunError> {
    let out = OutDir::prepare(
        &options.out,
        study,
        options.shard,
        options.resume,
        options.overwrite,
    )?;
    let hash = out.manifest.study_hash.clone();
    let mine: Vec<&Case> = study
        .cases
        .iter()
        .filter(|c| options.shard.contains(c.index))
        .collect();
    let mut summary = Summary::default();
    let todo: Vec<&Case> = mine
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
    let threads = options.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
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
    let shared = simulate::Shared::default();
    let mut progress = Progress::new(todo.len() as u64, options.quiet);
    let (tx, rx) = mpsc::sync_channel::<CaseResult>(2 * threads);
    let mut batch = Vec::new();
    let mut seq = 0;
    let mut last_flush = Instant::now();
    let written = std::thread::scope(|scope| -> Result<(), RunError> {
        scope.spawn(|| {
            pool.install(|| {
                todo.par_iter().for_each_init(
                    || None::<Workspace>,
                    |workspace, case| {
                        let result = run_one(case, study, workspace, &shared);
                        let _ = tx.send(result);
                    },
                );
            });
            drop(tx);
        });
        for result in rx {
            match result.status {
                Status::Ok => summary.ok += 1,
                Status::Buckled => summary.buckled += 1,
                Status::Diverged => summary.diverged += 1,
                Status::Failed => summary.failed += 1,
            }
            progress.case(matches!(result.status, Status::Diverged | Status::Failed));
            batch.push(result);
            if batch.len() >= options.batch_cases || last_flush.elapsed() >= options.batch_interval
            {
                flush(&out, study, &hash, options.shard, &run_id, seq, &mut batch)?;
                seq += 1;
                last_flush = Instant::now();
            }
        }
        flush(&out, study, &hash, options.shard, &run_id, seq, &mut batch)
    });
    progress.finish();
    written?;
    summary.wall_time_s = progress.elapsed().as_secs_f64();
    Ok(summary)
}
