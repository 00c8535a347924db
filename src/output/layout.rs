//! The output directory of a run:
//!
//! ```text
//! OUT/study.toml              the resolved study (every default filled in)
//! OUT/manifest.json           provenance: study hash, version, git revision, cases, shards
//! OUT/cases/part-*.parquet    one row per case
//! OUT/series/part-*.parquet   the platform's elastic state, long format
//! OUT/limbs/part-*.parquet    per case and limb: force extremes
//! OUT/.staging/               files being written (renamed into place when complete)
//!
//! OUT/runs/RUN.json           every run: provenance, end time, case counts
//! OUT/studies/HASH.toml       every study that contributed (`output::extend`)
//! OUT/retired/TABLE/          rows of cases a later study no longer has
//! OUT/.lock                   the writers' lock (`output::lock`)
//! ```
//!
//! A new OUT must not exist (or `--overwrite`); `--resume` creates or continues one: with
//! the same study it runs the cases not yet written, with a study that differs only by
//! its cases the caller extends the run (`output::extend`) and prepares it again. Every refusal happens before anything
//! on disk changes.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::parquet;
use super::read::{self, ReadError};
use super::resolved;
use super::schema::table;
use super::shard::Shard;
use crate::study::Study;

/// What `manifest.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub study_name: String,
    pub study_hash: String,
    pub kedsweep_version: String,
    pub git_revision: Option<String>,
    pub schema_version: String,
    pub case_count: usize,
    /// The shard count of the run that created the directory (status reports by it).
    pub shard_count: usize,
    pub created_unix_s: u64,
    /// The run that created the directory: git revision and dirty flag, rustc, host,
    /// command line, threads, shard, start (absent in directories of older versions).
    #[serde(default)]
    pub created_by: Option<super::provenance::Provenance>,
    /// Every study that contributed cases, first to last (`output::extend`).
    #[serde(default)]
    pub studies: Vec<super::provenance::Contribution>,
}

impl Manifest {
    /// Writes `OUT/manifest.json` atomically.
    pub fn write(&self, root: &Path) -> Result<(), LayoutError> {
        let text = serde_json::to_string_pretty(self).unwrap_or_default();
        write_atomically(root, &OutDir::manifest_path(root), &text)
    }
}

/// Writes `path` (in `root`) through a file of this process in `root/.staging`, fsynced,
/// then renamed into place: a reader sees the old file or the new one.
pub fn write_atomically(root: &Path, path: &Path, text: &str) -> Result<(), LayoutError> {
    let staging = root.join(".staging");
    std::fs::create_dir_all(&staging).map_err(io(&staging))?;
    let name = path
        .file_name()
        .map_or("file".into(), |n| n.to_string_lossy());
    // A name of this process: sibling shards may be writing too.
    let staged = staging.join(format!("{name}.{}.tmp", std::process::id()));
    std::fs::write(&staged, text).map_err(io(&staged))?;
    std::fs::File::open(&staged)
        .and_then(|f| f.sync_all())
        .map_err(io(&staged))?;
    std::fs::rename(&staged, path).map_err(io(path))
}

/// A prepared output directory.
#[derive(Debug, Clone)]
pub struct OutDir {
    pub root: PathBuf,
    pub manifest: Manifest,
    /// `case_id → status` of the cases already written.
    pub done: HashMap<String, String>,
}

