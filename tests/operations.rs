//! Operating a run through the front door: extending it with new cases (`--resume` with a
//! grown study), retrying failed and timed-out cases (`--retry`, rows replaced, never
//! doubled), one case alone (`--case`, `--set`), and the per-case time limit. Every
//! comparison is bit for bit: the cases keep their ids, so their rows must not change.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use arrow_array::Array;
use common::kedsweep;

const TABLES: [&str; 5] = ["cases", "series", "limbs", "sections", "lyapunov"];

/// Every row of a table as text (floats by their bits), sorted; `skip` columns left out
/// (wall times differ run to run).
fn rows(dir: &Path, skip: &[&str]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for batch in common::batches(dir) {
        let schema = batch.schema();
        let columns: Vec<(usize, &str)> = schema
            .fields()
            .iter()
            .enumerate()
            .map(|(i, f)| (i, f.name().as_str()))
            .filter(|(_, n)| !skip.contains(n))
            .collect();
        for row in 0..batch.num_rows() {
            out.push(
                columns
                    .iter()
                    .map(|&(i, name)| cell(batch.column(i).as_ref(), row, name))
                    .collect(),
            );
        }
    }
    out.sort();
    out
}

fn cell(column: &dyn Array, row: usize, name: &str) -> String {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int32Type, Int64Type};
    use arrow_schema::DataType;
    if column.is_null(row) {
        return format!("{name}=null");
    }
    let value = match column.data_type() {
        DataType::Float64 => format!(
            "{:x}",
            column.as_primitive::<Float64Type>().value(row).to_bits()
        ),
        DataType::Int64 => column.as_primitive::<Int64Type>().value(row).to_string(),
        DataType::Int32 => column.as_primitive::<Int32Type>().value(row).to_string(),
        DataType::Boolean => column.as_boolean().value(row).to_string(),
        DataType::Utf8 => column.as_string::<i32>().value(row).to_string(),
        DataType::Dictionary(_, _) => {
            let d = column.as_dictionary::<Int32Type>();
            let values = d.values().as_string::<i32>();
            values.value(d.keys().value(row) as usize).to_string()
        }
        DataType::List(_) => {
            let list = column.as_list::<i32>().value(row);
            let values = list.as_primitive::<Float64Type>();
            (0..values.len())
                .map(|i| format!("{:x}", values.value(i).to_bits()))
                .collect::<Vec<_>>()
                .join(",")
        }
        other => panic!("column {name}: unexpected type {other}"),
    };
    format!("{name}={value}")
}

/// `(case_id → count)` of a table.
fn ids(dir: &Path) -> BTreeMap<String, usize> {
    let mut count = BTreeMap::new();
    for row in rows(dir, &[]) {
        let id = row
            .iter()
            .find_map(|c| c.strip_prefix("case_id="))
            .unwrap()
            .to_string();
        *count.entry(id).or_insert(0) += 1;
    }
    count
}

/// `case_id → status` of the cases table.
fn statuses(out: &Path) -> BTreeMap<String, String> {
    rows(&out.join("cases"), &[])
        .into_iter()
        .map(|row| {
            let get = |k: &str| {
                row.iter()
                    .find_map(|c| c.strip_prefix(k))
                    .unwrap()
                    .to_string()
            };
            (get("case_id="), get("status="))
        })
        .collect()
}

