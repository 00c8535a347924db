//! Clean stops: SIGINT or SIGTERM in the middle of a sweep writes every finished case,
//! exits 130/143 within a bounded time, and `--resume` completes the run with the values
//! an uninterrupted run gives.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use arrow_array::{Array, Float64Array, StringArray};

const STUDY: &str = "name = \"stop\"
[simulation]
initial = \"rest\"
duration = 0.4
[indicators]
lyapunov = { enabled = false }
[output]
series = false
[[grid]]
diameter = [0.016, 0.018, 0.020, 0.022, 0.024, 0.026, 0.028, 0.030]
";

/// (case_id, max_abs_y_m, rms_z_m) of every row, sorted by case id.
fn rows(out: &Path) -> Vec<(String, f64, f64)> {
    let mut rows = Vec::new();
    for b in common::batches(&out.join("cases")) {
        let ids = b.column_by_name("case_id").unwrap();
        let ids = ids.as_any().downcast_ref::<StringArray>().unwrap();
        let f = |name: &str| {
            b.column_by_name(name)
                .unwrap()
                .as_any()
                .downcast_ref::<Float64Array>()
                .unwrap()
                .clone()
        };
        let (y, z) = (f("max_abs_y_m"), f("rms_z_m"));
        for i in 0..ids.len() {
            rows.push((ids.value(i).to_string(), y.value(i), z.value(i)));
        }
    }
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    rows
}

fn stop_and_resume(signal: i32, code: i32, name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("stop.toml");
    std::fs::write(&study, STUDY).unwrap();
    let out = dir.path().join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_kedsweep"))
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--quiet", "--threads", "1", "--batch-cases", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first finished case on disk, then signal.
    let cases = out.join("cases");
    let started = Instant::now();
    while std::fs::read_dir(&cases).map_or(0, |d| d.count()) == 0 {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no case finished"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let signalled = Instant::now();
    unsafe { libc::kill(child.id() as i32, signal) };
    let output = child.wait_with_output().unwrap();
    let took = signalled.elapsed();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(output.status.code(), Some(code), "{stderr}");
    assert!(stderr.contains(&format!("stopped by {name}")), "{stderr}");
    assert!(stderr.contains("--resume` completes the run"), "{stderr}");
    // Bounded: the running case is cut at its next step (Slurm's KillWait is 30 s).
    assert!(
        took < Duration::from_secs(10),
        "took {took:?} after the signal"
    );
    let partial = rows(&out);
    assert!(
        !partial.is_empty() && partial.len() < 8,
        "{} rows",
        partial.len()
    );
    let mut ids: Vec<&String> = partial.iter().map(|r| &r.0).collect();
    ids.dedup();
    assert_eq!(ids.len(), partial.len(), "no case twice");
    // Resume completes it; an uninterrupted run gives the same values, bit for bit.
    let (resumed, _, stderr) = common::kedsweep(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(resumed, 0, "{stderr}");
    let whole = dir.path().join("whole");
    common::run_study(&study, &whole);
    let (a, b) = (rows(&out), rows(&whole));
    assert_eq!(a.len(), 8);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0, y.0);
        assert_eq!(x.1.to_bits(), y.1.to_bits(), "{}", x.0);
        assert_eq!(x.2.to_bits(), y.2.to_bits(), "{}", x.0);
    }
}

#[test]
fn sigint_writes_the_finished_cases_and_resume_completes_the_run() {
    stop_and_resume(libc::SIGINT, 130, "SIGINT");
}

#[test]
fn sigterm_does_the_same_with_its_own_exit_code() {
    stop_and_resume(libc::SIGTERM, 143, "SIGTERM");
}
