//! `kedsweep figures OUT`: the paper's figures and REPRODUCTION.md from a run of
//! `studies/paper.toml` (see `reproduction`), or per-case phase-diagram sheets (`--case`)
//! from any run; prints the files written, warnings on stderr.

use std::path::PathBuf;

use super::{ExitCode, Outcome};
use crate::output::run::Run;
use crate::plot::{self, sheets};
use crate::reproduction::{self, ReproductionOptions};

/// `kedsweep figures OUT`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The output directory of a finished run.
    out: PathBuf,
    /// Where the PNGs go (default OUT/figures).
    #[arg(long, value_name = "DIR")]
    figures: Option<PathBuf>,
    /// Draw a phase-diagram sheet of this case (index, case id or label) instead;
    /// repeatable.
    #[arg(long = "case", value_name = "INDEX|CASE_ID|LABEL")]
    cases: Vec<String>,
    /// A run of studies/paper-static.toml (quasi-static start) for the report.
    #[arg(long = "static", value_name = "OUT")]
    static_run: Option<PathBuf>,
    /// A run of studies/paper-long.toml (longer windows) for the report.
    #[arg(long = "long", value_name = "OUT")]
    long_run: Option<PathBuf>,
    /// Where the report goes (default OUT/REPRODUCTION.md).
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
}

pub fn run(args: Args) -> Outcome {
    let dir = args.figures.unwrap_or_else(|| args.out.join("figures"));
    let summary = if args.cases.is_empty() {
        let options = ReproductionOptions {
            out: args.out,
            static_run: args.static_run,
            long_run: args.long_run,
            report: args.report,
            command: quoted_command(),
        };
        plot::create_dir(&dir)?;
        reproduction::reproduce(&options, &dir)?
    } else {
        let run = Run::open_cases(&args.out, &args.cases)?;
        plot::create_dir(&dir)?;
        sheets::case_sheets(&run, &args.cases, &dir)?
    };
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    for f in &summary.files {
        println!("{}", f.display());
    }
    Ok(ExitCode::Success)
}

/// This process's command line as the report quotes it (`kedsweep` and its arguments).
fn quoted_command() -> String {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    args.insert(0, "kedsweep".into());
    args.join(" ")
}
