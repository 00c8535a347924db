//! `kedsweep run` and `status` through the binary: the documented layout and schema,
//! identical values for any thread count and shard split, a SIGKILLed run resumed to
//! exactly the uninterrupted rows, failing cases as rows, and bad input that changes
//! nothing on disk.

mod common;
use common::{batches, kedsweep};

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use arrow_array::types::Int32Type;
use arrow_array::{
    Array, BooleanArray, DictionaryArray, Float64Array, Int32Array, Int64Array, ListArray,
    StringArray,
};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn write_study(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("name = \"{name}\"\n{body}")).unwrap();
    path
}

/// Six short cases.
const SIX: &str = "[simulation]\nduration = 0.01\n[output]\nevery = 4\n[[grid]]\ndiameter = [0.015, 0.02, 0.03]\nplatform_mass = [30.0, 60.0]\n";

/// A cell as exact text (floats by their bits).
fn cell(a: &dyn Array, i: usize) -> String {
    if a.is_null(i) {
        return "null".into();
    }
    let any = a.as_any();
    if let Some(x) = any.downcast_ref::<Float64Array>() {
        return format!("{:x}", x.value(i).to_bits());
    }
    if let Some(x) = any.downcast_ref::<Int64Array>() {
        return x.value(i).to_string();
    }
    if let Some(x) = any.downcast_ref::<Int32Array>() {
        return x.value(i).to_string();
    }
    if let Some(x) = any.downcast_ref::<BooleanArray>() {
        return x.value(i).to_string();
    }
    if let Some(x) = any.downcast_ref::<StringArray>() {
        return x.value(i).to_string();
    }
    if let Some(x) = any.downcast_ref::<DictionaryArray<Int32Type>>() {
        let values = x.values().as_any().downcast_ref::<StringArray>().unwrap();
        return values.value(x.key(i).unwrap()).to_string();
    }
    if let Some(x) = any.downcast_ref::<ListArray>() {
        let v = x.value(i);
        return (0..v.len())
            .map(|k| cell(v.as_ref(), k))
            .collect::<Vec<_>>()
            .join(",");
    }
    panic!("unexpected column type {:?}", a.data_type());
}

/// Every row of a table as text, sorted, without the columns that measure the machine.
fn rows(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for b in batches(dir) {
        let keep: Vec<usize> = (0..b.num_columns())
            .filter(|&c| b.schema().field(c).name() != "wall_time_s")
            .collect();
        for i in 0..b.num_rows() {
            out.push(
                keep.iter()
                    .map(|&c| cell(b.column(c).as_ref(), i))
                    .collect::<Vec<_>>()
                    .join("|"),
            );
        }
    }
    out.sort();
    out
}

fn tables(out: &Path) -> BTreeMap<&'static str, Vec<String>> {
    ["cases", "series", "limbs"]
        .into_iter()
        .map(|t| (t, rows(&out.join(t))))
        .collect()
}

