//! `kedsweep figures OUT`: the paper's Figs. 3–11 (fig03.png … fig11.png) from a run of
//! `studies/paper.toml`, per-case phase-diagram sheets (`--case`) from any run, and
//! `REPRODUCTION.md`, the paper's claims against our indicators.

mod findings;
mod indexed_png;
pub mod paper;
pub mod phase;
pub mod report;
pub mod run;
mod source;
pub mod verdict;

use std::path::{Path, PathBuf};

use paper::FIGURES;
use phase::{COLOURS, Row, draw_sheet};
use run::{AXES, Run, RunReadError};
use verdict::Pair;

/// What `kedsweep figures` was asked for.
#[derive(Debug, Clone, Default)]
pub struct FiguresOptions {
    pub out: PathBuf,
    /// Where the PNGs go (default OUT/figures).
    pub figures: Option<PathBuf>,
    /// Per-case sheets only, for these cases (index or case id).
    pub cases: Vec<String>,
    /// A run of `studies/paper-static.toml` to compare with.
    pub static_run: Option<PathBuf>,
    /// A run of `studies/paper-long.toml` (longer windows) to compare with.
    pub long_run: Option<PathBuf>,
    /// Where the report goes (default OUT/REPRODUCTION.md).
    pub report: Option<PathBuf>,
    /// The command line to quote in the report.
    pub command: String,
}

/// Bad input (exit 2) or a failure to draw or write (exit 2 as well: nothing is lost).
#[derive(Debug, thiserror::Error)]
pub enum FiguresError {
    #[error(transparent)]
    Run(#[from] RunReadError),
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Draw(String),
}

/// What was written.
#[derive(Debug, Default)]
pub struct FiguresSummary {
    pub files: Vec<PathBuf>,
    pub warnings: Vec<String>,
}

fn note(run: &Run, row: usize, axis: usize) -> String {
    let a = AXES[axis].2;
    let label = run.text(&format!("label_{a}"), row);
    let label = if label.is_empty() { "no label" } else { label };
    let k = run.number(&format!("k01_{a}"), row);
    let f = run.number(&format!("dominant_freq_{a}_hz"), row);
    let mut s = label.to_string();
    if k.is_finite() {
        s.push_str(&format!(", K = {k:.2}"));
    }
    if f.is_finite() {
        s.push_str(&format!(", f = {f:.2} Hz"));
    }
    s
}

/// λ₁ with its interval and status, then the validity when the case left it.
fn case_text(run: &Run, row: usize) -> String {
    let mut text = lle_text(run, row);
    if run.cases.bools("valid").and_then(|v| v[row]) == Some(false) {
        let why = run.text("invalid_reason", row);
        text.push_str(&format!(
            "; OUTSIDE THE VALIDITY{}",
            if why.is_empty() {
                String::new()
            } else {
                format!(": {why}")
            }
        ));
    }
    text
}

fn lle_text(run: &Run, row: usize) -> String {
    let l = run.number("lle_per_s", row);
    if !l.is_finite() {
        return String::new();
    }
    let converged = run.cases.bools("lle_converged").and_then(|v| v[row]) == Some(true);
    let ci = run.number("lle_ci95_per_s", row);
    let error = if ci.is_finite() {
        format!(" ± {ci:.2}")
    } else {
        String::new()
    };
    let status = run.text("lle_status", row);
    let why = match (converged, status.is_empty()) {
        (true, _) => String::new(),
        (false, true) => " (not converged)".into(),
        (false, false) => format!(" ({status})"),
    };
    format!(", λ₁ = {l:.2}{error} 1/s{why}")
}

fn start_name(run: &Run) -> &'static str {
    match run
        .cases
        .texts("initial")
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
                .filter(|&r| run.text("status", r) == "ok")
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
        draw_sheet(&path, &title, &rows).map_err(FiguresError::Draw)?;
        summary.files.push(path);
    }
    Ok(())
}

fn draw_case_sheets(
    run: &Run,
    keys: &[String],
    dir: &Path,
    summary: &mut FiguresSummary,
) -> Result<(), FiguresError> {
    for key in keys {
        let row = run.find_case(key).ok_or_else(|| {
            FiguresError::Input(format!(
                "--case {key}: {} has no case with that index or case id (it has {} cases, indices {}…{})",
                run.root.display(),
                run.cases.rows,
                run.cases.numbers("index").map_or(0.0, |v| v.iter().fold(f64::INFINITY, |a, &b| a.min(b))),
                run.cases.numbers("index").map_or(0.0, |v| v.iter().fold(0.0f64, |a, &b| a.max(b))),
            ))
        })?;
        let phases = run.phases(row)?;
        let label = &run.labels()[row];
        let rows = [Row {
            title: format!("{label} ({}){}", run.case_ids()[row], case_text(run, row)),
            colour: COLOURS[0],
            phases: &phases,
            notes: std::array::from_fn(|k| note(run, row, k)),
        }];
        let index = run.number("index", row);
        let path = dir.join(format!("case-{index}-{label}.png"));
        let title = format!(
            "{} case {index}: phase diagrams; dots: velocity-zero section",
            run.manifest.study_name
        );
        draw_sheet(&path, &title, &rows).map_err(FiguresError::Draw)?;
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
    let fail =
        |e: std::io::Error| FiguresError::Draw(format!("cannot write {}: {e}", path.display()));
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(fail)?;
    }
    let staging = path.with_extension("md.partial");
    std::fs::write(&staging, text).map_err(fail)?;
    std::fs::rename(&staging, path).map_err(fail)
}

/// Runs `kedsweep figures`.
pub fn figures(options: &FiguresOptions) -> Result<FiguresSummary, FiguresError> {
    let run = Run::open(&options.out)?;
    let dir = options
        .figures
        .clone()
        .unwrap_or_else(|| options.out.join("figures"));
    let mut summary = FiguresSummary::default();
    let mkdir = |d: &Path| {
        std::fs::create_dir_all(d)
            .map_err(|e| FiguresError::Input(format!("cannot create {}: {e}", d.display())))
    };
    mkdir(&dir)?;
    if !options.cases.is_empty() {
        draw_case_sheets(&run, &options.cases, &dir, &mut summary)?;
        return Ok(summary);
    }
    let main_pairs = pairs(&run)?;
    if main_pairs.iter().all(Option::is_none) {
        return Err(FiguresError::Input(format!(
            "{} (study \"{}\") has none of the paper's figure cases finished ok; run studies/paper.toml, or pass --case INDEX|CASE_ID for a per-case sheet",
            options.out.display(),
            run.manifest.study_name
        )));
    }
    draw_paper_figures(&run, &main_pairs, &dir, &mut summary)?;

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
        figures: Some(relative(&dir, &report_dir)),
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
