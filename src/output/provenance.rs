//! Who wrote a run: the kedsweep version, git revision and whether the tree was dirty,
//! the rustc that built it, the host, the command line, the worker threads, the shard and
//! when it started. The manifest keeps the creating run's; every Parquet part file carries
//! its own run's as key-value metadata (`kedsweep_*` keys), so a dataset merged from
//! shards, resumes and hosts still says what produced each row; `OUT/runs/RUN.json`
//! keeps every run's with its end time and case counts.

use serde::{Deserialize, Serialize};

use super::shard::Shard;

/// The provenance of one `kedsweep run` process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub kedsweep_version: String,
    pub git_revision: Option<String>,
    /// Whether the checkout it was built from had uncommitted changes.
    pub git_dirty: Option<bool>,
    pub rustc: Option<String>,
    pub host: String,
    pub command_line: Vec<String>,
    pub threads: usize,
    /// `I/N`.
    pub shard: String,
    pub started_unix_s: u64,
}

/// One study that contributed cases to a run (`manifest.json`, `studies`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contribution {
    pub study_hash: String,
    /// The study file it was read from.
    pub source: String,
    pub case_count: usize,
    /// Cases it added to the run (all of them for the first study).
    pub added: usize,
    /// Cases of the run it did not have, moved to `OUT/retired/`.
    pub retired: usize,
    pub unix_s: u64,
    pub command_line: Vec<String>,
}

impl Contribution {
    /// `study`, whose study hash is `study_hash`.
    pub fn of(
        study_hash: String,
        study: &crate::study::Study,
        added: usize,
        retired: usize,
        provenance: &Provenance,
    ) -> Self {
        Contribution {
            study_hash,
            source: study.path.display().to_string(),
            case_count: study.cases.len(),
            added,
            retired,
            unix_s: now_unix_s(),
            command_line: provenance.command_line.clone(),
        }
    }
}

/// `OUT/runs/RUN.json`: one run's provenance, when it ended (none while it runs, or if
/// it was killed) and what it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    #[serde(flatten)]
    pub provenance: Provenance,
    pub ended_unix_s: Option<u64>,
    /// Case counts by outcome (`ok`, `failed`, …, `retried`, `already_done`, `not_run`).
    pub cases: std::collections::BTreeMap<String, usize>,
    /// The signal that stopped it, if one did.
    pub stopped_by: Option<String>,
}

impl Provenance {
    /// This process, running with `threads` workers as `shard`.
    pub fn of_this_process(threads: usize, shard: Shard) -> Self {
        Provenance {
            kedsweep_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: option_env!("KEDSWEEP_GIT_REVISION").map(str::to_string),
            git_dirty: option_env!("KEDSWEEP_GIT_DIRTY").map(|d| d == "true"),
            rustc: option_env!("KEDSWEEP_RUSTC").map(str::to_string),
            host: host_name(),
            command_line: std::env::args().collect(),
            threads,
            shard: format!("{}/{}", shard.index, shard.count),
            started_unix_s: now_unix_s(),
        }
    }

    /// As Parquet key-value metadata (the version is written by the tables themselves).
    pub fn metadata(&self) -> Vec<(String, String)> {
        let text = |o: &Option<String>| o.clone().unwrap_or_default();
        vec![
            ("kedsweep_git_revision".into(), text(&self.git_revision)),
            (
                "kedsweep_git_dirty".into(),
                self.git_dirty.map_or(String::new(), |d| d.to_string()),
            ),
            ("kedsweep_rustc".into(), text(&self.rustc)),
            ("kedsweep_host".into(), self.host.clone()),
            (
                "kedsweep_command_line".into(),
                serde_json::to_string(&self.command_line).unwrap_or_default(),
            ),
            ("kedsweep_threads".into(), self.threads.to_string()),
            ("kedsweep_shard".into(), self.shard.clone()),
            (
                "kedsweep_run_started_unix_s".into(),
                self.started_unix_s.to_string(),
            ),
        ]
    }
}

/// Seconds since the Unix epoch.
pub fn now_unix_s() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// The host name (`gethostname`), or `$HOSTNAME`, or "unknown".
fn host_name() -> String {
    let mut buffer = [0u8; 256];
    // SAFETY: the buffer is writable for its whole length; the result is NUL-terminated
    // within it on success (truncated names are cut at the buffer's end).
    let ok = unsafe { libc::gethostname(buffer.as_mut_ptr().cast(), buffer.len() - 1) } == 0;
    let name = if ok {
        let end = buffer.iter().position(|&b| b == 0).unwrap_or(buffer.len());
        String::from_utf8_lossy(&buffer[..end]).into_owned()
    } else {
        String::new()
    };
    if name.is_empty() {
        std::env::var("HOSTNAME").unwrap_or_else(|_| "unknown".into())
    } else {
        name
    }
}
