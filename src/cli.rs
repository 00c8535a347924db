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
    /// Run every case (of one shard) in parallel and write Parquet results.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        #[command(flatten)]
        flags: RunFlags,
        /// Allow up to this many cases (default 1,000,000).
        #[arg(long, value_name = "N")]
        max_cases: Option<u64>,
    },
    /// Time-series indicators of columns of a Parquet or CSV file.
    Analyze {
        /// A .parquet or .csv file with a time column.
        file: PathBuf,
        /// Columns to analyse (default: every numeric column but time and velocities).
        #[arg(long = "column", value_name = "NAME")]
        columns: Vec<String>,
        /// The time column (default: t_s, t, time or time_s).
        #[arg(long, value_name = "NAME")]
        time_column: Option<String>,
        /// The case to analyse when the file holds several (a case_id column).
        #[arg(long, value_name = "CASE_ID")]
        case: Option<String>,
        /// One JSON object per column, one per line (JSON Lines).
        #[arg(long)]
        json: bool,
    },
    /// How far a run is: cases ok, failed and missing per shard, and what to resubmit.
    Status {
        /// The output directory of a run.
        out: PathBuf,
        /// Report by this many shards (default: the shard count of the run).
        #[arg(long, value_name = "N")]
        shards: Option<usize>,
        /// Print one JSON object on stdout instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// The paper's Figs. 3–11 (PNG) and REPRODUCTION.md from a run of studies/paper.toml,
    /// or per-case phase-diagram sheets (--case) from any run.
    Figures {
        /// The output directory of a finished run.
        out: PathBuf,
        /// Where the PNGs go (default OUT/figures).
        #[arg(long, value_name = "DIR")]
        figures: Option<PathBuf>,
        /// Draw a phase-diagram sheet of this case (index or case id) instead; repeatable.
        #[arg(long = "case", value_name = "INDEX|CASE_ID")]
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
    },
    /// Re-run a study and compare it with a stored golden run: exit 0 within tolerance,
    /// 1 if anything drifted, 2 on bad input.
    Check {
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

/// Prints `error: …` and gives the bad-input exit code.
fn bad_input(e: impl std::fmt::Display) -> i32 {
    eprintln!("error: {e}");
    EXIT_BAD_INPUT
}

/// `--threads N`: N ≥ 1 (none: all cores).
fn threads_of(threads: Option<usize>) -> Result<Option<usize>, i32> {
    match threads {
        Some(0) => Err(bad_input(
            "--threads 0: give at least 1 thread (or leave it out for all cores)",
        )),
        t => Ok(t),
    }
}

fn load(path: &std::path::Path, max_cases: Option<u64>) -> Result<Study, i32> {
    let options = LoadOptions {
        max_cases: max_cases.unwrap_or(LoadOptions::default().max_cases),
    };
    Study::load(path, &options).map_err(bad_input)
}

/// Runs one command; prints errors to stderr and returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    let result = match cli.command {
        Command::Plan {
            study,
            json,
            max_cases,
        } => load(&study, max_cases).map(|study| {
            let warnings = crate::plan::short_windows(&study);
            if json {
                println!("{}", crate::plan::to_json(&study, &warnings));
            } else {
                print!("{}", crate::plan::to_text(&study));
            }
            const SHOWN: usize = 5;
            for w in warnings.iter().take(SHOWN) {
                eprintln!("warning: {}", w.message());
            }
            if warnings.len() > SHOWN {
                eprintln!(
                    "warning: … and {} more cases whose λ₁ window is too short to converge",
                    warnings.len() - SHOWN
                );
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
                .map_err(bad_input)?;
            if json {
                println!("{}", crate::modes::to_json(&report));
            } else {
                print!("{}", crate::modes::to_text(&report));
            }
            Ok(())
        }),
        Command::Run {
            study,
            flags,
            max_cases,
        } => load(&study, max_cases).and_then(|study| run_sweep(&study, flags)),
        Command::Analyze {
            file,
            columns,
            time_column,
            case,
            json,
        } => {
            match crate::analyze::analyze(&file, &columns, time_column.as_deref(), case.as_deref())
            {
                Ok(analysis) => {
                    let tangent = analysis
                        .case_id
                        .as_deref()
                        .and_then(|id| crate::analyze::tangent_summary(&file, id));
                    if json {
                        for r in &analysis.reports {
                            println!("{}", crate::analyze::to_json(r));
                        }
                    } else {
                        print!("{}", crate::analyze::to_text(&analysis.reports));
                        if let Some(line) = tangent {
                            println!("{line}");
                        }
                    }
                    Ok(())
                }
                Err(e) => Err(bad_input(e)),
            }
        }
        Command::Figures {
            out,
            figures,
            cases,
            static_run,
            long_run,
            report,
        } => {
            let options = crate::figures::FiguresOptions {
                out,
                figures,
                cases,
                static_run,
                long_run,
                report,
                command: quoted_command(),
            };
            match crate::figures::figures(&options) {
                Ok(summary) => {
                    for w in &summary.warnings {
                        eprintln!("warning: {w}");
                    }
                    for f in &summary.files {
                        println!("{}", f.display());
                    }
                    Ok(())
                }
                Err(e) => Err(bad_input(e)),
            }
        }
        Command::Check {
            study,
            golden,
            update,
            out,
            threads,
            quiet,
        } => load(&study, None).and_then(|study| {
            let threads = threads_of(threads)?;
            let options = crate::check::CheckOptions {
                golden,
                update,
                out,
                threads,
                quiet,
            };
            match crate::check::check(&study, &options) {
                Ok(report) => {
                    print!("{}", report.text);
                    match report.exit_code() {
                        0 => Ok(()),
                        code => Err(code),
                    }
                }
                Err(e) => Err(bad_input(e)),
            }
        }),
        Command::Status { out, shards, json } => match crate::status::read(&out, shards) {
            Ok(status) => {
                if json {
                    println!("{}", crate::status::to_json(&status));
                } else {
                    print!("{}", crate::status::to_text(&status));
                }
                Ok(())
            }
            Err(e) => Err(bad_input(e)),
        },
    };
    result.err().unwrap_or(0)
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

fn run_sweep(study: &Study, flags: RunFlags) -> Result<(), i32> {
    let RunFlags {
        out,
        threads,
        shard,
        resume,
        overwrite,
        quiet,
        batch_cases,
    } = flags;
    let shard = shard
        .as_deref()
        .map(crate::output::shard::Shard::parse)
        .transpose()
        .map_err(bad_input)?
        .unwrap_or(crate::output::shard::Shard::ALL);
    let threads = threads_of(threads)?;
    let out = out.unwrap_or_else(|| PathBuf::from("results").join(&study.name));
    let options = crate::sweep::RunOptions {
        out: out.clone(),
        threads,
        shard,
        resume,
        overwrite,
        quiet,
        batch_cases: batch_cases.max(1),
        batch_interval: std::time::Duration::from_secs(10),
    };
    let summary = crate::sweep::run(study, &options).map_err(bad_input)?;
    eprintln!(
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
    );
    if summary.any_failed() {
        Err(EXIT_SOME_FAILED)
    } else {
        Ok(())
    }
}

/// Some cases did not end ok (their rows say why).
pub const EXIT_SOME_FAILED: i32 = 1;

/// This process's command line as the report quotes it (`kedsweep` and its arguments).
fn quoted_command() -> String {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    args.insert(0, "kedsweep".into());
    args.join(" ")
}
