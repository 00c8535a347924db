//! Study files: every shipped study validates; grid expansion counts, order and ids;
//! case ids independent of how the study is written; sampled studies.

use std::collections::BTreeSet;
use std::path::Path;

use kedsweep::study::{LoadOptions, Study, StudyError};

fn load(text: &str) -> Result<Study, StudyError> {
    Study::from_text(
        Path::new("test.toml"),
        text.to_string(),
        &LoadOptions::default(),
    )
}

fn ids(study: &Study) -> BTreeSet<String> {
    study.cases.iter().map(|c| c.case_id.clone()).collect()
}

#[test]
fn every_shipped_study_parses_and_validates() {
    let mut seen = 0;
    for entry in std::fs::read_dir("studies").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let study = Study::load(&path, &LoadOptions::default())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(!study.cases.is_empty(), "{}", path.display());
            seen += 1;
        }
    }
    assert!(
        seen >= 5,
        "paper, paper-static, quick, duffing, sweep-example: saw {seen}"
    );
}

#[test]
fn paper_study_has_the_eighteen_distinct_cases_of_figs_3_to_11() {
    let study = Study::load(Path::new("studies/paper.toml"), &LoadOptions::default()).unwrap();
    assert_eq!(study.cases.len(), 18);
    assert_eq!(ids(&study).len(), 18);
    let labels: Vec<&str> = study.cases.iter().map(|c| c.label.as_str()).collect();
    for trajectory in ["eq21", "eq22", "eq23"] {
        for variant in [
            "steel-d0.020-m36.64",
            "aluminium-d0.020-m36.64",
            "steel-d0.010-m36.64",
            "steel-d0.040-m36.64",
            "steel-d0.020-m36.00",
            "steel-d0.020-m105.00",
        ] {
            let label = format!("{trajectory}-{variant}");
            assert!(labels.contains(&label.as_str()), "missing {label}");
        }
    }
    // Blocks in file order, last axis fastest.
    assert_eq!(
        &labels[..3],
        [
            "eq21-steel-d0.020-m36.64",
            "eq21-aluminium-d0.020-m36.64",
            "eq22-steel-d0.020-m36.64"
        ]
    );
    for case in &study.cases {
        assert_eq!(
            case.params.simulation.initial,
            kedsweep::solve::settings::Initial::Rest
        );
    }
    // The static twin study differs only in the initial state, so every id differs.
    let stat = Study::load(
        Path::new("studies/paper-static.toml"),
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(stat.cases.len(), 18);
    assert!(ids(&stat).is_disjoint(&ids(&study)));
}

#[test]
fn grid_blocks_form_a_union_without_duplicates() {
    let study = load(
        r#"name = "u"
[[grid]]
diameter = [0.01, 0.02, 0.03]
platform_mass = [30.0, 40.0]
[[grid]]
diameter = [0.02, 0.05]
platform_mass = 30.0
"#,
    )
    .unwrap();
    // 3×2 + 2 − 1 duplicate (d = 0.02, m = 30).
    assert_eq!(study.cases.len(), 7);
    let got: Vec<(f64, f64)> = study
        .cases
        .iter()
        .map(|c| {
            (
                c.params.mechanism.diameter,
                c.params.mechanism.platform_mass,
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            (0.01, 30.0),
            (0.01, 40.0),
            (0.02, 30.0),
            (0.02, 40.0),
            (0.03, 30.0),
            (0.03, 40.0),
            (0.05, 30.0)
        ]
    );
    assert_eq!(
        study.cases.iter().map(|c| c.index).collect::<Vec<_>>(),
        (0..7).collect::<Vec<_>>()
    );
}

#[test]
fn case_ids_do_not_depend_on_how_the_cases_are_written() {
    let grid = load(
        r#"name = "a"
[[grid]]
trajectory = ["eq21", "eq22"]
diameter = [0.01, 0.04]
"#,
    )
    .unwrap();
    // The same four cases: a range instead of a list, explicit cases, a dotted path, a
    // user material equal to steel, a user trajectory equal to eq21 with other spacing.
    let other = load(
        r#"name = "b"
description = "same cases, other spelling"
[materials.mysteel]
youngs_modulus = 2.1e11
shear_modulus = 8.0e10
density = 7801
yield_strength = 355e6
[trajectories.circle]
x = 1.2
y = "-0.15 * cos(2 * t)"
z = "0.15*sin(2*t)"
alpha = "-pi/36 + pi*t/72"
beta = "-pi/36+pi*t/72"
[mechanism]
material = "mysteel"
[[grid]]
"mechanism.diameter" = { from = 0.01, to = 0.04, steps = 2 }
trajectory = ["eq22"]
[[case]]
trajectory = "circle"
diameter = 0.01
[[case]]
trajectory = "eq21"
diameter = 0.04
"#,
    )
    .unwrap();
    assert_eq!(ids(&grid), ids(&other));
    // Settings that do not change the physics leave the id alone; physics changes it.
    let solver = load("name = \"c\"\n[simulation]\nsolver = \"dense\"\n").unwrap();
    let plain = load("name = \"d\"\n").unwrap();
    assert_eq!(solver.cases[0].case_id, plain.cases[0].case_id);
    let finer = load("name = \"e\"\n[simulation]\ndt = 5e-5\n").unwrap();
    assert_ne!(finer.cases[0].case_id, plain.cases[0].case_id);
    // Rayleigh damping given as ζ at two frequencies or as the same a_M, a_K: same physics.
    let (a_m, a_k) = plain.cases[0].params.damping.coefficients().unwrap();
    let coefficients = load(&format!(
        "name = \"f\"\n[damping]\na_m = {a_m:?}\na_k = {a_k:?}\n"
    ))
    .unwrap();
    assert_eq!(coefficients.cases[0].case_id, plain.cases[0].case_id);
}

#[test]
fn grids_reach_any_parameter_by_dotted_path_and_label_it() {
    let study = load(
        r#"name = "dt"
[[grid]]
simulation.dt = [1e-4, 5e-5]
damping.ratio = [0.01, 0.02]
simulation.nonlinear = [true, false]
"#,
    )
    .unwrap();
    assert_eq!(study.cases.len(), 8);
    assert_eq!(
        study.cases[0].label,
        "eq21-steel-d0.020-m36.64-dt=0.0001-nonlinear=true-ratio=0.01"
    );
    assert_eq!(study.cases[7].params.simulation.dt, 5e-5);
    assert!(!study.cases[7].params.simulation.nonlinear);
}

#[test]
fn log_ranges_and_integer_ranges_expand_by_index() {
    let study = load(
        r#"name = "r"
[[grid]]
platform_mass = { from = 10.0, to = 1000.0, steps = 3, scale = "log" }
mechanism.cylinder_elements = { from = 2, to = 6, steps = 3 }
"#,
    )
    .unwrap();
    let masses: BTreeSet<u64> = study
        .cases
        .iter()
        .map(|c| c.params.mechanism.platform_mass.to_bits())
        .collect();
    let expected: BTreeSet<u64> = [10.0f64, 100.0000000000000, 1000.0]
        .iter()
        .map(|m| m.to_bits())
        .collect();
    assert_eq!(study.cases.len(), 9);
    // log(100) is in the middle of log(10) and log(1000) up to a rounding of exp/ln.
    let middle = study.cases[3].params.mechanism.platform_mass;
    assert!((middle - 100.0).abs() < 1e-12, "{middle}");
    assert!(masses.contains(&expected.iter().next().copied().unwrap()));
    let elements: Vec<i64> = study.cases[..3]
        .iter()
        .map(|c| c.params.mechanism.cylinder_elements)
        .collect();
    assert_eq!(elements, [2, 4, 6]);
}

#[test]
fn latin_hypercube_samples_hit_every_stratum_once_and_repeat_with_the_seed() {
    let text = r#"name = "s"
[sample]
n = 50
seed = 42
[sample.ranges]
diameter = { from = 0.01, to = 0.04 }
platform_mass = { from = 20.0, to = 120.0, scale = "log" }
"#;
    let study = load(text).unwrap();
    assert_eq!(study.cases.len(), 50);
    let mut strata: Vec<usize> = study
        .cases
        .iter()
        .map(|c| ((c.params.mechanism.diameter - 0.01) / 0.03 * 50.0).floor() as usize)
        .collect();
    strata.sort();
    assert_eq!(
        strata,
        (0..50).collect::<Vec<_>>(),
        "one point per diameter stratum"
    );
    let mut log_strata: Vec<usize> = study
        .cases
        .iter()
        .map(|c| {
            ((c.params.mechanism.platform_mass / 20.0).ln() / 6f64.ln() * 50.0).floor() as usize
        })
        .collect();
    log_strata.sort();
    assert_eq!(
        log_strata,
        (0..50).collect::<Vec<_>>(),
        "one point per log-mass stratum"
    );
    assert_eq!(
        ids(&load(text).unwrap()),
        ids(&study),
        "the seed fixes the sample"
    );
    let reseeded = load(&text.replace("seed = 42", "seed = 43")).unwrap();
    assert!(ids(&reseeded).is_disjoint(&ids(&study)));
}

#[test]
fn duffing_studies_take_their_own_parameters() {
    let study = load(
        r#"name = "duff"
model = "duffing"
[[grid]]
duffing.forcing_amplitude = { from = 0.1, to = 0.4, steps = 4 }
"#,
    )
    .unwrap();
    assert_eq!(study.cases.len(), 4);
    assert_eq!(study.cases[3].params.duffing.forcing_amplitude, 0.4);
    assert_eq!(study.cases[0].label, "duffing-forcing_amplitude=0.1");
    assert!(
        study
            .cases
            .iter()
            .all(|c| c.material.is_none() && c.trajectory.is_none())
    );
}

#[test]
fn readme_documents_every_parameter() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    for param in kedsweep::study::registry::PARAMS {
        assert!(
            readme.contains(&format!("| `{}` |", param.path)),
            "README lacks a row for `{}`",
            param.path
        );
    }
}

#[test]
fn linked_axes_are_taken_element_by_element_and_crossed_with_the_rest() {
    // diameter and piston diameter together (3 pairs), crossed with 2 masses: 6 cases.
    let study = load(
        r#"name = "zip"
[[grid]]
diameter = [0.02, 0.03, 0.04]
piston_diameter = [0.015, 0.022, 0.03]
platform_mass = [30.0, 40.0]
linked = [["diameter", "piston_diameter"]]
"#,
    )
    .unwrap();
    let got: Vec<(f64, f64, f64)> = study
        .cases
        .iter()
        .map(|c| {
            let m = &c.params.mechanism;
            (m.diameter, m.piston_diameter.unwrap(), m.platform_mass)
        })
        .collect();
    assert_eq!(
        got,
        [
            (0.02, 0.015, 30.0),
            (0.02, 0.015, 40.0),
            (0.03, 0.022, 30.0),
            (0.03, 0.022, 40.0),
            (0.04, 0.03, 30.0),
            (0.04, 0.03, 40.0)
        ]
    );
    // Unequal lengths, an axis the block does not have, a group of one: refused at the key.
    let bad = |linked: &str, piston: &str| {
        let text = format!(
            "name = \"zip\"\n[[grid]]\ndiameter = [0.02, 0.03]\npiston_diameter = {piston}\nlinked = {linked}\n"
        );
        match Study::from_text(
            Path::new("z.toml"),
            text,
            &kedsweep::study::LoadOptions::default(),
        ) {
            Ok(_) => panic!("accepted linked = {linked}"),
            Err(e) => e.to_string(),
        }
    };
    let e = bad("[[\"diameter\", \"piston_diameter\"]]", "[0.015]");
    assert!(
        e.starts_with("z.toml:5:11: grid[0].linked[0]: linked lists of unequal length: diameter has 2, piston_diameter has 1"),
        "{e}"
    );
    let e = bad("[[\"diameter\", \"platform_mass\"]]", "[0.015, 0.02]");
    assert!(
        e.contains("\"platform_mass\" is not an axis of this block")
            && e.contains("valid: one of its axes: diameter, piston_diameter"),
        "{e}"
    );
    let e = bad("[[\"diameter\"]]", "[0.015, 0.02]");
    assert!(e.contains("is not a group of two or more axes"), "{e}");
}