/// Why a run cannot use its output directory.
#[derive(Debug, thiserror::Error)]
pub enum LayoutError {
    #[error("{0} already exists; pass --resume to continue it or --overwrite to replace it")]
    Exists(PathBuf),
    #[error(
        "{path} holds a different study (hash {found}, this study {expected}); resume it with its own study file, or choose another --out"
    )]
    Mismatch {
        path: PathBuf,
        found: String,
        expected: String,
    },
    #[error("{path} is not a kedsweep output directory ({why}); choose another --out")]
    Foreign { path: PathBuf, why: String },
    #[error("cannot write to {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "{path} was written with table layout {found} and this kedsweep writes layout {expected}: their parts cannot be mixed in one run; run the study into another --out (or --overwrite this one)"
    )]
    Schema {
        path: PathBuf,
        found: String,
        expected: String,
    },
    #[error(
        "{path} cannot be extended with this study: its {setting} is {found} and this study's is {expected}; rows computed under the one cannot join rows of the other (a run's cases may differ, not what shapes their rows). Run the study into another --out, or set {setting} back"
    )]
    Incompatible {
        path: PathBuf,
        setting: String,
        found: String,
        expected: String,
    },
    #[error(transparent)]
    Read(#[from] ReadError),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> LayoutError + '_ {
    move |source| LayoutError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl OutDir {
    pub fn table(&self, table: &str) -> PathBuf {
        self.root.join(table)
    }

    pub fn staging(&self) -> PathBuf {
        self.root.join(".staging")
    }

    pub fn manifest_path(root: &Path) -> PathBuf {
        root.join("manifest.json")
    }

    /// Writes `OUT/runs/NAME.json`, one run's record (at its start, then at its end).
    pub fn record_run(
        &self,
        name: &str,
        record: &super::provenance::RunRecord,
    ) -> Result<(), LayoutError> {
        let dir = self.root.join("runs");
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        let text = serde_json::to_string_pretty(record).unwrap_or_default();
        write_atomically(&self.root, &dir.join(format!("{name}.json")), &text)
    }

    /// Every run's record, by start time (unreadable records skipped).
    pub fn runs(root: &Path) -> Vec<super::provenance::RunRecord> {
        let mut runs: Vec<super::provenance::RunRecord> = std::fs::read_dir(root.join("runs"))
            .into_iter()
            .flatten()
            .filter_map(|e| std::fs::read_to_string(e.ok()?.path()).ok())
            .filter_map(|text| serde_json::from_str(&text).ok())
            .collect();
        runs.sort_by_key(|r| r.provenance.started_unix_s);
        runs
    }

    /// `OUT/study.toml`, the resolved study.
    pub fn study_path(root: &Path) -> PathBuf {
        root.join("study.toml")
    }

    /// Reads an existing output directory.
    pub fn open(root: &Path) -> Result<OutDir, LayoutError> {
        let path = OutDir::manifest_path(root);
        let text = std::fs::read_to_string(&path).map_err(|e| LayoutError::Foreign {
            path: root.to_path_buf(),
            why: format!("no readable manifest.json: {e}"),
        })?;
        let manifest: Manifest = serde_json::from_str(&text).map_err(|e| LayoutError::Foreign {
            path: root.to_path_buf(),
            why: format!("manifest.json: {e}"),
        })?;
        let done = read::case_statuses(&root.join(table::CASES))?;
        Ok(OutDir {
            root: root.to_path_buf(),
            manifest,
            done,
        })
    }

    /// Prepares `root` for a run of `study` by `shard`. Several shards may prepare the
    /// same directory at once (a Slurm job array): creation is idempotent, and each
    /// process cleans only its own shard's leftovers.
    pub fn prepare(
        root: &Path,
        study: &Study,
        shard: Shard,
        resume: bool,
        overwrite: bool,
        provenance: &super::provenance::Provenance,
    ) -> Result<OutDir, LayoutError> {
        let hash = study_hash(study);
        let manifest = OutDir::manifest_path(root);
        let empty = || {
            std::fs::read_dir(root)
                .map(|mut d| d.next().is_none())
                .unwrap_or(true)
        };
        if root.exists() && !resume && !empty() {
            if !overwrite {
                return Err(LayoutError::Exists(root.to_path_buf()));
            }
            // Only a kedsweep directory is replaced, never an arbitrary one.
            OutDir::open(root)?;
            std::fs::remove_dir_all(root).map_err(io(root))?;
        }
        if resume && root.exists() && !manifest.exists() && !only_kedsweep_entries(root) {
            return Err(LayoutError::Foreign {
                path: root.to_path_buf(),
                why: "it has files but no manifest.json".into(),
            });
        }
        if !manifest.exists() {
            create(root, study, &hash, shard.count, provenance)?;
        }
        let out = OutDir::open(root)?;
        if out.manifest.schema_version != super::tables::SCHEMA_VERSION {
            return Err(LayoutError::Schema {
                path: root.to_path_buf(),
                found: out.manifest.schema_version,
                expected: super::tables::SCHEMA_VERSION.into(),
            });
        }
        if out.manifest.study_hash != hash {
            // With --resume the caller may extend the run (`output::extend`) and prepare
            // again.
            return Err(LayoutError::Mismatch {
                path: root.to_path_buf(),
                found: out.manifest.study_hash,
                expected: hash,
            });
        }
        out.clean_orphans(shard)?;
        Ok(out)
    }

    /// Removes this shard's staged files and its series/limbs parts of batches whose
    /// cases part never landed (the cases part is each batch's commit mark). Other
    /// shards' files are theirs: they may be running.
    pub fn clean_orphans(&self, shard: Shard) -> Result<(), LayoutError> {
        let own = shard.part_prefix();
        let mine = |p: &Path| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&own))
        };
        let staging = self.staging();
        if staging.is_dir() {
            for entry in std::fs::read_dir(&staging).map_err(io(&staging))? {
                let path = entry.map_err(io(&staging))?.path();
                if mine(&path) {
                    std::fs::remove_file(&path).map_err(io(&path))?;
                }
            }
        }
        let committed: std::collections::HashSet<_> = parquet::parts(&self.table(table::CASES))
            .map_err(io(&self.root))?
            .into_iter()
            .filter_map(|p| p.file_name().map(|n| n.to_owned()))
            .collect();
        for name in [
            table::SERIES,
            table::LIMBS,
            table::SECTIONS,
            table::LYAPUNOV,
        ] {
            for part in parquet::parts(&self.table(name)).map_err(io(&self.root))? {
                if mine(&part) && !part.file_name().is_some_and(|n| committed.contains(n)) {
                    std::fs::remove_file(&part).map_err(io(&part))?;
                }
            }
        }
        Ok(())
    }
}