#[test]
fn run_writes_the_documented_layout_with_one_row_per_case() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let (code, _, stderr) = kedsweep(&[
        "run",
        "studies/quick.toml",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("2 ok, 0 diverged, 0 failed"), "{stderr}");
    for f in ["study.toml", "manifest.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    for key in [
        "study_hash",
        "kedsweep_version",
        "git_revision",
        "case_count",
        "shard_count",
        "schema_version",
        "created_unix_s",
    ] {
        assert!(manifest.get(key).is_some(), "manifest lacks {key}");
    }
    assert_eq!(manifest["case_count"], 2);
    let cases = batches(&out.join("cases"));
    let n: usize = cases.iter().map(|b| b.num_rows()).sum();
    assert_eq!(n, 2, "one row per case");
    let schema = cases[0].schema();
    let part = std::fs::read_dir(out.join("cases"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(&part).unwrap()).unwrap();
    let metadata = builder.schema().metadata().clone();
    assert_eq!(
        metadata["study_hash"],
        manifest["study_hash"].as_str().unwrap()
    );
    assert_eq!(metadata["kedsweep_version"], env!("CARGO_PKG_VERSION"));
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .unwrap();
    assert!(kv.iter().any(|k| k.key == "study_hash" && k.value.as_deref() == manifest["study_hash"].as_str()));
    for name in [
        "index",
        "case_id",
        "label",
        "trajectory",
        "material",
        "youngs_modulus_pa",
        "shear_modulus_pa",
        "density_kg_m3",
        "diameter_m",
        "platform_mass_kg",
        "dt_s",
        "time_unit_s",
        "duration_s",
        "nonlinear",
        "a_m_per_s",
        "a_k_s",
        "status",
        "message",
        "wall_time_s",
        "steps",
        "newton_solves",
        "n_dof",
        "f1_hz",
        "f6_hz",
        "max_abs_x_m",
        "rms_z_m",
        "valid",
    ] {
        let field = schema
            .field_with_name(name)
            .unwrap_or_else(|_| panic!("cases lacks {name}"));
        let column = cases[0].column_by_name(name).unwrap();
        assert_eq!(
            column.null_count(),
            0,
            "{name} ({:?}) has nulls",
            field.data_type()
        );
    }
    assert_eq!(
        cell(cases[0].column_by_name("status").unwrap().as_ref(), 0),
        "ok"
    );
    assert_eq!(
        cell(cases[0].column_by_name("n_dof").unwrap().as_ref(), 0),
        "180"
    );
    // Series: t = 0 and every 5th of 200 steps, for both cases; limbs: 5 per case.
    let series: usize = batches(&out.join("series"))
        .iter()
        .map(|b| b.num_rows())
        .sum();
    assert_eq!(series, 2 * 41);
    let limbs: usize = batches(&out.join("limbs"))
        .iter()
        .map(|b| b.num_rows())
        .sum();
    assert_eq!(limbs, 10);
    // The resolved study reloads to the same cases: status finds every row.
    let (code, stdout, _) = kedsweep(&["status", out.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let status: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        (
            status["ok"].as_u64(),
            status["missing"].as_u64(),
            status["complete"].as_bool()
        ),
        (Some(2), Some(0), Some(true))
    );
}

#[test]
fn thread_counts_and_shard_splits_give_identical_values() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write_study(tmp.path(), "six", SIX);
    let s = study.to_str().unwrap();
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    let sharded = tmp.path().join("sharded");
    assert_eq!(
        kedsweep(&[
            "run",
            s,
            "--out",
            one.to_str().unwrap(),
            "--threads",
            "1",
            "--quiet"
        ])
        .0,
        0
    );
    assert_eq!(
        kedsweep(&[
            "run",
            s,
            "--out",
            two.to_str().unwrap(),
            "--threads",
            "2",
            "--quiet"
        ])
        .0,
        0
    );
    for i in 0..3 {
        let shard = format!("{i}/3");
        let (code, _, err) = kedsweep(&[
            "run",
            s,
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            &shard,
            "--resume",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let reference = tables(&one);
    assert_eq!(reference["cases"].len(), 6);
    assert_eq!(tables(&two), reference, "--threads 2");
    assert_eq!(tables(&sharded), reference, "three shards");
}

#[test]
fn a_killed_run_resumes_to_exactly_the_rows_of_an_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let body = "[simulation]\nduration = 0.03\n[[grid]]\ndiameter = { from = 0.015, to = 0.035, steps = 12 }\n";
    let study = write_study(tmp.path(), "twelve", body);
    let s = study.to_str().unwrap();
    let reference = tmp.path().join("reference");
    assert_eq!(
        kedsweep(&["run", s, "--out", reference.to_str().unwrap(), "--quiet"]).0,
        0
    );
    let out = tmp.path().join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_kedsweep"))
        .args([
            "run",
            s,
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
            "--batch-cases",
            "1",
            "--quiet",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill as soon as the first batch is committed, mid-sweep.
    let started = Instant::now();
    while std::fs::read_dir(out.join("cases"))
        .map(|d| d.count())
        .unwrap_or(0)
        < 2
    {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no batch written"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let partial = rows(&out.join("cases")).len();
    assert!(
        (2..12).contains(&partial),
        "killed mid-sweep: {partial} of 12 written"
    );
    let (code, _, stderr) = kedsweep(&[
        "run",
        s,
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains(&format!("({partial} already done)")),
        "{stderr}"
    );
    assert_eq!(
        tables(&out),
        tables(&reference),
        "each case once, same values"
    );
    assert!(
        !out.join(".staging").exists(),
        "no staging directory is left in a finished output"
    );
}

#[test]
fn a_diverging_case_is_a_row_and_the_sweep_completes_with_exit_1() {
    let tmp = tempfile::tempdir().unwrap();
    // A 1 mm limb under 105 kg with an absurd 50 ms step, next to a normal case.
    let body = "[simulation]\nduration = 0.2\ninitial = \"rest\"\n[[case]]\ndiameter = 0.001\nplatform_mass = 105.0\nsimulation.dt = 0.05\nsimulation.time_unit = 0.05\n[[case]]\nsimulation.duration = 0.01\n";
    let study = write_study(tmp.path(), "diverge", body);
    let out = tmp.path().join("out");
    let (code, _, stderr) = kedsweep(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("1 ok, 1 diverged, 0 failed"), "{stderr}");
    let cases = rows(&out.join("cases"));
    assert_eq!(cases.len(), 2);
    assert!(
        cases
            .iter()
            .any(|r| r.contains("|diverged|diverged at t = 0.05 s")),
        "{cases:?}"
    );
}

fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p)
            } else {
                out.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn bad_input_exits_2_and_changes_nothing_on_disk() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, _, stderr) = kedsweep(&[
        "run",
        "studies/none.toml",
        "--out",
        tmp.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("cannot read study file studies/none.toml"),
        "{stderr}"
    );
    assert!(!tmp.path().join("x").exists());
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    assert_eq!(
        kedsweep(&["run", "studies/quick.toml", "--out", o, "--quiet"]).0,
        0
    );
    let before = snapshot(&out);
    let (code, _, stderr) = kedsweep(&["run", "studies/quick.toml", "--out", o]);
    assert_eq!(code, 2);
    assert!(
        stderr
            .contains("already exists; pass --resume to continue it or --overwrite to replace it"),
        "{stderr}"
    );
    let other = write_study(
        tmp.path(),
        "other",
        "[[grid]]\ndiameter = [0.02, 0.03]\n[simulation]\nduration = 0.01\n",
    );
    let (code, _, stderr) = kedsweep(&["run", other.to_str().unwrap(), "--out", o, "--resume"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("cannot be extended with this study: its name is \"quick\" and this study's is \"other\""),
        "{stderr}"
    );
    assert_eq!(snapshot(&out), before, "nothing on disk changed");
    // A run written with another table layout is not resumed into (its parts and ours
    // could not be read as one table).
    let manifest = out.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let older = text.replace(
        &format!(
            "\"schema_version\": \"{}\"",
            kedsweep::output::tables::SCHEMA_VERSION
        ),
        "\"schema_version\": \"0\"",
    );
    assert_ne!(older, text, "the manifest names its schema version");
    std::fs::write(&manifest, &older).unwrap();
    let before = snapshot(&out);
    let (code, _, stderr) = kedsweep(&["run", "studies/quick.toml", "--out", o, "--resume"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("written with table layout 0"), "{stderr}");
    assert_eq!(snapshot(&out), before, "nothing on disk changed");
    // An OUT that cannot be created (its parent is a file).
    let file = tmp.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    let (code, _, stderr) = kedsweep(&[
        "run",
        "studies/quick.toml",
        "--out",
        file.join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("cannot write to"), "{stderr}");
    // --overwrite replaces only a kedsweep directory.
    let foreign = tmp.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), "precious").unwrap();
    let (code, _, stderr) = kedsweep(&[
        "run",
        "studies/quick.toml",
        "--out",
        foreign.to_str().unwrap(),
        "--overwrite",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(
        std::fs::read_to_string(foreign.join("thesis.tex")).unwrap(),
        "precious"
    );
    let (code, _, _) = kedsweep(&[
        "run",
        "studies/quick.toml",
        "--out",
        o,
        "--overwrite",
        "--quiet",
    ]);
    assert_eq!(code, 0);
}

#[test]
fn status_reports_each_shard_and_the_list_to_resubmit() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write_study(tmp.path(), "six", SIX);
    let out = tmp.path().join("out");
    for shard in ["0/3", "2/3"] {
        let (code, _, err) = kedsweep(&[
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--shard",
            shard,
            "--resume",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let (code, stdout, _) = kedsweep(&["status", out.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("6 cases, 4 ok, 0 failed, 2 missing (3 shards)"),
        "{stdout}"
    );
    assert!(stdout.ends_with("resubmit: --array=1\n"), "{stdout}");
    let (_, json, _) = kedsweep(&["status", out.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["resubmit"], "1");
    assert_eq!(v["shards"][1]["missing"], 2);
    let (code, _, stderr) = kedsweep(&["status", tmp.path().to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("is not the output directory of a `kedsweep run`"),
        "{stderr}"
    );
    let missing = tmp.path().join("no-such-run");
    let (code, _, stderr) = kedsweep(&["status", missing.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("does not exist; pass the --out directory of a `kedsweep run`")
            && !stderr.contains("choose another --out"),
        "{stderr}"
    );
}

#[test]
fn zero_threads_is_bad_input_with_one_message_for_run_and_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for args in [
        vec![
            "run",
            "studies/quick.toml",
            "--threads",
            "0",
            "--out",
            out.to_str().unwrap(),
        ],
        vec![
            "check",
            "studies/paper.toml",
            "--golden",
            "tests/golden/paper",
            "--threads",
            "0",
        ],
    ] {
        let (code, _, stderr) = kedsweep(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(
            stderr.contains("--threads 0: give at least 1 thread"),
            "{stderr}"
        );
    }
    assert!(!out.exists(), "nothing is written for bad input");
}

#[test]
fn the_summary_names_the_cases_that_did_not_end_ok_with_their_messages() {
    // `diameter = 20` (meant as mm): a 20 m limb whose static start cannot converge.
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("mm.toml");
    std::fs::write(
        &study,
        "name = \"mm\"\n[simulation]\nduration = 0.01\n[[grid]]\ndiameter = [0.02, 20.0]\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, _, stderr) = common::kedsweep(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("1 ok, 0 diverged, 1 failed"), "{stderr}");
    assert!(
        stderr.contains("  case 1 (eq21-steel-d20.000-m36.64) failed: static start:"),
        "{stderr}"
    );
}

#[test]
fn the_manifest_status_and_every_part_file_carry_the_runs_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (code, _, stderr) = kedsweep(&[
        "run",
        "studies/quick.toml",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let (code, stdout, stderr) = kedsweep(&["status", out.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let status: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let by = &status["created_by"];
    assert_eq!(by["threads"], 1);
    assert_eq!(by["shard"], "0/1");
    assert!(by["rustc"].as_str().unwrap().starts_with("rustc "), "{by}");
    assert!(!by["host"].as_str().unwrap().is_empty());
    assert!(
        by["command_line"]
            .as_array()
            .unwrap()
            .iter()
            .any(|a| a == "--threads")
    );
    assert!(by["git_dirty"].is_boolean(), "{by}");
    for part in std::fs::read_dir(out.join("cases")).unwrap() {
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let reader =
            ParquetRecordBatchReaderBuilder::try_new(File::open(part.unwrap().path()).unwrap())
                .unwrap();
        let kv = reader
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .unwrap();
        let get = |k: &str| kv.iter().find(|e| e.key == k).and_then(|e| e.value.clone());
        assert_eq!(get("kedsweep_threads").as_deref(), Some("1"));
        assert_eq!(get("kedsweep_shard").as_deref(), Some("0/1"));
        assert_eq!(get("kedsweep_host").as_deref(), by["host"].as_str());
        let written: u64 = get("kedsweep_written_unix_s").unwrap().parse().unwrap();
        assert!(written >= by["started_unix_s"].as_u64().unwrap());
    }
    // The run's record: its start, its end (after every part was written), its counts.
    let runs = status["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1, "{status}");
    let run = &runs[0];
    assert_eq!(run["started_unix_s"], by["started_unix_s"]);
    assert!(run["ended_unix_s"].as_u64().unwrap() >= run["started_unix_s"].as_u64().unwrap());
    assert_eq!(run["cases"]["ok"], 2);
    assert!(run["stopped_by"].is_null());
    assert_eq!(status["studies"].as_array().unwrap().len(), 1);
}

/// Six cases, with the tangent λ₁ (the default) and without: they run in lockstep
/// batches (`--lanes`), and every value of every table — λ₁, its error and running
/// estimate included — is bit for bit the run of each case alone (`--lanes 1`), for any
/// width, thread count and shard split (issue 18: lanes never mix). With the twin, cases
/// run alone.
#[test]
fn lockstep_batches_give_the_values_of_each_case_alone() {
    for (name, indicators) in [
        ("tangent", ""),
        ("plain", "[indicators]\nlyapunov = { enabled = false }\n"),
    ] {
        lockstep_matches_alone(name, indicators);
    }
    let tmp = tempfile::tempdir().unwrap();
    let body = format!("{SIX}[indicators]\nlyapunov = {{ twin = true }}\n");
    let study = write_study(tmp.path(), "twin", &body);
    let out = tmp.path().join("out");
    let (code, _, err) = kedsweep(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--lanes",
        "4",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        !err.contains("lockstep"),
        "the twin does not ride a batch: {err}"
    );
}

fn lockstep_matches_alone(what: &str, indicators: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let body = format!("{SIX}{indicators}");
    let study = write_study(tmp.path(), "six", &body);
    let s = study.to_str().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = tmp.path().join(name);
        let mut args = vec!["run", s, "--out", out.to_str().unwrap(), "--quiet"];
        args.extend_from_slice(extra);
        let (code, _, err) = kedsweep(&args);
        assert_eq!(code, 0, "{err}");
        (out, err)
    };
    let (alone, err) = run("alone", &["--lanes", "1", "--threads", "1"]);
    assert!(!err.contains("lockstep"), "{err}");
    let reference = tables(&alone);
    assert_eq!(reference["cases"].len(), 6);
    let estimates: usize = batches(&alone.join("cases"))
        .iter()
        .map(|b| {
            let column = b.column_by_name("lle_per_s").expect("an lle_per_s column");
            column.len() - column.null_count()
        })
        .sum();
    let expected = if indicators.is_empty() { 6 } else { 0 };
    assert_eq!(estimates, expected, "{what}: cases with a tangent λ₁");
    for (name, extra, batched) in [
        ("four", &["--lanes", "4", "--threads", "2"][..], 6),
        ("two", &["--lanes", "2", "--threads", "1"][..], 6),
        // Fewer than 8 of the key: a batch of 4 and one of 2 (on 2 threads the schedule
        // keeps both: tests/schedule.rs).
        ("eight", &["--lanes", "8", "--threads", "2"][..], 6),
    ] {
        let (out, err) = run(name, extra);
        assert!(
            err.contains(&format!("({batched} cases in lockstep batches)")),
            "{name}: {err}"
        );
        assert_eq!(tables(&out), reference, "{what}: {extra:?}");
    }
    // A wall-clock limit keeps its meaning: such cases run alone (a batch's clock runs
    // for all its cases), with the same numbers.
    let (out, err) = run("limited", &["--case-timeout", "600"]);
    assert!(!err.contains("lockstep"), "{err}");
    assert_eq!(tables(&out), reference, "--case-timeout");
    let sharded = tmp.path().join("sharded");
    for i in 0..2 {
        let shard = format!("{i}/2");
        let out = sharded.to_str().unwrap();
        let (code, _, err) = kedsweep(&[
            "run",
            s,
            "--out",
            out,
            "--shard",
            &shard,
            "--resume",
            "--quiet",
            "--threads",
            "2",
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("(2 cases in lockstep batches)"), "{err}");
    }
    assert_eq!(
        tables(&sharded),
        reference,
        "two shards of three: a batch of 2 and one alone"
    );
    let (code, _, err) = kedsweep(&[
        "run",
        s,
        "--out",
        tmp.path().join("x").to_str().unwrap(),
        "--lanes",
        "3",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`3` is not a lockstep width; valid: 1, 2, 4, 8"),
        "{err}"
    );
}
