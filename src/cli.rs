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
}

/// Bad input: the exit code of a study that cannot be used.
pub const EXIT_BAD_INPUT: i32 = 2;

/// Runs one command; prints errors to stderr and returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    match cli.command {
        Command::Plan {
            study,
            json,
            max_cases,
        } => {
            let options = LoadOptions {
                max_cases: max_cases.unwrap_or(LoadOptions::default().max_cases),
            };
            match Study::load(&study, &options) {
                Ok(study) => {
                    if json {
                        println!("{}", crate::plan::to_json(&study));
                    } else {
                        print!("{}", crate::plan::to_text(&study));
                    }
                    0
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    EXIT_BAD_INPUT
                }
            }
        }
    }
}
