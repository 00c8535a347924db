//! Pictures of a finished run: phase-diagram sheets (plotters, written as indexed PNGs),
//! their captions from the cases table, and per-case sheets (`kedsweep figures --case`).
//! The paper's figures are drawn with the same sheets by `reproduction`. The maps of a
//! sweep (`kedsweep map`): bifurcation diagrams over λ₁, and λ₁ / regime maps.

pub mod bifurcation;
pub mod canvas;
mod indexed_png;
pub mod palette;
pub mod phase;
pub mod regimes;
pub mod sheets;

use std::path::{Path, PathBuf};

use crate::output::run::RunReadError;

/// Bad input (exit 2) or a failure to draw or write (exit 2 as well: nothing is lost).
#[derive(Debug, thiserror::Error)]
pub enum FiguresError {
    #[error(transparent)]
    Run(#[from] RunReadError),
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Draw(#[from] DrawError),
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// What was written.
#[derive(Debug, Default)]
pub struct FiguresSummary {
    pub files: Vec<PathBuf>,
    pub warnings: Vec<String>,
}

/// A picture that could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot write {path}: {why}")]
pub struct DrawError {
    pub path: PathBuf,
    pub why: String,
}

/// Creates a directory for figures (bad input when it cannot be: exit 2, nothing lost).
pub fn create_dir(dir: &Path) -> Result<(), FiguresError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FiguresError::Input(format!("cannot create {}: {e}", dir.display())))
}
