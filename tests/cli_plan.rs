//! `kedsweep plan` through the binary: output, JSON shape, exit codes.

mod common;
use common::kedsweep;

#[test]
fn plan_json_is_one_object_with_every_case_and_its_parameters() {
    let (code, stdout, stderr) = kedsweep(&["plan", "studies/paper.toml", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&stdout).expect("stdout is exactly one JSON value");
    assert_eq!(json["study"], "paper");
    assert_eq!(json["count"], 18);
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 18);
    let first = &cases[0];
    assert_eq!(first["index"], 0);
    assert_eq!(first["label"], "eq21-steel-d0.020-m36.64");
    assert_eq!(first["case_id"].as_str().unwrap().len(), 16);
    let p = &first["parameters"];
    assert_eq!(p["trajectory"], "eq21");
    assert_eq!(p["material"], "steel");
    assert_eq!(p["diameter"], 0.02);
    assert_eq!(p["platform_mass"], 36.64);
    assert_eq!(p["material.youngs_modulus"], 2.1e11);
    assert_eq!(p["simulation.dt"], 1e-4);
    assert_eq!(p["simulation.initial"], "rest");
    assert_eq!(p["mechanism.cylinder_elements"], 3);
    // At the paper's mass the scaled inertia is the paper's I_B exactly.
    assert_eq!(p["mechanism.platform_inertia"][0], 0.948);
    assert_eq!(p["mechanism.platform_inertia"][4], 0.66424);
    // 1 s runs: no λ₁ window can converge (MODEL.md §9), and plan says so per case.
    let warnings = json["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 18, "{stderr}");
    assert_eq!(
        stderr.lines().count(),
        6,
        "five warnings and a count: {stderr}"
    );
    assert!(stderr.contains("… and 13 more"), "{stderr}");
}

#[test]
fn plan_warns_of_a_short_lambda_window_and_its_suggested_duration_satisfies_the_rule() {
    let (_, stdout, _) = kedsweep(&["plan", "studies/quick.toml", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let w = &json["warnings"][0];
    // The baseline's slowest mode decays at ζ₁ω₁ ≈ 0.62 1/s (MODEL.md §9: 2/(ζ₁ω₁) ≈ 3 s).
    let rate = w["decay_rate_per_s"].as_f64().unwrap();
    assert!((0.55..0.7).contains(&rate), "{w}");
    assert!(
        (w["needed_window_s"].as_f64().unwrap() - 10.0 / rate).abs() < 1e-9,
        "{w}"
    );
    // A study of the suggested duration (the default transient grows with it) is quiet.
    let duration = w["suggested_duration_s"].as_f64().unwrap();
    let dir = std::env::temp_dir().join(format!("kedsweep-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("long.toml");
    let text = std::fs::read_to_string("studies/quick.toml")
        .unwrap()
        .replace(
            "duration = 0.02",
            &format!("duration = {}", duration + 1e-6),
        );
    std::fs::write(&study, text).unwrap();
    let (code, stdout, stderr) = kedsweep(&["plan", study.to_str().unwrap(), "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, 0);
    let left: Vec<&serde_json::Value> = json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|v| v["index"] == w["index"])
        .collect();
    assert!(left.is_empty(), "{left:?} {stderr}");
}

#[test]
fn plan_prints_a_table_with_the_count_and_the_varied_parameters() {
    let (code, stdout, _) = kedsweep(&["plan", "studies/paper.toml"]);
    assert_eq!(code, 0);
    let mut lines = stdout.lines();
    assert_eq!(
        lines.next(),
        Some("study \"paper\" (model 4-ups-upu): 18 cases")
    );
    let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    assert_eq!(
        header,
        [
            "index",
            "case_id",
            "label",
            "trajectory",
            "material",
            "diameter",
            "platform_mass"
        ]
    );
    let rest: Vec<&str> = lines.collect();
    assert_eq!(rest.len(), 19, "18 cases and the cost");
    assert!(
        rest[18].starts_with("cost: 18 cases, 180000 time steps (18 s simulated): ≈ "),
        "{}",
        rest[18]
    );
}

#[test]
fn bad_input_exits_2_with_the_message_on_stderr() {
    let (code, stdout, stderr) = kedsweep(&["plan", "studies/no-such-study.toml"]);
    assert_eq!(code, 2);
    assert!(stdout.is_empty());
    assert!(
        stderr.starts_with("error: cannot read study file studies/no-such-study.toml:"),
        "{stderr}"
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[[grid]]\ndiameter = [0.02, -0.01]\n").unwrap();
    let before = std::fs::read(&bad).unwrap();
    let (code, stdout, stderr) = kedsweep(&["plan", bad.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    assert!(stdout.is_empty(), "no JSON on failure");
    assert!(
        stderr.contains("bad.toml:3:19: grid[0].diameter[1]: -0.01 is not a valid `diameter`"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(&bad).unwrap(),
        before,
        "the study file is untouched"
    );
    let (code, _, stderr) = kedsweep(&["plan"]);
    assert_eq!(code, 2, "clap usage errors are bad input too: {stderr}");
}

#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    // `kedsweep plan … --json | head -c 10`: the reader goes away after a few bytes.
    use std::io::Read;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_kedsweep"))
        .args(["plan", "studies/bifurcation-duffing.toml", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 10];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The pipe's read end is closed here, with most of the 181 cases unwritten.
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    assert_eq!(&first[..2], b"{\"");
}
