//! One case of a study as a study of its own (`run STUDY --case KEY --set PATH=VALUE`):
//! the case found by index, case id or label; its parameters written as the one
//! `[[case]]` of the resolved study, with the overrides over them (a case parameter in
//! the case, `output.*`/`indicators.*` in their sections), and validated like any study
//! file. The case keeps its index and label (an override adds `-name=value`), so its rows
//! are the full run's rows when nothing is overridden.

use std::path::PathBuf;

use toml::{Table, Value as Toml};

use super::{LoadOptions, Study, StudyError};

/// What `--case KEY` names, in every command that takes it: a case by its index, its case
/// id or its label.
#[derive(Debug, Clone, Copy)]
pub struct CaseKey<'a> {
    text: &'a str,
    index: Option<u64>,
}

impl<'a> CaseKey<'a> {
    pub fn new(text: &'a str) -> Self {
        CaseKey {
            text,
            index: text.parse().ok(),
        }
    }

    /// Whether it names the case with this id, label and index (an index read back from
    /// a table is a float: NaN names nothing).
    pub fn names(&self, case_id: &str, label: &str, index: f64) -> bool {
        case_id == self.text || label == self.text || self.index.is_some_and(|i| i as f64 == index)
    }
}

/// The position in `study.cases` of the case `key` names: an index, a case id or a
/// label.
pub fn find(study: &Study, key: &str) -> Result<usize, StudyError> {
    let named = CaseKey::new(key);
    study
        .cases
        .iter()
        .position(|c| named.names(&c.case_id, &c.label, c.index as f64))
        .ok_or_else(|| {
            let last = study.cases.len().saturating_sub(1);
            StudyError::general(format!(
                "--case {key}: study \"{}\" has no case with that index, case id or label",
                study.name
            ))
            .valid(format!(
                "an index 0–{last}, a case id or a label; `kedsweep plan {}` lists them",
                study.path.display()
            ))
        })
}

/// `PATH=VALUE` as a key path and a TOML value (a bare word is text: `--set
/// mechanism.material=aluminium`).
fn parse_set(text: &str) -> Result<(String, Toml), StudyError> {
    let Some((path, value)) = text.split_once('=') else {
        return Err(StudyError::general(format!("--set {text}: no `=`"))
            .valid("PATH=VALUE, e.g. --set simulation.duration=5 or --set output.every=1"));
    };
    let (path, value) = (path.trim(), value.trim());
    let parsed = format!("v = {value}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Toml::String(value.to_string()));
    Ok((path.to_string(), parsed))
}

/// Sets `path` (dotted) in `table`, creating sub-tables.
fn set_nested(table: &mut Table, path: &str, value: Toml) {
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys.pop().expect("a key");
    let mut t = table;
    for k in keys {
        t = t
            .entry(k.to_string())
            .or_insert_with(|| Toml::Table(Table::new()))
            .as_table_mut()
            .expect("a table of the resolved study");
    }
    t.insert(last.to_string(), value);
}

/// The case at `position` of `study` alone, with `sets` over it.
pub fn one_case(
    study: &Study,
    resolved_text: &str,
    position: usize,
    sets: &[String],
    options: &LoadOptions,
) -> Result<Study, StudyError> {
    let original = &study.cases[position];
    let mut root: Table = resolved_text
        .parse()
        .map_err(|e| StudyError::general(format!("the resolved study does not parse: {e}")))?;
    for key in ["grid", "case", "sample"] {
        root.remove(key);
    }
    let mut case = Table::new();
    for &i in &study.varied {
        let param = study.registry.param(i);
        let value = param.get(&original.params);
        if matches!(value, super::value::Value::Real(x) if x.is_nan()) {
            continue; // an override not set in this case
        }
        case.insert(param.path.to_string(), value.to_toml(param.toml_path));
    }
    let mut suffix = String::new();
    for text in sets {
        let (path, value) = parse_set(text)?;
        if path.starts_with("output.") || path.starts_with("indicators.") {
            set_nested(&mut root, &path, value);
            continue;
        }
        if study.registry.find(&path).is_none() {
            let dotted = format!(".{path}");
            let names: Vec<&str> = study.registry.all_names().collect();
            let error = StudyError::general(format!("--set {text}: unknown parameter `{path}`"))
                .valid("a case parameter's path as in a study file (simulation.duration, diameter, damping.ratio), or output.* / indicators.*");
            return Err(match names.iter().find(|n| n.ends_with(&dotted)) {
                Some(home) => error.suggesting(*home),
                None => error.suggest(&path, names.iter().copied()),
            });
        }
        let name = path.rsplit('.').next().unwrap_or(&path).to_string();
        let shown = match &value {
            Toml::String(s) => s.clone(),
            other => other.to_string(),
        };
        suffix.push_str(&format!("-{name}={shown}"));
        case.insert(path, value);
    }
    root.insert("case".into(), Toml::Array(vec![Toml::Table(case)]));
    let text = format!(
        "# Case {} ({}) of {}, with --set {:?}.\n{}",
        original.index,
        original.label,
        study.path.display(),
        sets,
        toml::to_string_pretty(&root).unwrap_or_default()
    );
    let path = PathBuf::from(format!(
        "{} (case {} with --set)",
        study.path.display(),
        original.index
    ));
    let mut alone = Study::from_text(&path, text, options)?;
    let case = &mut alone.cases[0];
    case.index = original.index;
    case.label = format!("{}{suffix}", original.label);
    alone.path = study.path.clone();
    Ok(alone)
}
