//! The subcommands, one file or folder each: its clap arguments and a `run` that returns
//! an [`ExitCode`] or an error. `cli.rs` parses and makes one call; [`report`] prints an
//! error with its whole chain of causes. Exit codes: 0 success, 1 some cases failed (or
//! drifted, for `check`), 2 bad input or an I/O error — nothing on disk lost.

pub mod analyze;
pub mod check;
pub mod figures;
pub mod map;
pub mod modes;
pub mod plan;
pub mod run;
pub mod status;

use std::path::{Path, PathBuf};

use crate::study::{LoadOptions, Study};

/// The process exit code of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitCode {
    /// Everything asked for was done.
    Success = 0,
    /// Some cases did not end ok (their rows say why), or `check` found drift.
    SomeFailed = 1,
    /// Bad input or an I/O error: the error says what, where and what would be valid.
    BadInput = 2,
    /// `run` stopped cleanly by SIGINT (128 + 2, as a shell reports it).
    Interrupted = 130,
    /// `run` stopped cleanly by SIGTERM (128 + 15).
    Terminated = 143,
}

impl ExitCode {
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// What a command gives back: an exit code, or an error (bad input or I/O, exit 2).
pub type Outcome = anyhow::Result<ExitCode>;

/// Prints `error: …` and each cause that the message before it does not already quote
/// (the errors of this crate often include their source's words).
pub fn report(error: &anyhow::Error) {
    let mut shown = error.to_string();
    eprintln!("error: {shown}");
    for cause in error.chain().skip(1) {
        let text = cause.to_string();
        if !shown.contains(&text) {
            eprintln!("  caused by: {text}");
        }
        shown = text;
    }
}

/// `--threads N`: N ≥ 1 (none: all cores).
pub fn threads_of(threads: Option<usize>) -> anyhow::Result<Option<usize>> {
    match threads {
        Some(0) => {
            anyhow::bail!("--threads 0: give at least 1 thread (or leave it out for all cores)")
        }
        t => Ok(t),
    }
}

/// The study file and its case limit, as `plan`, `run` and `modes` take them.
#[derive(Debug, clap::Args)]
pub struct StudyFile {
    /// The study file (TOML).
    study: PathBuf,
    /// Allow up to this many cases (default 1,000,000).
    #[arg(long, value_name = "N")]
    max_cases: Option<u64>,
    /// Allow up to this many time steps per case (default 100,000,000), and 10,000 times
    /// as many for all cases together.
    #[arg(long, value_name = "N")]
    max_steps: Option<u64>,
}

impl StudyFile {
    pub fn load(&self) -> anyhow::Result<Study> {
        Study::load(&self.study, &self.options()).map_err(anyhow::Error::new)
    }

    /// The limits `--max-cases` and `--max-steps` set.
    pub fn options(&self) -> LoadOptions {
        let defaults = LoadOptions::default();
        let max_steps = self.max_steps.unwrap_or(defaults.max_steps);
        LoadOptions {
            max_cases: self.max_cases.unwrap_or(defaults.max_cases),
            max_steps,
            max_total_steps: max_steps.saturating_mul(10_000),
        }
    }
}

/// Loads a study file with the case limit of `--max-cases` (default 1,000,000).
pub fn load(path: &Path, max_cases: Option<u64>) -> anyhow::Result<Study> {
    let options = LoadOptions {
        max_cases: max_cases.unwrap_or(LoadOptions::default().max_cases),
        ..LoadOptions::default()
    };
    Study::load(path, &options).map_err(anyhow::Error::new)
}
