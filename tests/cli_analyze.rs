//! `kedsweep analyze` through the binary, on CSV and on kedsweep's own Parquet series.

mod common;
use common::kedsweep;

fn json_lines(stdout: &str) -> Vec<serde_json::Value> {
    stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

#[test]
fn analyze_labels_the_columns_of_a_csv() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("measured.csv");
    let mut text = String::from("time,periodic,beating,ringdown\n");
    for i in 0..20_000 {
        let t = i as f64 * 0.01;
        let p = (2.0 * t).sin() + 0.3 * (4.0 * t).cos();
        let q = (2.0 * t).sin() + 0.7 * (2.0 * std::f64::consts::SQRT_2 * t).sin();
        let d = (-0.05 * t).exp() * (3.0 * t).sin();
        text.push_str(&format!("{t},{p},{q},{d}\n"));
    }
    std::fs::write(&path, text).unwrap();
    let (code, stdout, stderr) = kedsweep(&["analyze", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let rows = json_lines(&stdout);
    let labels: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["column"].as_str().unwrap(), r["label"].as_str().unwrap()))
        .collect();
    assert_eq!(
        labels,
        [
            ("periodic", "periodic"),
            ("beating", "quasi-periodic"),
            ("ringdown", "decaying")
        ]
    );
    for r in &rows {
        for key in [
            "lle_per_s",
            "lle_fit_start_s",
            "lle_fit_end_s",
            "k01",
            "dominant_freq_hz",
            "samples",
        ] {
            assert!(r.get(key).is_some(), "{key}");
        }
        assert_eq!(r["samples"], 18_000, "the first 10 % is the transient");
    }
    // 2 rad/s: 0.3183 Hz.
    assert!(
        (rows[0]["dominant_freq_hz"].as_f64().unwrap() - 1.0 / std::f64::consts::PI).abs() < 0.005
    );
}

