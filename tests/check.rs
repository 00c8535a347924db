//! `kedsweep check`: the committed paper golden data passes, a perturbed model fails with
//! a table (exit 1), `--update` creates and rewrites golden data, bad input exits 2.

mod common;

use std::path::{Path, PathBuf};

use common::kedsweep;

const GOLDEN: &str = "tests/golden/paper";

/// studies/paper.toml with `extra` TOML appended (a perturbation), written to `dir`.
fn paper_with(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string("studies/paper.toml").unwrap() + extra;
    let path = dir.join("paper.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_paper_study_matches_its_committed_golden_data_and_a_perturbed_model_drifts() {
    let (code, stdout, err) =
        kedsweep(&["check", "studies/paper.toml", "--golden", GOLDEN, "--quiet"]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    assert!(stdout.contains(" 0 drifted"), "{stdout}");
    // The run matched the golden data, so its yield margins are these (issue 20): the
    // baseline far from yield, the d = 10 mm cases from rest closer but not yielded
    // within 1 s (they leave the kinematic validity instead).
    let golden = std::fs::read_to_string(Path::new(GOLDEN).join("cases.csv")).unwrap();
    let mut rows = golden.lines();
    let head: Vec<&str> = rows.next().unwrap().split(',').collect();
    let column = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (label, margin) = (column("label"), column("min_yield_margin"));
    for row in rows {
        let cells: Vec<&str> = row.split(',').collect();
        let m: f64 = cells[margin].parse().unwrap();
        match cells[label] {
            "eq21-steel-d0.020-m36.64" => assert!(m > 20.0, "baseline margin {m}"),
            l if l.contains("-d0.010-") => assert!((1.0..15.0).contains(&m), "{l}: {m}"),
            l => assert!(m > 1.0, "{l}: {m}"),
        }
    }

    // 1 % stiffer steel (E = 2.121e11 Pa instead of 2.1e11): every deflection moves by
    // about 1 %, a hundred times the 1e-4 tolerance.
    let dir = tempfile::tempdir().unwrap();
    let study = paper_with(
        dir.path(),
        "\n[materials.steel]\nyoungs_modulus = 2.121e11\nshear_modulus = 8.08e10\ndensity = 7850\nyield_strength = 355e6\n",
    );
    let before: Vec<u8> = std::fs::read(Path::new(GOLDEN).join("cases.csv")).unwrap();
    let (code, stdout, err) = kedsweep(&[
        "check",
        study.to_str().unwrap(),
        "--golden",
        GOLDEN,
        "--quiet",
    ]);
    assert_eq!(code, 1, "{stdout}\n{err}");
    assert!(stdout.contains("note: the study differs"), "{stdout}");
    let header = stdout
        .lines()
        .find(|l| l.starts_with("case "))
        .expect("a table");
    for column in ["quantity", "golden", "now", "change", "tolerance"] {
        assert!(header.contains(column), "{header}");
    }
    // The steel cases drift in their deflections; the aluminium ones stay.
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("eq21-steel-d0.020-m36.64 ")
                && l.contains("rms_x_m")
                && l.ends_with("DRIFT")),
        "{stdout}"
    );
    // (At most round-off moves there: none of their rows drifts.)
    assert!(
        !stdout
            .lines()
            .any(|l| l.contains("aluminium") && l.ends_with("DRIFT")),
        "{stdout}"
    );
    assert_eq!(
        std::fs::read(Path::new(GOLDEN).join("cases.csv")).unwrap(),
        before,
        "golden untouched"
    );
}

#[test]
fn update_creates_and_rewrites_golden_data_and_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("small.toml");
    let write = |damping: f64| {
        std::fs::write(
            &study,
            format!(
                "name = \"small\"\nmodel = \"4-ups-upu\"\n[simulation]\nduration = 0.05\n[damping]\nratio = {damping}\n[[grid]]\ndiameter = [0.02, 0.03]\n"
            ),
        )
        .unwrap()
    };
    write(0.02);
    let golden = dir.path().join("golden");
    let s = study.to_str().unwrap();
    let g = golden.to_str().unwrap();

    // No golden data yet: bad input, and nothing is created.
    let (code, _, err) = kedsweep(&["check", s, "--golden", g, "--quiet"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no golden data") && err.contains("--update"),
        "{err}"
    );
    assert!(!golden.exists());

    let (code, stdout, err) = kedsweep(&["check", s, "--golden", g, "--update", "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("created with 2 cases"), "{stdout}");
    for file in ["golden.json", "cases.csv", "series.csv"] {
        assert!(golden.join(file).is_file(), "{file}");
    }
    // Re-running the same study is bit-identical: nothing moved at all.
    let (code, stdout, _) = kedsweep(&["check", s, "--golden", g, "--quiet", "--threads", "1"]);
    assert_eq!(code, 0, "{stdout}");
    assert!(
        stdout.contains(" 0 moved within tolerance, 0 drifted"),
        "{stdout}"
    );

    // More damping drifts; --update accepts it and says so; then it passes.
    write(0.03);
    let (code, stdout, _) = kedsweep(&["check", s, "--golden", g, "--quiet"]);
    assert_eq!(code, 1, "{stdout}");
    let (code, stdout, _) = kedsweep(&["check", s, "--golden", g, "--update", "--quiet"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("rewritten:") && stdout.contains("beyond tolerance"),
        "{stdout}"
    );
    let (code, _, _) = kedsweep(&["check", s, "--golden", g, "--quiet"]);
    assert_eq!(code, 0);

    // A malformed golden file: exit 2 with the file named.
    std::fs::write(golden.join("golden.json"), "{").unwrap();
    let (code, _, err) = kedsweep(&["check", s, "--golden", g, "--quiet"]);
    assert_eq!(code, 2);
    assert!(err.contains("golden.json"), "{err}");
}
