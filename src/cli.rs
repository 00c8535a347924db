//! The command line: clap's definitions and one call per subcommand into `commands`,
//! whose exit code the process returns (0 success, 1 some cases failed, 2 bad input or
//! I/O error; the error is printed with its chain of causes).

use clap::{Parser, Subcommand};

use crate::commands::{self, ExitCode};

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
    Plan(commands::plan::Args),
    /// Run every case (of one shard) in parallel and write Parquet results.
    Run(commands::run::Args),
    /// Time-series indicators of columns of a Parquet or CSV file.
    Analyze(commands::analyze::Args),
    /// How far a run is: cases ok, failed and missing per shard, and what to resubmit.
    Status(commands::status::Args),
    /// The paper's Figs. 3–11 (PNG) and REPRODUCTION.md from a run of studies/paper.toml,
    /// or per-case phase-diagram sheets (--case) from any run.
    Figures(commands::figures::Args),
    /// Re-run a study and compare it with a stored golden run: exit 0 within tolerance,
    /// 1 if anything drifted, 2 on bad input.
    Check(commands::check::Args),
    /// Natural frequencies and energy splits of one case at one time.
    Modes(commands::modes::Args),
    /// A run as a sweep: bifurcation diagrams over λ₁ (one parameter), λ₁ and regime
    /// maps (two), one figure per facet.
    Map(commands::map::Args),
}

/// Runs one command and returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    let outcome = match cli.command {
        Command::Plan(args) => commands::plan::run(args),
        Command::Run(args) => commands::run::run(args),
        Command::Analyze(args) => commands::analyze::run(args),
        Command::Status(args) => commands::status::run(args),
        Command::Figures(args) => commands::figures::run(args),
        Command::Check(args) => commands::check::run(args),
        Command::Modes(args) => commands::modes::run(args),
        Command::Map(args) => commands::map::run(args),
    };
    match outcome {
        Ok(code) => code.code(),
        Err(error) => {
            commands::report(&error);
            ExitCode::BadInput.code()
        }
    }
}