#[test]
fn analyze_reads_a_kedsweep_series_one_case_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let study = dir.path().join("duffing.toml");
    // Chaotic (F = 0.3) and periodic (F = 0.1) Duffing, 300 forcing periods.
    std::fs::write(
        &study,
        "name = \"d\"\nmodel = \"duffing\"\n[simulation]\nduration = 1884.9555921538758\n[output]\nevery = 5\n[[grid]]\nduffing.forcing_amplitude = [0.1, 0.3]\n",
    )
    .unwrap();
    assert_eq!(
        kedsweep(&[
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet"
        ])
        .0,
        0
    );
    let part = std::fs::read_dir(out.join("series"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let (code, _, stderr) = kedsweep(&["analyze", part.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("holds 2 cases; choose one with --case"),
        "{stderr}"
    );
    let (_, plan, _) = kedsweep(&["plan", study.to_str().unwrap(), "--json"]);
    let plan: serde_json::Value = serde_json::from_str(&plan).unwrap();
    let mut labels = Vec::new();
    for case in plan["cases"].as_array().unwrap() {
        let id = case["case_id"].as_str().unwrap();
        let (code, stdout, stderr) =
            kedsweep(&["analyze", part.to_str().unwrap(), "--case", id, "--json"]);
        assert_eq!(code, 0, "{stderr}");
        let rows = json_lines(&stdout);
        assert_eq!(rows.len(), 1, "only x_m carries data for the Duffing model");
        assert_eq!(rows[0]["column"], "x_m");
        labels.push((
            rows[0]["label"].as_str().unwrap_or("none").to_string(),
            rows[0]["k01"].as_f64().unwrap(),
        ));
    }
    // The table directory reads the same: only the chosen case's rows (its row groups),
    // the same report bit for bit.
    let series_dir = out.join("series");
    for case in plan["cases"].as_array().unwrap() {
        let id = case["case_id"].as_str().unwrap();
        let (code, from_dir, stderr) = kedsweep(&[
            "analyze",
            series_dir.to_str().unwrap(),
            "--case",
            id,
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let (_, from_file, _) =
            kedsweep(&["analyze", part.to_str().unwrap(), "--case", id, "--json"]);
        assert_eq!(from_dir, from_file);
        // A label names the case in the file (its own label column) and in the run's
        // directory, and an index in the directory (the cases table beside it).
        let label = case["label"].as_str().unwrap();
        let index = case["index"].to_string();
        for (at, key) in [
            (&part, label),
            (&series_dir, label),
            (&series_dir, index.as_str()),
        ] {
            let (code, by_key, stderr) =
                kedsweep(&["analyze", at.to_str().unwrap(), "--case", key, "--json"]);
            assert_eq!(code, 0, "{stderr}");
            assert_eq!(by_key, from_file, "--case {key} on {}", at.display());
        }
    }
    let (code, _, stderr) = kedsweep(&["analyze", series_dir.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("holds 2 cases; choose one with --case"),
        "{stderr}"
    );
    assert_eq!(labels[0].0, "periodic", "F = 0.1: {labels:?}");
    assert!(labels[0].1 < 0.2, "{labels:?}");
    assert_eq!(labels[1].0, "chaotic", "F = 0.3: {labels:?}");
    // The sweep's own indicator columns agree, and the two indicator tables are written.
    use arrow_array::{
        Array, BooleanArray, DictionaryArray, Float64Array, StringArray, types::Int32Type,
    };
    let part = std::fs::read_dir(out.join("cases"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
        std::fs::File::open(&part).unwrap(),
    )
    .unwrap()
    .build()
    .unwrap();
    for batch in reader {
        let batch = batch.unwrap();
        let lle = batch
            .column_by_name("lle_per_s")
            .unwrap()
            .as_any()
            .downcast_ref::<Float64Array>()
            .unwrap()
            .clone();
        let converged = batch
            .column_by_name("lle_converged")
            .unwrap()
            .as_any()
            .downcast_ref::<BooleanArray>()
            .unwrap()
            .clone();
        let label = batch
            .column_by_name("label_x")
            .unwrap()
            .as_any()
            .downcast_ref::<DictionaryArray<Int32Type>>()
            .unwrap()
            .clone();
        let ids = batch
            .column_by_name("case_id")
            .unwrap()
            .as_any()
            .downcast_ref::<StringArray>()
            .unwrap()
            .clone();
        assert_eq!(
            lle.null_count() + converged.null_count() + label.null_count(),
            0,
            "filled for ok cases"
        );
        let names = label
            .values()
            .as_any()
            .downcast_ref::<StringArray>()
            .unwrap();
        for i in 0..batch.num_rows() {
            let chaotic = ids.value(i) == plan["cases"][1]["case_id"].as_str().unwrap();
            // F = 0.3: λ1 > 0 (0.158 in the long run); F = 0.1: the periodic orbit decays at −c/2m.
            assert_eq!(lle.value(i) > 0.1, chaotic, "λ1 {}", lle.value(i));
            if !chaotic {
                assert!((lle.value(i) + 0.1).abs() < 0.01, "λ1 {}", lle.value(i));
            }
            assert_eq!(
                names.value(label.key(i).unwrap()),
                if chaotic { "chaotic" } else { "periodic" }
            );
        }
    }
    for table in ["sections", "lyapunov"] {
        assert!(
            std::fs::read_dir(out.join(table)).unwrap().count() > 0,
            "{table}"
        );
    }
    let (code, _, stderr) = kedsweep(&["analyze", part.to_str().unwrap(), "--case", "nope"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--case nope: not in"), "{stderr}");
    let (code, _, stderr) = kedsweep(&[
        "analyze",
        part.to_str().unwrap(),
        "--case",
        "x",
        "--column",
        "x_mm",
    ]);
    assert_eq!(code, 2, "{stderr}");
    let (code, _, stderr) = kedsweep(&["analyze", study.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("unknown format; valid: a .parquet or .csv file"),
        "{stderr}"
    );
}
