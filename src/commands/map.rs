//! `kedsweep map OUT`: the bifurcation diagrams and λ / regime maps of a finished run of
//! any study (see `map`); prints the files written.

use std::path::PathBuf;

use super::{ExitCode, Outcome};
use crate::map::{MapOptions, map};

/// `kedsweep map OUT`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The output directory of a finished run.
    out: PathBuf,
    /// The parameter along x (a path as in the study file, e.g. diameter or
    /// duffing.forcing_amplitude; default: the one varied numeric parameter).
    #[arg(long, value_name = "PARAM")]
    x: Option<String>,
    /// A second parameter: a λ₁ heat map and a regime map over x × y.
    #[arg(long, value_name = "PARAM")]
    y: Option<String>,
    /// A varied parameter to draw one figure per value of (repeatable; default: every
    /// varied parameter not on an axis).
    #[arg(long = "facet", value_name = "PARAM")]
    facets: Vec<String>,
    /// One section by its name, e.g. "velocity-zero z" (default: one figure per section).
    #[arg(long, value_name = "NAME")]
    section: Option<String>,
    /// Leave out section points before this time, s (default: each case's λ₁ transient).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    after: Option<f64>,
    /// Where the PNGs go (default OUT/maps).
    #[arg(long, value_name = "DIR")]
    figures: Option<PathBuf>,
    /// Also write each figure's plotted values as Parquet beside it.
    #[arg(long)]
    data: bool,
}

pub fn run(args: Args) -> Outcome {
    let summary = map(&MapOptions {
        run: args.out,
        x: args.x,
        y: args.y,
        facets: args.facets,
        section: args.section,
        after: args.after,
        figures: args.figures,
        data: args.data,
    })?;
    for f in &summary.files {
        println!("{}", f.display());
    }
    Ok(ExitCode::Success)
}
