//! `kedsweep modes` through the binary: JSON shape, the numbers MODEL.md gives for the
//! baseline, case selection, and bad input.

mod common;
use common::kedsweep;

#[test]
fn modes_json_gives_the_baseline_twist_mode_of_model_md() {
    let (code, stdout, stderr) = kedsweep(&["modes", "studies/paper.toml", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("exactly one JSON object");
    assert_eq!(json["label"], "eq21-steel-d0.020-m36.64");
    assert_eq!(json["time_s"], 0.0);
    assert_eq!(json["n_dof"], 180);
    let modes = json["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 12);
    // MODEL.md §1/§11: the lowest mode is the platform twist held by the UPU limb's
    // torsion, 4.26 Hz at the baseline pose; limb bending starts near 16–17 Hz.
    let first = &modes[0];
    assert_eq!(first["index"], 1);
    let f1 = first["frequency_hz"].as_f64().unwrap();
    assert!((f1 - 4.26).abs() < 0.01, "f1 = {f1} Hz");
    assert!(first["torsion"].as_f64().unwrap() > 0.95);
    let f2 = modes[1]["frequency_hz"].as_f64().unwrap();
    assert!(
        f2 > 15.0 && f2 < 19.0 && modes[1]["bending"].as_f64().unwrap() > 0.8,
        "f2 = {f2}"
    );
    for m in modes {
        let sum = m["axial"].as_f64().unwrap()
            + m["bending"].as_f64().unwrap()
            + m["torsion"].as_f64().unwrap();
        assert!(
            (sum - 1.0).abs() < 1e-12,
            "strain-energy fractions sum to 1"
        );
        let p = m["platform"].as_f64().unwrap();
        assert!((0.0..=1.0 + 1e-12).contains(&p));
    }
    let freqs: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(freqs.windows(2).all(|w| w[0] <= w[1]), "ascending");
}

#[test]
fn modes_selects_cases_by_index_or_id_and_preloads_on_request() {
    let (_, plan, _) = kedsweep(&["plan", "studies/paper.toml", "--json"]);
    let plan: serde_json::Value = serde_json::from_str(&plan).unwrap();
    let id = plan["cases"][6]["case_id"].as_str().unwrap().to_string();
    let (code, by_index, _) = kedsweep(&[
        "modes",
        "studies/paper.toml",
        "--case",
        "6",
        "--count",
        "3",
        "--json",
    ]);
    assert_eq!(code, 0);
    let (_, by_id, _) = kedsweep(&[
        "modes",
        "studies/paper.toml",
        "--case",
        &id,
        "--count",
        "3",
        "--json",
    ]);
    assert_eq!(by_index, by_id);
    let m: serde_json::Value = serde_json::from_str(&by_index).unwrap();
    assert_eq!(m["label"], "eq21-steel-d0.010-m36.64");
    // d = 10 mm: the twist at 1.1–1.3 Hz (MODEL.md §1).
    let f1 = m["modes"][0]["frequency_hz"].as_f64().unwrap();
    assert!((1.1..1.3).contains(&f1), "{f1}");
    // Under the static load the compressed limbs soften: every frequency drops.
    let (code, pre, stderr) = kedsweep(&[
        "modes",
        "studies/paper.toml",
        "--case",
        "6",
        "--count",
        "3",
        "--preloaded",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let pre: serde_json::Value = serde_json::from_str(&pre).unwrap();
    assert_eq!(pre["preloaded"], true);
    for k in 0..3 {
        assert!(
            pre["modes"][k]["frequency_hz"].as_f64().unwrap()
                < m["modes"][k]["frequency_hz"].as_f64().unwrap()
        );
    }
}

#[test]
fn modes_refuses_bad_cases_and_times_with_exit_2() {
    let (code, stdout, stderr) = kedsweep(&["modes", "studies/paper.toml", "--case", "18"]);
    assert_eq!((code, stdout.as_str()), (2, ""));
    assert!(
        stderr.starts_with(
            "error: --case 18: study \"paper\" has no case with that index, case id or label"
        ) && stderr.contains("valid: an index 0–17, a case id or a label"),
        "{stderr}"
    );
    let (code, _, stderr) = kedsweep(&["modes", "studies/paper.toml", "--case", "nope"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("no case with that index, case id or label"),
        "{stderr}"
    );
    // A label names a case as well as its index does.
    let (_, by_label, _) = kedsweep(&[
        "modes",
        "studies/paper.toml",
        "--case",
        "eq22-steel-d0.040-m36.64",
        "--json",
    ]);
    let (_, by_index, _) = kedsweep(&["modes", "studies/paper.toml", "--case", "9", "--json"]);
    assert!(!by_index.is_empty());
    assert_eq!(by_label, by_index);
    let (code, _, stderr) = kedsweep(&["modes", "studies/paper.toml", "--time", "40"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--time 40: limb") && stderr.contains("outside the stroke"),
        "{stderr}"
    );
    let (code, _, stderr) = kedsweep(&["modes", "studies/duffing.toml"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("not a 4-ups-upu case"), "{stderr}");
}