fn study(dir: &Path, name: &str, grid: &str, extra: &str) -> std::path::PathBuf {
    let text = format!(
        "name = \"ops\"\n[simulation]\ninitial = \"rest\"\nduration = 0.02\n{extra}\n[output]\nevery = 5\n[[grid]]\n{grid}\n"
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn run(args: &[&str]) -> (i32, String) {
    let (code, _, stderr) = kedsweep(&[&["run", "--quiet", "--threads", "2"], args].concat());
    (code, stderr)
}

const WALL: [&str; 1] = ["wall_time_s"];

#[test]
fn a_grown_study_extends_the_run_and_equals_a_fresh_run_of_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let small = study(
        dir.path(),
        "small.toml",
        "diameter = [0.020, 0.025, 0.030, 0.035]",
        "",
    );
    assert_eq!(run(&[small.to_str().unwrap(), "--out", o]).0, 0);
    let before = rows(&out.join("cases"), &["index"]);
    assert_eq!(before.len(), 4);
    // Two diameters between the old ones: every later index moves.
    let grown = study(
        dir.path(),
        "grown.toml",
        "diameter = [0.020, 0.0225, 0.025, 0.0275, 0.030, 0.035]",
        "",
    );
    let (code, stderr) = run(&[grown.to_str().unwrap(), "--out", o, "--resume"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("2 ok") && stderr.contains("4 already done"),
        "{stderr}"
    );
    let after = rows(&out.join("cases"), &["index"]);
    assert_eq!(after.len(), 6);
    for row in &before {
        assert!(
            after.contains(row),
            "an old row changed or went missing: {row:?}"
        );
    }
    // The extended run is the grown study's run: every table, every column, bit for bit
    // (wall times aside), renumbered as the grown study numbers its cases.
    let fresh = dir.path().join("fresh");
    assert_eq!(
        run(&[grown.to_str().unwrap(), "--out", fresh.to_str().unwrap()]).0,
        0
    );
    for t in TABLES {
        assert_eq!(
            rows(&out.join(t), &WALL),
            rows(&fresh.join(t), &WALL),
            "table {t}"
        );
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let studies = manifest["studies"].as_array().unwrap();
    assert_eq!(studies.len(), 2, "{manifest}");
    assert_eq!(
        (studies[0]["added"].as_u64(), studies[1]["added"].as_u64()),
        (Some(4), Some(2))
    );
    assert_eq!(std::fs::read_dir(out.join("studies")).unwrap().count(), 2);

    // A case removed: its rows move to OUT/retired, nothing is deleted.
    // … under a wall-clock limit the earlier studies did not set: a limit decides only
    // whether a case finishes, so it may differ.
    let shrunk = study(
        dir.path(),
        "shrunk.toml",
        "diameter = [0.020, 0.0225, 0.025, 0.0275, 0.030]",
        "max_wall_time = 600.0",
    );
    assert_eq!(
        run(&[shrunk.to_str().unwrap(), "--out", o, "--resume"]).0,
        0
    );
    assert_eq!(ids(&out.join("cases")).len(), 5);
    assert_eq!(ids(&out.join("retired/cases")).len(), 1);
    assert_eq!(ids(&out.join("retired/series")).len(), 1);
    // Another case of the same part retired: both stay in OUT/retired.
    let fewer = study(
        dir.path(),
        "fewer.toml",
        "diameter = [0.020, 0.0225, 0.025, 0.0275]",
        "",
    );
    assert_eq!(run(&[fewer.to_str().unwrap(), "--out", o, "--resume"]).0, 0);
    assert_eq!(ids(&out.join("cases")).len(), 4);
    assert_eq!(ids(&out.join("retired/cases")).len(), 2);
    assert_eq!(ids(&out.join("retired/limbs")).len(), 2);
    let (code, _, text) = kedsweep(&["status", o]);
    assert_eq!(code, 0, "{text}");

    // What shapes the rows must match: output.every differs → refused, nothing changes.
    let manifest_before = std::fs::read(out.join("manifest.json")).unwrap();
    let every = study(dir.path(), "every.toml", "diameter = [0.020]", "")
        .to_str()
        .unwrap()
        .to_string();
    std::fs::write(
        &every,
        std::fs::read_to_string(&every)
            .unwrap()
            .replace("every = 5", "every = 1"),
    )
    .unwrap();
    let (code, stderr) = run(&[&every, "--out", o, "--resume"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("output.every is 5 and this study's is 1"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(out.join("manifest.json")).unwrap(),
        manifest_before
    );
    assert_eq!(ids(&out.join("cases")).len(), 4);
}

#[test]
fn retry_replaces_the_rows_of_failed_and_timed_out_cases() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    // d = 20 (meant as mm) fails at its static start; the long case runs into a 0.3 s
    // limit.
    let path = dir.path().join("retry.toml");
    std::fs::write(
        &path,
        "name = \"retry\"\n[simulation]\ninitial = \"rest\"\nduration = 0.02\n[output]\nevery = 5\n\
         [[case]]\ndiameter = 0.02\n[[case]]\ndiameter = 20.0\nsimulation.initial = \"static\"\n[[case]]\ndiameter = 0.03\nsimulation.duration = 3.0\n",
    )
    .unwrap();
    let s = path.to_str().unwrap();
    let (code, stderr) = run(&[s, "--out", o, "--case-timeout", "0.3"]);
    assert_eq!(code, 1, "{stderr}");
    let first = statuses(&out);
    let mut counts: Vec<&str> = first.values().map(String::as_str).collect();
    counts.sort();
    assert_eq!(counts, ["failed", "ok", "timeout"], "{stderr}");
    let cases = rows(&out.join("cases"), &[]);
    let timed_out = cases
        .iter()
        .find(|r| r.contains(&"status=timeout".to_string()))
        .unwrap();
    let end = timed_out
        .iter()
        .find_map(|c| c.strip_prefix("end_time_s="))
        .unwrap();
    let end = f64::from_bits(u64::from_str_radix(end, 16).unwrap());
    assert!(
        end < 3.0,
        "the timed-out row has the simulated time it reached: {end}"
    );

    // status lists them with their messages and prints the command that retries them.
    let (_, text, _) = kedsweep(&["status", o]);
    assert!(
        text.contains("not ok (2):")
            && text.contains("failed: static start: Newton did not converge")
            && text.contains("timeout: stopped at its wall-clock limit of 0.3 s"),
        "{text}"
    );
    let (_, json, _) = kedsweep(&["status", o, "--json"]);
    let status: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(status["not_ok"].as_array().unwrap().len(), 2);
    assert_eq!(
        status["resubmit_retry"], "0",
        "one shard, with cases to retry"
    );
    let retry = status["retry"].as_str().unwrap().to_string();
    assert_eq!(
        retry,
        format!("kedsweep run {o}/study.toml --out {o} --retry failed,timeout")
    );

    // That command, as printed (without the limit): the timeout completes, the failure
    // fails again, and every table has each case once.
    let words: Vec<&str> = retry.split(' ').skip(2).collect();
    let (code, stderr) = run(&words);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("2 retried"), "{stderr}");
    let second = statuses(&out);
    assert_eq!(second.len(), 3);
    assert_eq!(
        second.values().filter(|s| *s == "ok").count(),
        2,
        "{second:?}"
    );
    // One row per case in the cases table, and no case with limb rows of two runs (a
    // second copy would double its 5).
    let cases = ids(&out.join("cases"));
    assert!(cases.values().all(|&n| n == 1), "{cases:?}");
    let limbs = ids(&out.join("limbs"));
    let limb_rows = |id: &str| limbs.get(id).copied().unwrap_or(0);
    assert!(
        second.keys().all(|id| [0, 5].contains(&limb_rows(id))),
        "{limbs:?}"
    );
    let fresh = dir.path().join("fresh");
    run(&[s, "--out", fresh.to_str().unwrap()]);
    for t in TABLES {
        assert_eq!(
            rows(&out.join(t), &WALL),
            rows(&fresh.join(t), &WALL),
            "table {t}"
        );
    }
    assert!(
        std::fs::read_dir(out.join(".staging")).map_or(true, |mut d| d.next().is_none()),
        "nothing staged is left behind"
    );
}

#[test]
fn one_case_alone_gives_its_rows_of_the_full_run() {
    let dir = tempfile::tempdir().unwrap();
    let s = study(
        dir.path(),
        "one.toml",
        "diameter = [0.020, 0.030]\nplatform_mass = [20.0, 36.64]",
        "",
    );
    let s = s.to_str().unwrap();
    let full = dir.path().join("full");
    assert_eq!(run(&[s, "--out", full.to_str().unwrap()]).0, 0);
    let label = "eq21-steel-d0.030-m20.00";
    for key in ["2", label] {
        let alone = dir.path().join(format!("alone-{key}"));
        let (code, stderr) = run(&[s, "--case", key, "--out", alone.to_str().unwrap()]);
        assert_eq!(code, 0, "{stderr}");
        for t in TABLES {
            let mine: Vec<Vec<String>> = rows(&full.join(t), &WALL)
                .into_iter()
                .filter(|r| r.iter().any(|c| c == &format!("label={label}")))
                .collect();
            assert!(!mine.is_empty() || t == "lyapunov");
            assert_eq!(rows(&alone.join(t), &WALL), mine, "table {t}, --case {key}");
        }
    }
    // With overrides: a longer duration is another case (another id), recorded every step.
    let longer = dir.path().join("longer");
    let (code, stderr) = run(&[
        s,
        "--case",
        "2",
        "--set",
        "simulation.duration=0.03",
        "--set",
        "output.every=1",
        "--out",
        longer.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let series = rows(&longer.join("series"), &[]);
    assert_eq!(
        series.len(),
        301,
        "0.03 s at dt = 1e-4, every step and t = 0"
    );
    let cases = rows(&longer.join("cases"), &[]);
    assert!(
        cases[0].contains(&format!("label={label}-duration=0.03")),
        "{:?}",
        cases[0]
    );
    assert!(cases[0].contains(&"index=2".to_string()));
    // Never into the full run's directory: that would make it a run of one case.
    let (code, stderr) = run(&[
        s,
        "--case",
        "2",
        "--out",
        full.to_str().unwrap(),
        "--resume",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("holds a run of 4 cases; choose another --out"),
        "{stderr}"
    );
    assert_eq!(ids(&full.join("cases")).len(), 4);
    // Bad keys say what would be valid.
    let (code, stderr) = run(&[
        s,
        "--case",
        "9",
        "--out",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("index 0–3"), "{stderr}");
    let (code, stderr) = run(&[s, "--case", "1", "--set", "simulation.duration=-1"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("simulation.duration"), "{stderr}");
    let (code, stderr) = run(&[s, "--case", "1", "--set", "duration=0.03"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--set duration=0.03: unknown parameter `duration`")
            && stderr.contains("did you mean `simulation.duration`?"),
        "{stderr}"
    );
}

#[test]
fn plan_prices_the_study_and_doubts_unit_slips() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // diameter = 20 (meant as mm): valid, but warned with the unit expected.
    let slip = write(
        "slip.toml",
        "name = \"slip\"\n[[grid]]\ndiameter = [0.02, 20.0]\n",
    );
    let (code, _, stderr) = kedsweep(&["plan", &slip]);
    assert_eq!(code, 0);
    assert!(
        stderr.contains("diameter = 20 m is more than a tenth of the shortest limb")
            && stderr.contains("accept = [\"diameter\"]"),
        "{stderr}"
    );
    let meant = write(
        "meant.toml",
        "name = \"slip\"\naccept = [\"diameter\"]\n[[grid]]\ndiameter = [0.02, 20.0]\n",
    );
    let (code, _, stderr) = kedsweep(&["plan", &meant]);
    assert_eq!(code, 0);
    assert!(!stderr.contains("shortest limb"), "{stderr}");
    let wrong = write("wrong.toml", "name = \"slip\"\naccept = [\"diametre\"]\n");
    let (code, _, stderr) = kedsweep(&["plan", &wrong]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("accept[0]") && stderr.contains("platform_mass"),
        "{stderr}"
    );

    // The cost: steps and simulated time exact, the estimate in proportion to them.
    let cost = |path: &str| {
        let (code, json, stderr) = kedsweep(&["plan", path, "--json"]);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str::<serde_json::Value>(&json).unwrap()["cost"].clone()
    };
    let one = cost("studies/paper.toml");
    assert_eq!(one["cases"], 18);
    assert_eq!(
        one["steps"].as_f64(),
        Some(180_000.0),
        "18 cases × 1 s / 1e-4 s"
    );
    assert_eq!(one["simulated_s"].as_f64(), Some(18.0));
    let paper = std::fs::read_to_string("studies/paper.toml").unwrap();
    let line = "\nduration = 1.0 ";
    assert_eq!(
        paper.matches(line).count(),
        1,
        "the paper study's duration line"
    );
    // 1.5 s: eq23 leaves the stroke at 1.73 s.
    let twice = write("twice.toml", &paper.replace(line, "\nduration = 1.5 "));
    let two = cost(&twice);
    let ratio = two["core_hours"].as_f64().unwrap() / one["core_hours"].as_f64().unwrap();
    assert!(
        (ratio - 1.5).abs() < 1e-3,
        "1.5 times the steps, 1.5 times the cost: {ratio}"
    );
    assert!(two["output_bytes"].as_f64() > one["output_bytes"].as_f64());

    // A trajectory that leaves the stroke only late: the message gives the longest
    // duration that fits, and that duration does fit.
    let long = write(
        "long.toml",
        "name = \"long\"\n[simulation]\nduration = 40.0\n",
    );
    let (code, _, stderr) = kedsweep(&["plan", &long]);
    assert_eq!(code, 2);
    let fits = stderr
        .split("simulation.duration ≤ ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .unwrap_or_else(|| panic!("no longest duration in: {stderr}"))
        .to_string();
    let ok = write(
        "ok.toml",
        &format!("name = \"long\"\n[simulation]\nduration = {fits}\n"),
    );
    let (code, _, stderr) = kedsweep(&["plan", &ok]);
    assert_eq!(code, 0, "the duration the message names fits: {stderr}");
    let step_more = fits.parse::<f64>().unwrap() + 2e-4;
    let over = write(
        "over.toml",
        &format!("name = \"long\"\n[simulation]\nduration = {step_more}\n"),
    );
    assert_eq!(
        kedsweep(&["plan", &over]).0,
        2,
        "and two steps more does not"
    );
}
