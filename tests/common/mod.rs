//! Helpers shared by the integration tests that run the binary.

use std::process::Command;

/// Runs `kedsweep ARGS`: (exit code, stdout, stderr).
#[allow(dead_code)] // not every test binary that includes this module runs the binary
pub fn kedsweep(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_kedsweep"))
        .args(args)
        .output()
        .expect("the kedsweep binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).expect("UTF-8 stdout"),
        String::from_utf8(out.stderr).expect("UTF-8 stderr"),
    )
}

/// The study of `text` after a `name = "t"` line, as if read from `t.toml`.
#[allow(dead_code)]
pub fn study(text: &str) -> kedsweep::study::Study {
    kedsweep::study::Study::from_text(
        std::path::Path::new("t.toml"),
        format!("name = \"t\"\n{text}"),
        &kedsweep::study::LoadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `kedsweep run STUDY --out OUT --quiet` and asserts that every case ended ok.
#[allow(dead_code)] // not every test binary that includes this module runs studies
pub fn run_study(study: &std::path::Path, out: &std::path::Path) {
    let (code, _, stderr) = kedsweep(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
}

/// Writes `text` as a study in a fresh temporary directory and runs it (every case must
/// end ok or buckled): the directory (kept alive by the caller) and the run's OUT.
#[allow(dead_code)]
pub fn run_study_text(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let study = dir.path().join("study.toml");
    std::fs::write(&study, text).expect("the study is written");
    let out = dir.path().join("out");
    run_study(&study, &out);
    (dir, out)
}

/// Every record batch of a table directory's parts, in part-name order; asserts that the
/// directory holds only complete `.parquet` files.
#[allow(dead_code)] // not every test binary that includes this module reads tables
pub fn batches(dir: &std::path::Path) -> Vec<arrow_array::RecordBatch> {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let mut parts: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    parts.sort();
    parts
        .iter()
        .flat_map(|p| {
            assert_eq!(
                p.extension().unwrap(),
                "parquet",
                "only .parquet files in {}",
                dir.display()
            );
            ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(p).unwrap())
                .unwrap()
                .build()
                .unwrap()
                .map(|b| b.unwrap())
        })
        .collect()
}
