//! `kedsweep check STUDY --golden DIR [--update]`: re-run a study and compare it with a
//! stored golden run — exit 0 if everything is within tolerance, 1 if anything drifted,
//! 2 on bad input; `--update` rewrites the golden files and says what changed.

pub mod compare;
pub mod golden;

use std::path::PathBuf;
use std::time::Duration;

use compare::{Comparison, NUMBERS, compare, to_text};
use golden::{GoldenError, GoldenSet};

use super::ExitCode;
use crate::output::run::{Run, RunReadError};
use crate::study::Study;
use crate::sweep::{RunError, RunOptions, Shard};

#[derive(Debug, Clone)]
pub struct CheckOptions {
    pub golden: PathBuf,
    pub update: bool,
    /// Keep the fresh run here (default: a temporary directory, removed afterwards).
    pub out: Option<PathBuf>,
    pub threads: Option<usize>,
    pub quiet: bool,
    /// List every quantity that moved (default: only those that drifted).
    pub all: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error(transparent)]
    Golden(#[from] GoldenError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Read(#[from] RunReadError),
}

/// What a check found: the comparison, its text, and notes (study changes, updates).
pub struct CheckReport {
    pub comparison: Option<Comparison>,
    pub text: String,
    pub updated: bool,
}

impl CheckReport {
    /// Success within tolerance (or updated), `SomeFailed` when something drifted.
    pub fn exit_code(&self) -> ExitCode {
        match &self.comparison {
            Some(c) if !self.updated && c.drifted() > 0 => ExitCode::SomeFailed,
            _ => ExitCode::Success,
        }
    }
}

/// A temporary run directory, removed on drop.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the check.
pub fn check(study: &Study, options: &CheckOptions) -> Result<CheckReport, CheckError> {
    // Read the golden set first: a missing or malformed one is bad input, before any run.
    let golden = match GoldenSet::read(&options.golden) {
        Ok(g) => Some(g),
        Err(GoldenError::Missing(_)) if options.update => None,
        Err(e) => return Err(e.into()),
    };
    let (out, _scratch) = match &options.out {
        Some(out) => (out.clone(), None),
        None => {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos());
            let dir =
                std::env::temp_dir().join(format!("kedsweep-check-{}-{nanos}", std::process::id()));
            (dir.clone(), Some(Scratch(dir)))
        }
    };
    let run_options = RunOptions {
        out: out.clone(),
        threads: options.threads,
        shard: Shard::ALL,
        resume: false,
        overwrite: false,
        quiet: options.quiet,
        batch_cases: 64,
        batch_interval: Duration::from_secs(10),
        case_timeout: None,
        retry: Vec::new(),
        lanes: 4,
    };
    crate::sweep::run(study, &run_options)?;
    let run = Run::open(&out)?;
    let names: Vec<&str> = NUMBERS.iter().map(|(n, _)| *n).collect();
    let now = GoldenSet::of_run(&run, &names)?;

    let mut text = String::new();
    if let Some(g) = &golden
        && g.meta.study_hash != now.meta.study_hash
    {
        text.push_str(&format!(
            "note: the study differs from the golden run's (hash {} vs {}); cases are matched by label\n",
            now.meta.study_hash, g.meta.study_hash
        ));
    }
    let comparison = golden.as_ref().map(|g| compare(g, &now));
    if let Some(c) = &comparison {
        text.push_str(&to_text(c, options.all));
    }
    if options.update {
        now.write(&options.golden)?;
        let what = match &comparison {
            None => format!("created with {} cases", now.cases.len()),
            Some(c) if c.changes.is_empty() && c.drifted() == 0 => {
                "rewritten; nothing changed".to_string()
            }
            Some(c) => format!(
                "rewritten: {} values moved ({} beyond tolerance), {} cases removed, {} added",
                c.changes.len(),
                c.changes.iter().filter(|ch| ch.drifted).count(),
                c.missing.len(),
                c.new.len()
            ),
        };
        text.push_str(&format!(
            "golden data {}: {what}\n",
            options.golden.display()
        ));
    }
    Ok(CheckReport {
        comparison,
        text,
        updated: options.update,
    })
}

/// `kedsweep check STUDY --golden DIR`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The study file (TOML).
    study: PathBuf,
    /// The golden data directory (golden.json, cases.csv, series.csv).
    #[arg(long, value_name = "DIR")]
    golden: PathBuf,
    /// Rewrite the golden files from this run (and say what changed).
    #[arg(long)]
    update: bool,
    /// Keep the fresh run in this directory (default: a temporary one, removed).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// List every quantity that moved, within tolerance too (default: what drifted).
    #[arg(long)]
    all: bool,
}

pub fn run(args: Args) -> super::Outcome {
    let study = super::load(&args.study, None)?;
    let options = CheckOptions {
        golden: args.golden,
        update: args.update,
        out: args.out,
        threads: super::threads_of(args.threads)?,
        quiet: args.quiet,
        all: args.all,
    };
    let report = check(&study, &options)?;
    print!("{}", report.text);
    Ok(report.exit_code())
}
