//! Study files: a TOML mirror ([`schema`]) validated into a [`Study`] whose cases are
//! fully resolved, checked and identified. Pipeline: read → deserialise (unknown keys
//! refused) → base parameters (MODEL.md defaults + the study's sections) → materials and
//! trajectories → expansion (grid blocks, explicit cases, samples) → per-case resolution
//! and checks → duplicates removed by case id (two different parameter sets with one id
//! are refused: `coincide`) → labels.

pub mod axis;
mod base;
pub mod case;
mod checks;
mod coincide;
pub mod error;
pub mod expand;
pub mod identity;
mod linked;
mod misplaced;
mod named;
pub mod one_case;
pub mod params;
pub mod plausible;
pub mod registry;
pub mod schema;
pub mod settings;
pub mod source;
pub mod value;

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use case::ResolvedCase;
pub use error::StudyError;
pub use params::{CaseParams, ModelKind};

use crate::mechanism::presets::Material;
use crate::mechanism::trajectory::Trajectory;
use named::{materials, trajectories};
use schema::{RawModel, RawStudy};
use settings::{Indicators, Output};
use source::{KeyPath, SourceMap};

/// Options of loading that come from the command line, not the file.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// The largest number of cases accepted (`--max-cases`).
    pub max_cases: u64,
    /// The most time steps one case may take (`--max-steps`), counted from its duration
    /// and dt before anything is evaluated, so validation cannot hang.
    pub max_steps: u64,
    /// The most time steps all cases together may take (`--max-steps` too, × 10,000).
    pub max_total_steps: u64,
}

impl LoadOptions {
    /// No limits: a study already accepted once (an output directory's resolved study).
    pub fn unlimited() -> Self {
        LoadOptions {
            max_cases: u64::MAX,
            max_steps: u64::MAX,
            max_total_steps: u64::MAX,
        }
    }
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            max_cases: expand::DEFAULT_MAX_CASES,
            max_steps: DEFAULT_MAX_STEPS,
            max_total_steps: DEFAULT_MAX_STEPS * 10_000,
        }
    }
}

/// The default limit of steps per case: 10⁸, 10⁴ s at the mechanism's dt of 0.1 ms (about
/// half an hour of one core).
pub const DEFAULT_MAX_STEPS: u64 = 100_000_000;

/// A validated study: every case resolved, checked and identified.
#[derive(Debug, Clone)]
pub struct Study {
    pub name: String,
    pub description: String,
    pub path: PathBuf,
    pub model: ModelKind,
    /// The study file's text as read.
    pub source_text: String,
    pub materials: BTreeMap<String, Material>,
    pub trajectories: BTreeMap<String, Arc<Trajectory>>,
    /// Every parameter of this study: the built-in table, then what its trajectories
    /// declare. `varied` and the expansion's assignments index it.
    pub registry: registry::Registry,
    /// The parameters every case starts from.
    pub base: CaseParams,
    pub indicators: Indicators,
    pub output: Output,
    /// The cases, in expansion order, without duplicates.
    pub cases: Vec<ResolvedCase>,
    /// Registry indices of the parameters whose value differs between cases.
    pub varied: Vec<usize>,
    /// The plausibility warnings it silences (`accept = [...]`).
    pub accept: Vec<String>,
}

