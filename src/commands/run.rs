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
}

pub fn run(args: Args) -> Outcome {
    let study = args.file.load()?;
    run_study(&study, args.flags)
}

fn run_study(study: &Study, flags: RunFlags) -> Outcome {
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
        resume: flags.resume,
        overwrite: flags.overwrite,
        quiet: flags.quiet,
        batch_cases: flags.batch_cases.max(1),
        batch_interval: std::time::Duration::from_secs(10),
    };
    sweep::stop::install();
    let summary = sweep::run(study, &options)?;
    eprintln!("{}", summary_line(&summary, &out));
    for (index, label, status, message) in &summary.not_ok {
        eprintln!("  case {index} ({label}) {status}: {message}");
    }
    let not_ok = summary.diverged + summary.failed;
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
        "kedsweep: {} ok, {}{} diverged, {} failed{} in {:.1} s → {}",
        summary.ok,
        if summary.buckled > 0 {
            format!("{} buckled at their static start, ", summary.buckled)
        } else {
            String::new()
        },
        summary.diverged,
        summary.failed,
        if summary.skipped > 0 {
            format!(" ({} already done)", summary.skipped)
        } else {
            String::new()
        },
        summary.wall_time_s,
        out.display()
    )
}
