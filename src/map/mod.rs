//! `kedsweep map`: a run looked at as a sweep. One varied numeric parameter gives a
//! bifurcation diagram above λ₁ (`bifurcation`), two give a λ₁ heat map beside a regime
//! map (`regimes`); every other varied parameter becomes facets, one figure per value
//! combination. Any study (mechanism or Duffing). Reads only the columns and points it
//! draws (`axes`, `cases`); `--data` writes each figure's values beside it (`data`).

pub mod axes;
mod bifurcation;
pub mod cases;
mod data;
mod regimes;

use std::path::{Path, PathBuf};

use axes::Axes;
use cases::MapCase;
use data::{Cell, DataFile, Kind};

use crate::output::layout::OutDir;
use crate::output::read::ReadError;
use crate::output::schema::{CASE_ID, cases as columns, table};
use crate::plot::DrawError;

/// What to map.
#[derive(Debug, Clone, Default)]
pub struct MapOptions {
    pub run: PathBuf,
    pub x: Option<String>,
    pub y: Option<String>,
    pub facets: Vec<String>,
    /// One section by its name (`"stroboscopic x"`); default: each section a figure.
    pub section: Option<String>,
    /// Section points before this time are left out (default: each case's λ₁ transient).
    pub after: Option<f64>,
    /// Where the figures go (default `RUN/maps`).
    pub figures: Option<PathBuf>,
    pub data: bool,
}

/// Why a map cannot be drawn (every one is bad input, exit 2, or a failure to write).
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    Draw(#[from] DrawError),
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// What a map wrote.
#[derive(Debug, Default)]
pub struct MapSummary {
    pub files: Vec<PathBuf>,
    pub axes: Option<Axes>,
}

/// What the figure builders share.
struct Context {
    run: PathBuf,
    figures: PathBuf,
    study: String,
    axes: Axes,
    section: Option<String>,
    after: Option<f64>,
    data: bool,
}

impl Context {
    /// `duffing-bifurcation: bifurcation diagram in …, 151 cases (trajectory = eq21)`.
    fn title(&self, what: &str, cases: usize, facet: &[String]) -> String {
        let mut title = format!("{}: {what}, {cases} cases", self.study);
        if !facet.is_empty() {
            let parts: Vec<String> = self
                .axes
                .facets
                .iter()
                .zip(facet)
                .map(|(f, v)| format!("{} = {v}", f.param.path))
                .collect();
            title.push_str(&format!(" ({})", parts.join(", ")));
        }
        title
    }

    /// `-trajectory=eq21` per facet, for file names.
    fn facet_suffix(&self, facet: &[String]) -> String {
        self.axes
            .facets
            .iter()
            .zip(facet)
            .map(|(f, v)| format!("-{}={}", slug(f.param.path), slug(v)))
            .collect()
    }

    fn write_error(&self, path: &Path, source: std::io::Error) -> MapError {
        MapError::Write {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A name fit for a file: lowercase letters, digits, `.`, `=`, `_`; anything else `-`.
pub fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            let c = c.to_ascii_lowercase();
            if c.is_ascii_alphanumeric() || "._=".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect();
    s.trim_matches('-').to_string()
}

/// The per-case values a figure plots (`--data`): one row per case.
fn write_case_data(ctx: &Context, path: &Path, group: &[&MapCase]) -> Result<(), MapError> {
    let y = ctx.axes.y.as_ref().map(|y| y.column.clone());
    let mut columns = vec![
        (CASE_ID, Kind::Text),
        (columns::LABEL, Kind::Text),
        (ctx.axes.x.column.as_str(), Kind::Number),
    ];
    if let Some(y) = &y {
        columns.push((y.as_str(), Kind::Number));
    }
    columns.extend([
        (columns::STATUS, Kind::Text),
        (columns::VALID, Kind::Bool),
        (columns::LLE_PER_S, Kind::Number),
        (columns::LLE_CONVERGED, Kind::Bool),
        (columns::LYAPUNOV_SPECTRUM_PER_S, Kind::Numbers),
        ("regime", Kind::Text),
    ]);
    let fail = |e| ctx.write_error(path, e);
    let mut file = DataFile::create(path, &columns).map_err(fail)?;
    for c in group {
        let mut row = vec![
            Cell::Text(&c.case_id),
            Cell::Text(&c.label),
            Cell::Number(c.x),
        ];
        if y.is_some() {
            row.push(Cell::Number(c.y));
        }
        row.extend([
            Cell::Text(&c.status),
            Cell::Bool(c.valid),
            Cell::Number(c.lle_per_s),
            Cell::Bool(c.lle_converged),
            Cell::Numbers(&c.spectrum),
            Cell::Text(&c.regime),
        ]);
        file.push(&row).map_err(fail)?;
    }
    file.finish().map_err(fail)?;
    Ok(())
}

/// Draws the maps of a finished run.
pub fn map(options: &MapOptions) -> Result<MapSummary, MapError> {
    let run = &options.run;
    let out = OutDir::open(run).map_err(|e| {
        MapError::Input(format!(
            "{} is not a finished kedsweep run ({e}); pass the --out directory of `kedsweep run`",
            run.display()
        ))
    })?;
    if let Some(after) = options.after
        && !(after.is_finite() && after >= 0.0)
    {
        return Err(MapError::Input(format!(
            "--after {after}: expected a time ≥ 0 in seconds"
        )));
    }
    let cases_dir = out.table(table::CASES);
    let registry = crate::study::Study::registry_of(&OutDir::study_path(run)).map_err(|e| {
        MapError::Input(format!(
            "{}: its study.toml does not read: {e}",
            run.display()
        ))
    })?;
    let varied = axes::varied(&cases_dir, &registry)?;
    let axes = axes::choose(
        &varied,
        options.x.as_deref(),
        options.y.as_deref(),
        &options.facets,
    )
    .map_err(MapError::Input)?;
    let all = cases::read(&cases_dir, &axes)?;
    if !all.iter().any(MapCase::ok) {
        return Err(MapError::Input(format!(
            "{}: no case ran through (status ok); nothing to map — `kedsweep status {}` lists them",
            run.display(),
            run.display()
        )));
    }
    let figures = options.figures.clone().unwrap_or_else(|| run.join("maps"));
    std::fs::create_dir_all(&figures).map_err(|source| MapError::Write {
        path: figures.clone(),
        source,
    })?;
    let ctx = Context {
        run: run.clone(),
        figures,
        study: out.manifest.study_name.clone(),
        axes: axes.clone(),
        section: options.section.clone(),
        after: options.after,
        data: options.data,
    };
    let groups = cases::facets(&all);
    let mut files = Vec::new();
    match axes.y {
        None => bifurcation::draw(&ctx, &all, &groups, &mut files)?,
        Some(_) => {
            if options.section.is_some() {
                return Err(MapError::Input(
                    "--section applies to a one-parameter map (a bifurcation diagram); a two-parameter map is drawn from the cases table".into(),
                ));
            }
            regimes::draw(&ctx, &all, &groups, &mut files)?
        }
    }
    Ok(MapSummary {
        files,
        axes: Some(axes),
    })
}
