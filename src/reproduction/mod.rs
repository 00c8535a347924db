//! The reproduction of the paper (`kedsweep figures OUT` on a run of `studies/paper.toml`):
//! its claims (`paper`), the rules that judge them from our indicators (`verdict`), its
//! Figs. 3–11 drawn as phase-diagram sheets (fig03.png … fig11.png) and REPRODUCTION.md
//! (`report`, `findings`), also over the quasi-static and long-window runs.

mod evidence;
mod findings;
pub mod paper;
pub mod report;
mod source;
pub mod verdict;

use std::path::{Path, PathBuf};

use crate::output::run::{Run, RunReadError};
use crate::output::schema::{self, cases};
use crate::plot::phase::{COLOURS, Row, draw_sheet};
use crate::plot::sheets::{case_text, note};
pub use crate::plot::{FiguresError, FiguresSummary};
use paper::FIGURES;
use verdict::Pair;

/// What `kedsweep figures OUT` (without `--case`) was asked for.
#[derive(Debug, Clone, Default)]
pub struct ReproductionOptions {
    pub out: PathBuf,
    /// A run of `studies/paper-static.toml` to compare with.
    pub static_run: Option<PathBuf>,
    /// A run of `studies/paper-long.toml` (longer windows) to compare with.
    pub long_run: Option<PathBuf>,
    /// Where the report goes (default OUT/REPRODUCTION.md).
    pub report: Option<PathBuf>,
    /// The command line to quote in the report.
    pub command: String,
}

fn start_name(run: &Run) -> &'static str {
    match run
        .cases
        .texts(&schema::parameter("simulation.initial"))
        .and_then(|v| v.first())
        .map(String::as_str)
    {
        Some("static") => report::STATIC,
        _ => report::REST,
    }
}

/// The pairs of cases of each paper figure in a run (None where a case is missing).
fn pairs(run: &Run) -> Result<Vec<Option<Pair<'_>>>, FiguresError> {
    let mut out = Vec::new();
    for f in &FIGURES {
        let rows = f.variants.map(|v| {
            run.find_paper_case(f.trajectory, v.material, v.diameter_m, v.platform_mass_kg)
                .filter(|&r| run.text(cases::STATUS, r) == "ok")
        });
        out.push(match rows {
            [Some(a), Some(b)] => Some(Pair {
                run,
                rows: [a, b],
                phases: [run.phases(a)?, run.phases(b)?],
            }),
            _ => None,
        });
    }
    Ok(out)
}

fn draw_paper_figures(
    run: &Run,
    pairs: &[Option<Pair>],
    dir: &Path,
    summary: &mut FiguresSummary,
) -> Result<(), FiguresError> {
    for (f, pair) in FIGURES.iter().zip(pairs) {
        let Some(pair) = pair else {
            summary.warnings.push(format!(
                "Fig. {}: {} has not both cases ({} and {} on {}) finished ok; not drawn",
                f.number,
                run.root.display(),
                f.variants[0].legend,
                f.variants[1].legend,
                f.trajectory
            ));
            continue;
        };
        let rows: Vec<Row> = (0..2)
            .map(|v| {
                let r = pair.rows[v];
                Row {
                    title: format!(
                        "{}: {}{}",
                        f.variants[v].legend,
                        run.labels()[r],
                        case_text(run, r)
                    ),
                    colour: COLOURS[v],
                    phases: &pair.phases[v],
                    notes: std::array::from_fn(|k| note(run, r, k)),
                }
            })
            .collect();
        let path = dir.join(f.file_name());
        let title = format!(
            "Fig. {} — {}: phase diagrams, {} ({}); dots: velocity-zero section",
            f.number,
            f.trajectory,
            f.compares,
            start_name(run)
        );
        draw_sheet(&path, &title, &rows)?;
        summary.files.push(path);
    }
    Ok(())
}

/// A path relative to `base` when it is below it (for links in the report).
fn relative(path: &Path, base: &Path) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (path, base) = (abs(path), abs(base));
    match path.strip_prefix(&base) {
        Ok(rel) => rel.display().to_string(),
        Err(_) => path.display().to_string(),
    }
}

fn write_atomically(path: &Path, text: &str) -> Result<(), FiguresError> {
    let fail = |source: std::io::Error| FiguresError::Write {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(fail)?;
    }
    let staging = path.with_extension("md.partial");
    std::fs::write(&staging, text).map_err(fail)?;
    std::fs::rename(&staging, path).map_err(fail)
}

/// The paper's figures from the run `options.out` into `dir`, and the report.
pub fn reproduce(
    options: &ReproductionOptions,
    dir: &Path,
) -> Result<FiguresSummary, FiguresError> {
    let run = Run::open(&options.out)?;
    let mut summary = FiguresSummary::default();
    let mkdir = crate::plot::create_dir;
    let main_pairs = pairs(&run)?;
    if main_pairs.iter().all(Option::is_none) {
        return Err(FiguresError::Input(format!(
            "{} (study \"{}\") has none of the paper's figure cases finished ok; run studies/paper.toml, or pass --case INDEX|CASE_ID for a per-case sheet",
            options.out.display(),
            run.manifest.study_name
        )));
    }
    draw_paper_figures(&run, &main_pairs, dir, &mut summary)?;

    let report_path = options
        .report
        .clone()
        .unwrap_or_else(|| options.out.join("REPRODUCTION.md"));
    let report_dir = report_path
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let others: Vec<(&'static str, Run)> = [
        (report::STATIC, &options.static_run),
        (report::LONG, &options.long_run),
    ]
    .into_iter()
    .filter_map(|(name, path)| path.as_ref().map(|p| (name, p)))
    .map(|(name, p)| Ok((name, Run::open(p)?)))
    .collect::<Result<_, RunReadError>>()?;
    let mut sources = vec![report::Source {
        name: start_name(&run),
        run: &run,
        pairs: main_pairs,
        figures: Some(relative(dir, &report_dir)),
    }];
    for (name, other) in &others {
        let p = pairs(other)?;
        let sub = dir.join(if *name == report::STATIC {
            "static"
        } else {
            "long"
        });
        mkdir(&sub)?;
        draw_paper_figures(other, &p, &sub, &mut summary)?;
        sources.push(report::Source {
            name,
            run: other,
            pairs: p,
            figures: Some(relative(&sub, &report_dir)),
        });
    }
    write_atomically(&report_path, &report::render(&options.command, &sources))?;
    summary.files.push(report_path);
    Ok(summary)
}