impl Study {
    /// Reads and validates a study file.
    pub fn load(path: &Path, options: &LoadOptions) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            StudyError::general(format!("cannot read study file {}: {e}", path.display()))
                .valid("a readable TOML study file, e.g. studies/paper.toml")
        })?;
        Study::from_text(path, text, options)
    }

    /// The first case of a study whose text is `extra` under a name (`t.toml`): the one
    /// way tests, benches and examples build a case from a few keys.
    pub fn first_case(extra: &str) -> Result<ResolvedCase, StudyError> {
        let text = format!("name = \"t\"\n{extra}");
        let study = Study::from_text(Path::new("t.toml"), text, &LoadOptions::default())?;
        Ok(study.cases[0].clone())
    }

    /// Validates a study from its text; `path` names it in messages.
    pub fn from_text(
        path: &Path,
        text: String,
        options: &LoadOptions,
    ) -> Result<Study, StudyError> {
        let source = SourceMap::new(path, text);
        let raw: RawStudy =
            toml::from_str(&source.text).map_err(|e| misplaced::from_toml(&source, &e))?;
        let model = match raw.model {
            RawModel::Mechanism => ModelKind::Mechanism,
            RawModel::Duffing => ModelKind::Duffing,
        };
        check_sections(&source, &raw, model)?;
        for (i, key) in raw.accept.iter().enumerate() {
            if !plausible::keys().any(|k| k == key) {
                return Err(StudyError::at(
                    &source,
                    &KeyPath::parse(&format!("accept[{i}]")),
                    format!("`{key}` is not a plausibility warning's key"),
                )
                .valid(plausible::keys().collect::<Vec<_>>().join(", ")));
            }
        }
        let materials = materials(&source, &raw)?;
        let trajectories = trajectories(&source, &raw)?;
        let registry = registry::Registry::of_trajectories(&trajectories);
        let base = base::base_params(&source, &registry, &raw, model)?;
        let indicators = settings::read_indicators(&source, model, raw.indicators.as_ref())?;
        let output = settings::read_output(&source, raw.output.as_ref())?;

        let sample = raw
            .sample
            .as_ref()
            .map(|s| expand::read_sample(&source, &registry, s))
            .transpose()?;
        let total = expand::count(
            &raw.grid,
            raw.case.len(),
            sample.as_ref().map(|s| s.n as u64),
        );
        expand::check_count(&source, total, options.max_cases)?;
        let mut assignment_lists = expand::grid(&source, &registry, &raw.grid)?;
        assignment_lists.extend(expand::cases(&source, &registry, &raw.case)?);
        if let Some(sample) = &sample {
            assignment_lists.extend(expand::sample(sample));
        }
        if assignment_lists.is_empty() {
            assignment_lists.push(Vec::new()); // no grid: the base case alone
        }

        let mut ctx = case::Context {
            source: &source,
            registry: &registry,
            max_steps: options.max_steps,
            base: &base,
            materials: &materials,
            trajectories: &trajectories,
            motions: Default::default(),
            strokes: Default::default(),
        };
        // Case id → position; a later case with a known id is dropped when it is the
        // same parameter set, refused otherwise (`coincide`).
        let mut seen: HashMap<String, usize> = HashMap::new();
        let mut cases: Vec<ResolvedCase> = Vec::new();
        let mut written: Vec<&[expand::Assignment]> = Vec::new();
        let mut total_steps: u128 = 0;
        for assignments in &assignment_lists {
            let case = case::resolve(&mut ctx, assignments)?;
            total_steps += case.params.simulation.steps() as u128;
            if total_steps > options.max_total_steps as u128 {
                let at = assignments
                    .last()
                    .map_or_else(KeyPath::default, |a| a.origin.clone());
                return Err(StudyError::at(&source, &at, format!(
                    "the cases up to this one take {total_steps} time steps together, more than the limit of {}",
                    options.max_total_steps
                )).valid(format!(
                    "fewer or shorter cases, or --max-steps {} (the total limit is 10,000 times it)",
                    (total_steps / 10_000 + 1).max(options.max_steps as u128)
                )));
            }
            match seen.get(&case.case_id) {
                Some(&i) => coincide::check(
                    &source,
                    &registry,
                    (&cases[i], written[i]),
                    (&case, assignments),
                )?,
                None => {
                    seen.insert(case.case_id.clone(), cases.len());
                    cases.push(case);
                    written.push(assignments);
                }
            }
        }
        let assigned: HashSet<usize> = assignment_lists.iter().flatten().map(|a| a.param).collect();
        let varied = varied(&registry, &cases, &assigned);
        for (index, case) in cases.iter_mut().enumerate() {
            case.index = index;
            case.label = identity::label(&registry, &case.params, &varied);
        }
        Ok(Study {
            name: raw.name,
            description: raw.description,
            path: path.to_path_buf(),
            model,
            source_text: source.text,
            materials,
            trajectories,
            registry,
            base,
            indicators,
            output,
            cases,
            varied,
            accept: raw.accept,
        })
    }
}

