//! Extending a run: `run STUDY --out OUT --resume` with a study that differs from OUT's
//! only by the cases it has. What decides whether the two may share OUT:
//!
//! - the case id covers the physics and every numerical setting that changes a motion
//!   (MODEL.md, `study::identity`): a case with the same id in both is the same case and
//!   keeps its rows;
//! - what the case id leaves out but the rows depend on must match: the study's name, its
//!   indicator settings (`[indicators]`: they shape the indicator columns), its output
//!   settings (`[output]`: the series' sampling) and, per case both have, the settings
//!   outside the id that change a row (`simulation.solver`, `mechanism.validity_limit`;
//!   `simulation.max_wall_time` only decides whether a case finishes). A mismatch is an
//!   error naming the setting and both values, before anything changes.
//!
//! Then, under the directory's exclusive lock, every table is brought to the new study:
//! the kept cases renumbered and relabelled as the new study numbers and labels them, the
//! cases table given the new study's columns (a new trajectory parameter: nulls for the
//! old rows), and the rows of cases the new study no longer has moved to
//! `OUT/retired/TABLE/` (never deleted). `OUT/study.toml` becomes the new study; every
//! study that contributed is kept as `OUT/studies/HASH.toml` and listed in the manifest.
//! Each step is idempotent, so a crash in the middle is completed by the next `--resume`.

use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::Arc;

use super::layout::{LayoutError, OutDir, study_hash};
use super::provenance::{Contribution, Provenance};
use super::schema::table;
use super::{lock, replace, resolved, tables};
use crate::study::registry::{Identity, Registry};
use crate::study::{LoadOptions, Study};

/// `OUT/studies/HASH.toml`: every study that contributed, resolved.
pub fn studies_dir(root: &Path) -> std::path::PathBuf {
    root.join("studies")
}

/// `OUT/retired/`: the rows of cases a later study no longer has.
pub fn retired_dir(root: &Path) -> std::path::PathBuf {
    root.join("retired")
}

/// The first key path where two TOML values differ, with both values.
fn first_difference(
    path: &str,
    a: &toml::Value,
    b: &toml::Value,
) -> Option<(String, String, String)> {
    match (a, b) {
        (toml::Value::Table(x), toml::Value::Table(y)) => {
            let keys: Vec<&String> = x
                .keys()
                .chain(y.keys().filter(|k| !x.contains_key(*k)))
                .collect();
            keys.into_iter().find_map(|k| {
                let sub = format!("{path}.{k}");
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => first_difference(&sub, p, q),
                    (p, q) => Some((sub, shown(p), shown(q))),
                }
            })
        }
        _ if a == b => None,
        _ => Some((path.to_string(), a.to_string(), b.to_string())),
    }
}

fn shown(v: Option<&toml::Value>) -> String {
    v.map_or("(not set)".into(), |v| v.to_string())
}

/// Whether `new` may extend the run of `old`: the error names the first setting that
/// differs.
pub fn compatible(root: &Path, old: &Study, new: &Study) -> Result<(), LayoutError> {
    let refuse = |setting: String, found: String, expected: String| LayoutError::Incompatible {
        path: root.to_path_buf(),
        setting,
        found,
        expected,
    };
    if old.name != new.name {
        return Err(refuse(
            "name".into(),
            format!("{:?}", old.name),
            format!("{:?}", new.name),
        ));
    }
    let sections = |s: &Study| -> toml::Table {
        resolved::to_toml(s)
            .parse::<toml::Table>()
            .unwrap_or_default()
    };
    let (a, b) = (sections(old), sections(new));
    for section in ["indicators", "output"] {
        let (p, q) = (a.get(section), b.get(section));
        let empty = toml::Value::Table(Default::default());
        if let Some(d) = first_difference(section, p.unwrap_or(&empty), q.unwrap_or(&empty)) {
            return Err(refuse(d.0, d.1, d.2));
        }
    }
    let registry: &Registry = &new.registry;
    let excluded: Vec<_> = registry
        .iter()
        .map(|(_, p)| p)
        .filter(|p| p.identity == Identity::Excluded)
        .collect();
    let old_cases: HashMap<&str, &crate::study::ResolvedCase> =
        old.cases.iter().map(|c| (c.case_id.as_str(), c)).collect();
    for case in &new.cases {
        let Some(before) = old_cases.get(case.case_id.as_str()) else {
            continue;
        };
        for param in &excluded {
            let (x, y) = (param.get(&before.params), param.get(&case.params));
            if param.applies(&case.params) && x != y {
                return Err(refuse(
                    format!("{} of case {} ({})", param.path, case.index, case.label),
                    x.to_string(),
                    y.to_string(),
                ));
            }
        }
    }
    Ok(())
}

