//! `kedsweep run STUDY`: every case (of one shard) in parallel into Parquet, with a
//! summary line on stderr; exit 1 when some cases did not end ok, 130/143 when SIGINT or
//! SIGTERM stopped it cleanly (finished cases written, `--resume` completes it).

use std::path::PathBuf;

use super::{ExitCode, Outcome};
use crate::output::shard::Shard;
use crate::study::Study;
use crate::sweep::{self, RunOptions, Summary};

/// `kedsweep run STUDY`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    file: super::StudyFile,
    /// Run this case alone (its index, case id or label) into its own directory (default
    /// results/<study name>-case-<index>), in the same layout.
    #[arg(long, value_name = "INDEX|CASE_ID|LABEL", conflicts_with = "shard")]
    case: Option<String>,
    /// With --case: set a parameter of the case (`simulation.duration=5`) or an output or
    /// indicator setting (`output.every=1`); repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE", requires = "case")]
    sets: Vec<String>,
    #[command(flatten)]
    flags: RunFlags,
}

/// The flags of `kedsweep run`.
#[derive(Debug, clap::Args)]
pub struct RunFlags {
    /// Output directory (default: results/<study name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Run only the cases with index mod N = I.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Create OUT or continue it: skip the cases already written.
    #[arg(long, conflicts_with = "overwrite")]
    resume: bool,
    /// Replace an existing OUT.
    #[arg(long)]
    overwrite: bool,
    /// No progress bar: a plain line every few seconds.
    #[arg(long)]
    quiet: bool,
    /// Flush results after this many cases (or 10 s), each flush a complete part file
    /// per table: a crash loses at most one batch.
    #[arg(long, value_name = "N", default_value_t = 16)]
    batch_cases: usize,
    /// A wall-clock limit per case, s (over the study's `simulation.max_wall_time`): a
    /// case over it ends as a `timeout` row with the simulated time it reached.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    case_timeout: Option<f64>,
    /// Run again the cases of OUT that ended with these statuses (comma-separated:
    /// failed, diverged, timeout, buckled), replacing their rows; implies --resume.
    #[arg(long, value_name = "STATUSES", value_delimiter = ',', value_parser = retry_status, conflicts_with = "overwrite")]
    retry: Vec<String>,
    /// Cases per core in lockstep: cases of one mesh and the same Newmark settings run N
    /// at a time, each value a SIMD lane, their tangent λ₁ along (1, 2, 4 or 8; 1 runs
    /// every case alone; the twin and wall-clock limits run alone). Every case's numbers
    /// are the same for any N.
    #[arg(long, value_name = "N", default_value_t = crate::sweep::work::DEFAULT_LANES, value_parser = lane_width)]
    lanes: usize,
}

fn lane_width(text: &str) -> Result<usize, String> {
    let widths = crate::sweep::work::LANE_WIDTHS;
    match text.trim().parse::<usize>() {
        Ok(n) if widths.contains(&n) => Ok(n),
        _ => Err(format!(
            "`{text}` is not a lockstep width; valid: {}",
            widths.map(|w| w.to_string()).join(", ")
        )),
    }
}

/// The statuses `--retry` takes.
pub const RETRY_STATUSES: [&str; 4] = ["failed", "diverged", "timeout", "buckled"];

fn retry_status(text: &str) -> Result<String, String> {
    let word = text.trim();
    if RETRY_STATUSES.contains(&word) {
        Ok(word.to_string())
    } else if word == "ok" {
        Err("`ok` cases are not retried (their rows are final); run into another --out, or --overwrite".into())
    } else {
        Err(format!(
            "`{word}` is not a status to retry; valid: {}",
            RETRY_STATUSES.join(", ")
        ))
    }
}

fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s.is_finite() => Ok(s),
        _ => Err(format!(
            "`{text}` is not a number of seconds > 0 (e.g. 3600 for an hour)"
        )),
    }
}

