//! The command line: clap definitions and the dispatch that turns a command into an exit
//! code (0 success, 1 some cases failed, 2 bad input or I/O error).

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::study::{LoadOptions, Study};

#[derive(Debug, Parser)]
#[command(
    name = "kedsweep",
    version,
    about = "Parameter studies of flexible parallel robots"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the cases a study expands to (index, case id, label, varied parameters).
    Plan {
        /// The study file (TOML).
        study: PathBuf,
        /// Print one JSON object on stdout instead of a table.
        #[arg(long)]
        json: bool,
        /// Allow up to this many cases (default 1,000,000).
        #[arg(long, value_name = "N")]
        max_cases: Option<u64>,
    },
    /// Natural frequencies and energy splits of one case at one time.
    Modes {
        /// The study file (TOML).
        study: PathBuf,
        /// The case: its index in the study or its case id (default: the first case).
        #[arg(long, value_name = "INDEX|CASE_ID")]
        case: Option<String>,
        /// The time of the pose, s.
        #[arg(long, value_name = "T", default_value_t = 0.0)]
        time: f64,
        /// How many of the lowest modes to print.
        #[arg(long, value_name = "N", default_value_t = 12)]
        count: usize,
        /// Use the tangent stiffness at the static deflection under the load at T
        /// (geometric stiffness of the preload) instead of K_L.
        #[arg(long)]
        preloaded: bool,
        /// Print one JSON object on stdout instead of a table.
        #[arg(long)]
        json: bool,
        /// Allow up to this many cases (default 1,000,000).
        #[arg(long, value_name = "N")]
        max_cases: Option<u64>,
    },
}

/// Bad input: the exit code of a study that cannot be used.
pub const EXIT_BAD_INPUT: i32 = 2;

fn load(path: &std::path::Path, max_cases: Option<u64>) -> Result<Study, i32> {
    let options = LoadOptions {
        max_cases: max_cases.unwrap_or(LoadOptions::default().max_cases),
    };
    Study::load(path, &options).map_err(|e| {
        eprintln!("error: {e}");
        EXIT_BAD_INPUT
    })
}

/// Runs one command; prints errors to stderr and returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    let result = match cli.command {
        Command::Plan {
            study,
            json,
            max_cases,
        } => load(&study, max_cases).map(|study| {
            if json {
                println!("{}", crate::plan::to_json(&study));
            } else {
                print!("{}", crate::plan::to_text(&study));
            }
        }),
        Command::Modes {
            study,
            case,
            time,
            count,
            preloaded,
            json,
            max_cases,
        } => load(&study, max_cases).and_then(|study| {
            if !(time.is_finite() && time >= 0.0) {
                eprintln!("error: --time {time}: the time must be ≥ 0 s");
                return Err(EXIT_BAD_INPUT);
            }
            let report = crate::modes::select(&study, case.as_deref())
                .and_then(|case| crate::modes::compute(case, time, count, preloaded))
                .map_err(|e| {
                    eprintln!("error: {e}");
                    EXIT_BAD_INPUT
                })?;
            if json {
                println!("{}", crate::modes::to_json(&report));
            } else {
                print!("{}", crate::modes::to_text(&report));
            }
            Ok(())
        }),
    };
    result.err().unwrap_or(0)
}