/// Brings the run at `root` to `study` (see the module doc); a no-op when a sibling shard
/// did it first. `shard` names this process's staged files and leftovers.
pub fn extend(
    root: &Path,
    study: &Study,
    shard: super::shard::Shard,
    provenance: &Provenance,
) -> Result<(), LayoutError> {
    let prefix = &shard.part_prefix();
    // Its own leftovers first: a crashed batch's orphans are not rows to renumber.
    OutDir::open(root)?.clean_orphans(shard)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| LayoutError::Io { path, source }
    };
    let old_path = OutDir::study_path(root);
    let load_old = || {
        Study::load(&old_path, &LoadOptions::unlimited()).map_err(|e| LayoutError::Foreign {
            path: root.to_path_buf(),
            why: format!("its resolved study does not load: {e}"),
        })
    };
    // Refused before anything (the lock file too) is created …
    compatible(root, &load_old()?, study)?;
    let _lock = lock::exclusive(root).map_err(io(&lock::path(root)))?;
    let out = OutDir::open(root)?;
    let hash = study_hash(study);
    if out.manifest.study_hash == hash {
        return Ok(()); // a sibling shard extended it first
    }
    // … and checked again under the lock, against what is there now.
    let old = load_old()?;
    compatible(root, &old, study)?;
    let by_id: HashMap<String, (i64, String)> = study
        .cases
        .iter()
        .map(|c| (c.case_id.clone(), (c.index as i64, c.label.clone())))
        .collect();
    let relabel: HashMap<String, String> = by_id
        .iter()
        .map(|(id, (_, l))| (id.clone(), l.clone()))
        .collect();
    let reindex: HashMap<String, i64> = by_id.iter().map(|(id, (i, _))| (id.clone(), *i)).collect();
    let retire: HashSet<String> = out
        .done
        .keys()
        .filter(|id| !by_id.contains_key(*id))
        .cloned()
        .collect();
    let added = study
        .cases
        .iter()
        .filter(|c| !out.done.contains_key(&c.case_id))
        .count();
    let schema = Arc::new(arrow_schema::Schema::new(tables::case_fields(
        &study.declared_columns(),
    )));
    // The cases table last: until it is renumbered, a reader's index and label are the
    // old study's throughout.
    for t in table::ALL {
        let keep = retired_dir(root).join(t);
        let change = replace::Change {
            drop: retire.clone(),
            keep_dropped_in: Some(&keep),
            relabel: Some(&relabel),
            reindex: (t == table::CASES).then_some(&reindex),
            schema: (t == table::CASES).then(|| Arc::clone(&schema)),
            add: Vec::new(),
        };
        replace::apply(root, t, prefix, change).map_err(io(&root.join(t)))?;
    }
    let studies = studies_dir(root);
    std::fs::create_dir_all(&studies).map_err(io(&studies))?;
    let kept = studies.join(format!("{}.toml", out.manifest.study_hash));
    if !kept.exists() {
        std::fs::copy(&old_path, &kept).map_err(io(&kept))?;
    }
    let text = resolved::to_toml(study);
    super::layout::write_atomically(root, &studies.join(format!("{hash}.toml")), &text)?;
    super::layout::write_atomically(root, &old_path, &text)?;
    let mut manifest = out.manifest;
    if manifest.studies.is_empty() {
        let mut first = Contribution::of(study_hash(&old), &old, old.cases.len(), 0, provenance);
        first.source = "(the study that created the directory)".into();
        first.unix_s = manifest.created_unix_s;
        first.command_line = manifest
            .created_by
            .as_ref()
            .map_or_else(Vec::new, |p| p.command_line.clone());
        manifest.studies.push(first);
    }
    manifest.studies.push(Contribution::of(
        hash.clone(),
        study,
        added,
        retire.len(),
        provenance,
    ));
    manifest.study_hash = hash;
    manifest.case_count = study.cases.len();
    manifest.write(root)
}