pub fn run(mut args: Args) -> Outcome {
    let study = args.file.load()?;
    let Some(key) = &args.case else {
        return run_study(&study, args.flags);
    };
    let position = crate::study::one_case::find(&study, key)?;
    let resolved = crate::output::resolved::to_toml(&study);
    let alone = crate::study::one_case::one_case(
        &study,
        &resolved,
        position,
        &args.sets,
        &args.file.options(),
    )?;
    let index = study.cases[position].index;
    let out = args.flags.out.get_or_insert_with(|| {
        PathBuf::from("results").join(format!("{}-case-{index}", study.name))
    });
    // A one-case run resumed into another run's directory would extend that run to one
    // case (its other cases retired): refused.
    if let Ok(existing) = crate::output::layout::OutDir::open(out) {
        let hash = crate::output::layout::study_hash(&alone);
        if existing.manifest.study_hash != hash && existing.manifest.case_count != 1 {
            anyhow::bail!(
                "--case writes a run of one case, and {} holds a run of {} cases; choose another --out (default results/<study>-case-<index>)",
                out.display(),
                existing.manifest.case_count
            );
        }
    }
    run_study(&alone, args.flags)
}

fn run_study(study: &Study, flags: RunFlags) -> Outcome {
    for w in study.plausibility_warnings() {
        eprintln!("warning: {}", w.text());
    }
    let shard = match flags.shard.as_deref() {
        Some(text) => Shard::parse(text)?,
        None => Shard::ALL,
    };
    let threads = super::threads_of(flags.threads)?;
    let out = flags
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(&study.name));
    let options = RunOptions {
        out: out.clone(),
        threads,
        shard,
        resume: flags.resume || !flags.retry.is_empty(),
        overwrite: flags.overwrite,
        quiet: flags.quiet,
        batch_cases: flags.batch_cases.max(1),
        batch_interval: std::time::Duration::from_secs(10),
        case_timeout: flags.case_timeout,
        retry: flags.retry,
        lanes: flags.lanes,
    };
    sweep::stop::install();
    let summary = sweep::run(study, &options)?;
    eprintln!("{}", summary_line(&summary, &out));
    for (index, label, status, message) in &summary.not_ok {
        eprintln!("  case {index} ({label}) {status}: {message}");
    }
    let not_ok = summary.not_ok_count();
    if not_ok > summary.not_ok.len() {
        eprintln!(
            "  … and {} more; every case's status and message are in {}/cases (columns status, message)",
            not_ok - summary.not_ok.len(),
            out.display()
        );
    }
    if let Some(signal) = summary.stopped {
        eprintln!(
            "kedsweep: stopped by {}: every finished case is written; {} not run (cut or not started). \
             `kedsweep run {} --out {} --resume` completes the run",
            signal.name(),
            summary.not_run,
            study.path.display(),
            out.display()
        );
        return Ok(match signal {
            sweep::stop::Signal::Interrupt => ExitCode::Interrupted,
            sweep::stop::Signal::Terminate => ExitCode::Terminated,
        });
    }
    Ok(if summary.any_failed() {
        ExitCode::SomeFailed
    } else {
        ExitCode::Success
    })
}

/// `kedsweep: 16 ok, 2 buckled at their static start, 0 diverged, 0 failed in 8.1 s → OUT`.
fn summary_line(summary: &Summary, out: &std::path::Path) -> String {
    format!(
        "kedsweep: {} ok, {}{} diverged, {} failed{}{} in {:.1} s{} → {}",
        summary.ok,
        if summary.buckled > 0 {
            format!("{} buckled at their static start, ", summary.buckled)
        } else {
            String::new()
        },
        summary.diverged,
        summary.failed,
        if summary.timeout > 0 {
            format!(", {} over the time limit", summary.timeout)
        } else {
            String::new()
        },
        match (summary.skipped, summary.retried) {
            (0, 0) => String::new(),
            (done, 0) => format!(" ({done} already done)"),
            (done, retried) => format!(" ({done} already done, {retried} retried)"),
        },
        summary.wall_time_s,
        match summary.in_lockstep {
            0 => String::new(),
            n => format!(" ({n} cases in lockstep batches)"),
        },
        out.display()
    )
}