/// Whether `root` holds nothing but what kedsweep creates (a sibling shard may be
/// creating it right now).
fn only_kedsweep_entries(root: &Path) -> bool {
    std::fs::read_dir(root)
        .map(|d| {
            d.filter_map(|e| e.ok()).all(|e| {
                let name = e.file_name().to_string_lossy().to_string();
                table::ALL.contains(&name.as_str())
                    || [
                        ".staging",
                        ".lock",
                        "study.toml",
                        "studies",
                        "retired",
                        "runs",
                    ]
                    .contains(&name.as_str())
            })
        })
        .unwrap_or(false)
}

fn create(
    root: &Path,
    study: &Study,
    hash: &str,
    shard_count: usize,
    provenance: &super::provenance::Provenance,
) -> Result<(), LayoutError> {
    std::fs::create_dir_all(root).map_err(io(root))?;
    for dir in table::ALL
        .iter()
        .map(|t| root.join(t))
        .chain([root.join(".staging")])
    {
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    }
    let manifest = Manifest {
        study_name: study.name.clone(),
        study_hash: hash.to_string(),
        kedsweep_version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision: option_env!("KEDSWEEP_GIT_REVISION").map(str::to_string),
        schema_version: super::tables::SCHEMA_VERSION.to_string(),
        case_count: study.cases.len(),
        shard_count,
        created_unix_s: provenance.started_unix_s,
        created_by: Some(provenance.clone()),
        studies: vec![super::provenance::Contribution::of(
            hash.to_string(),
            study,
            study.cases.len(),
            0,
            provenance,
        )],
    };
    write_atomically(root, &OutDir::study_path(root), &resolved::to_toml(study))?;
    manifest.write(root)
}

/// The study hash: the study's name, every case (index and id) and the settings that
/// shape its outputs. Two studies with the same hash produce the same tables.
pub fn study_hash(study: &Study) -> String {
    let mut text = format!(
        "kedsweep-study-v1\n{}\n{:?}\n{:?}\n",
        study.name, study.indicators, study.output
    );
    for c in &study.cases {
        text.push_str(&format!("{} {}\n", c.index, c.case_id));
    }
    blake3::hash(text.as_bytes()).to_hex()[..16].to_string()
}