impl Study {
    /// The parameters of the study file at `path` (a run's `OUT/study.toml`), read
    /// without expanding its cases: the built-in table and its trajectories' declared
    /// parameters.
    pub fn registry_of(path: &Path) -> Result<registry::Registry, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            StudyError::general(format!("cannot read study file {}: {e}", path.display()))
        })?;
        let source = SourceMap::new(path, text);
        let raw: RawStudy =
            toml::from_str(&source.text).map_err(|e| misplaced::from_toml(&source, &e))?;
        Ok(registry::Registry::of_trajectories(&trajectories(
            &source, &raw,
        )?))
    }

    /// The values that look like unit slips, less those the study accepts.
    pub fn plausibility_warnings(&self) -> Vec<plausible::Warning> {
        plausible::warnings(self, &self.accept)
    }

    /// The case with this index (a one-case study's case keeps its index in the study it
    /// came from, so the position is not always the index).
    pub fn case_at(&self, index: usize) -> &ResolvedCase {
        match self.cases.binary_search_by_key(&index, |c| c.index) {
            Ok(position) => &self.cases[position],
            Err(_) => panic!("no case with index {index} in study {}", self.name),
        }
    }

    /// The declared parameters the cases table writes: those of every trajectory some
    /// case runs (the same for every shard of the study).
    pub fn declared_columns(&self) -> Vec<&'static registry::Param> {
        let used: HashSet<&str> = self
            .cases
            .iter()
            .map(|c| c.params.mechanism.trajectory.as_str())
            .collect();
        self.registry
            .declared()
            .iter()
            .copied()
            .filter(|p| p.declared_by().is_some_and(|t| used.contains(t)))
            .collect()
    }
}

/// Sections that belong to the other model are refused rather than ignored.
fn check_sections(source: &SourceMap, raw: &RawStudy, model: ModelKind) -> Result<(), StudyError> {
    let foreign: &[(&str, bool)] = match model {
        ModelKind::Mechanism => &[("duffing", raw.duffing.is_some())],
        ModelKind::Duffing => &[
            ("mechanism", raw.mechanism.is_some()),
            ("damping", raw.damping.is_some()),
            ("materials", !raw.materials.is_empty()),
            ("trajectories", !raw.trajectories.is_empty()),
        ],
    };
    for (section, present) in foreign {
        if *present {
            return Err(StudyError::at(source, &KeyPath::default().key(section), format!(
                "[{section}] does not apply to model \"{}\"", model.name()
            )).valid(match model {
                ModelKind::Mechanism => "set model = \"duffing\" to use [duffing]",
                ModelKind::Duffing => "the Duffing model takes [duffing], [simulation], [indicators], [output] and grids over duffing.* and simulation.*",
            }));
        }
    }
    if model == ModelKind::Duffing && raw.simulation.as_ref().is_some_and(|s| s.gravity.is_some()) {
        return Err(StudyError::at(
            source,
            &KeyPath::parse("simulation.gravity"),
            "gravity does not apply to model \"duffing\"",
        )
        .valid("remove simulation.gravity"));
    }
    Ok(())
}

/// The parameters the study assigns whose value is not the same in every case (values
/// derived from them, like a scaled platform inertia, are not listed).
fn varied(
    registry: &registry::Registry,
    cases: &[ResolvedCase],
    assigned: &HashSet<usize>,
) -> Vec<usize> {
    let Some(first) = cases.first() else {
        return Vec::new();
    };
    registry
        .iter()
        .filter(|(i, p)| {
            assigned.contains(i) && {
                let v0 = p.get(&first.params);
                cases.iter().any(|c| p.get(&c.params) != v0)
            }
        })
        .map(|(i, _)| i)
        .collect()
}
