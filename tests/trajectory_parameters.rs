//! Sweeping the motion itself: trajectory parameters, the time scale and amplitude of
//! every trajectory, material constants and gravity as axes — their physics against
//! closed forms, their columns and listings, and every bad input with its message.

mod common;

use common::study;

use std::path::Path;

use arrow_array::{Array, Float64Array};
use kedsweep::fem::modal;
use kedsweep::fem::model::MechanismModel;
use kedsweep::mechanism::presets::{TrajectoryText, paper_trajectories};
use kedsweep::mechanism::trajectory::Trajectory;
use kedsweep::study::{LoadOptions, Study};

fn error(text: &str) -> String {
    match Study::from_text(
        Path::new("bad.toml"),
        format!("name = \"x\"\n{text}"),
        &LoadOptions::default(),
    ) {
        Ok(s) => panic!("accepted a bad study with {} cases", s.cases.len()),
        Err(e) => e.to_string(),
    }
}

fn paper(name: &str) -> Trajectory {
    let (_, text) = paper_trajectories()
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap();
    Trajectory::parse(name, &text).unwrap()
}

/// The jets agree to a few ulps of values and derivatives of order one: both sides are
/// exact symbolic derivatives, evaluated in a different order.
fn assert_jets_close(a: &Trajectory, b: &Trajectory) {
    for n in 0..=20 {
        let t = n as f64 * 0.05;
        for (k, (ja, jb)) in a.jets(t).iter().zip(b.jets(t)).enumerate() {
            for d in 0..3 {
                assert!(
                    (ja[d] - jb[d]).abs() <= 1e-13,
                    "component {k}, derivative {d} at t = {t}: {} vs {}",
                    ja[d],
                    jb[d]
                );
            }
        }
    }
}

#[test]
fn a_time_scale_runs_the_motion_faster_with_chain_rule_derivatives() {
    // eq21 at s = 2 is eq21 written with 2t: y = −0.15 cos 4t, α = −π/36 + πt/36.
    let scaled = paper("eq21").bind(Vec::new(), 2.0, 1.0);
    let written = TrajectoryText::new(
        "1.20",
        "-0.15*cos(4*t)",
        "0.15*sin(4*t)",
        "-pi/36 + pi*t/36",
        "-pi/36 + pi*t/36",
    );
    assert_jets_close(&scaled, &Trajectory::parse("w", &written).unwrap());
}

#[test]
fn an_amplitude_scales_the_deviation_from_the_start_pose() {
    // eq22 at a = 1/2 about its start pose (0.95, −0.15, 0).
    let half = paper("eq22").bind(Vec::new(), 1.0, 0.5);
    let written = TrajectoryText::new(
        "0.95 + 0.045*t",
        "-0.075 - 0.075*cos(pi*t)",
        "0.075*sin(pi*t)",
        "0",
        "0",
    );
    assert_jets_close(&half, &Trajectory::parse("w", &written).unwrap());
    // a = 0 holds the start pose.
    let still = paper("eq22").bind(Vec::new(), 1.0, 0.0);
    assert_eq!(still.jets(0.7)[1], [-0.15, 0.0, 0.0]);
}

#[test]
fn at_unit_scale_and_amplitude_the_motion_and_the_case_are_unchanged() {
    let eq21 = paper("eq21");
    let same = eq21.bind(Vec::new(), 1.0, 1.0);
    for t in [0.0, 0.123, 0.5, 1.0] {
        let (a, b) = (eq21.jets(t), same.jets(t));
        for k in 0..5 {
            for d in 0..3 {
                assert_eq!(a[k][d].to_bits(), b[k][d].to_bits(), "bit for bit");
            }
        }
    }
    let plain = Study::first_case("").unwrap();
    let written = Study::first_case(
        "[mechanism]\ntrajectory_time_scale = 1.0\ntrajectory_amplitude = 1.0\nyoungs_modulus = 2.1e11\n[simulation]\ngravity_magnitude = 9.81\n",
    )
    .unwrap();
    assert_eq!(
        plain.case_id, written.case_id,
        "the same physics is the same case"
    );
}

const ORBIT: &str = "[trajectories.orbit]
parameters = { radius = 0.05, frequency = 1.0 }
units = { radius = \"m\", frequency = \"Hz\" }
x = \"1.2\"
y = \"radius*sin(2*pi*frequency*t)\"
z = \"radius*cos(2*pi*frequency*t) - radius\"
";

#[test]
fn declared_parameters_bind_per_case_and_are_listed_among_its_parameters() {
    let s = study(&format!(
        "{ORBIT}[mechanism]\ntrajectory = \"orbit\"\ntrajectories.orbit.radius = 0.04\n[simulation]\nduration = 0.1\n[[grid]]\ntrajectories.orbit.frequency = [1.0, 2.5]\n"
    ));
    assert_eq!(s.cases.len(), 2);
    let written = TrajectoryText::new(
        "1.2",
        "0.04*sin(2*pi*2.5*t)",
        "0.04*cos(2*pi*2.5*t) - 0.04",
        "0",
        "0",
    );
    let case = &s.cases[1];
    assert_jets_close(
        case.trajectory.as_ref().unwrap(),
        &Trajectory::parse("w", &written).unwrap(),
    );
    let parameters = case.parameters();
    let value = |path: &str| {
        parameters
            .iter()
            .find(|(p, _)| p == path)
            .map(|(_, v)| v.to_string())
            .unwrap_or_else(|| panic!("{path} not listed"))
    };
    assert_eq!(value("trajectories.orbit.frequency"), "2.5");
    assert_eq!(value("trajectories.orbit.radius"), "0.04");
    assert_ne!(s.cases[0].case_id, s.cases[1].case_id);
    // plan --json lists them the same way.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("orbit.toml");
    std::fs::write(&path, format!("name = \"o\"\n{ORBIT}[mechanism]\ntrajectory = \"orbit\"\n[simulation]\nduration = 0.1\n[[grid]]\ntrajectories.orbit.frequency = [1.0, 2.5]\n")).unwrap();
    let (code, stdout, stderr) = common::kedsweep(&["plan", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["varied"][0], "trajectories.orbit.frequency");
    assert_eq!(
        json["cases"][1]["parameters"]["trajectories.orbit.frequency"],
        2.5
    );
    assert_eq!(
        json["cases"][1]["parameters"]["mechanism.trajectory_time_scale"],
        1.0
    );
}

fn column(batches: &[arrow_array::RecordBatch], name: &str) -> Vec<Option<f64>> {
    batches
        .iter()
        .flat_map(|b| {
            let c = b
                .column_by_name(name)
                .unwrap_or_else(|| panic!("no column {name}"));
            let c = c.as_any().downcast_ref::<Float64Array>().unwrap().clone();
            (0..c.len())
                .map(move |i| c.is_valid(i).then(|| c.value(i)))
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn a_drive_frequency_sweep_runs_and_the_cases_table_carries_its_parameters() {
    // An eq21 case beside two orbit cases: the orbit's columns are null where it is not
    // the case's trajectory; the resolved study plans to the same cases in the same order.
    let (_dir, out) = common::run_study_text(&format!(
        "name = \"drive\"\n{ORBIT}[simulation]\nduration = 0.01\n[output]\nseries = false\n[[grid]]\ntrajectory = [\"eq21\"]\n[[grid]]\ntrajectory = [\"orbit\"]\ntrajectories.orbit.frequency = [1.0, 2.0]\nmechanism.trajectory_time_scale = [1.5]\n"
    ));
    let cases = common::batches(&out.join("cases"));
    /// (index, frequency, radius, time scale) of a row.
    type Row = (i64, Option<f64>, Option<f64>, Option<f64>);
    let mut rows: Vec<Row> = Vec::new();
    let index = |b: &arrow_array::RecordBatch| {
        b.column_by_name("index")
            .unwrap()
            .as_any()
            .downcast_ref::<arrow_array::Int64Array>()
            .unwrap()
            .values()
            .to_vec()
    };
    let indices: Vec<i64> = cases.iter().flat_map(index).collect();
    let f = column(&cases, "trajectory_orbit_frequency_hz");
    let r = column(&cases, "trajectory_orbit_radius_m");
    let s = column(&cases, "trajectory_time_scale");
    for k in 0..indices.len() {
        rows.push((indices[k], f[k], r[k], s[k]));
    }
    rows.sort_by_key(|r| r.0);
    assert_eq!(
        rows,
        vec![
            (0, None, None, Some(1.0)),
            (1, Some(1.0), Some(0.05), Some(1.5)),
            (2, Some(2.0), Some(0.05), Some(1.5)),
        ]
    );
    let plan = |p: &Path| {
        let (code, stdout, stderr) = common::kedsweep(&["plan", p.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{stderr}");
        let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        json["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["case_id"].as_str().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    let original = _dir.path().join("study.toml");
    assert_eq!(plan(&original), plan(&out.join("study.toml")));
}

/// The lowest modal frequencies of a case's model at t = 0.
fn frequencies(extra: &str) -> Vec<f64> {
    let case = Study::first_case(extra).unwrap();
    let model = MechanismModel::new(&case.mechanism().unwrap());
    let frozen = model.freeze(&model.pose(0.0));
    modal::modes(&model, &frozen, None, 4)
        .unwrap()
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

#[test]
fn youngs_and_shear_modulus_as_parameters_scale_every_frequency_by_their_root() {
    // K ∝ (E, G) with the masses fixed: ×4 moduli give ×2 frequencies (closed form). The
    // tolerance is the eigen-solver's relative round-off on a well-separated spectrum.
    let base = frequencies("");
    let stiff = frequencies("[mechanism]\nyoungs_modulus = 8.4e11\nshear_modulus = 3.2e11\n");
    for (a, b) in base.iter().zip(&stiff) {
        assert!((b / a - 2.0).abs() < 1e-9, "{b} / {a}");
    }
    // ρ changes the limbs' mass only: the frequencies move, but not by a root of 4.
    let dense = frequencies("[mechanism]\ndensity = 31204.0\n");
    assert!(dense[0] < base[0] && dense[0] > base[0] / 2.0);
    // An E sweep runs as a study, with the material's columns following it.
    let (_dir, out) = common::run_study_text(
        "name = \"e\"\n[simulation]\nduration = 0.005\n[output]\nseries = false\n[[grid]]\nmechanism.youngs_modulus = [7.0e10, 2.1e11]\n",
    );
    let cases = common::batches(&out.join("cases"));
    let mut e = column(&cases, "youngs_modulus_pa");
    e.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(e, vec![Some(7.0e10), Some(2.1e11)]);
}

#[test]
fn a_gravity_magnitude_keeps_the_direction() {
    let case =
        Study::first_case("[simulation]\ngravity = [-2.0, 0.0, 0.0]\ngravity_magnitude = 9.81\n")
            .unwrap();
    assert_eq!(
        case.params.simulation.effective_gravity(),
        [-9.81, 0.0, 0.0]
    );
    let e = error("[simulation]\ngravity = [0.0, 0.0, 0.0]\ngravity_magnitude = 9.81\n");
    assert!(
        e.contains("gravity_magnitude = 9.81 m/s² has no direction"),
        "{e}"
    );
}

#[test]
fn bad_trajectory_parameters_are_refused_with_what_is_valid() {
    let orbit = |edit: &dyn Fn(&str) -> String| error(&edit(ORBIT));
    // An unknown name: the declared ones are listed.
    let e = orbit(&|s| s.replace("2*pi*frequency*t)\"\nz", "omega*t)\"\nz"));
    assert!(
        e.contains("trajectories.orbit.y: `radius*sin(omega*t)` uses the unknown name `omega`"),
        "{e}"
    );
    assert!(
        e.contains("and the declared parameters radius, frequency"),
        "{e}"
    );
    // Declared, never used: refused (swept, it would give cases of one motion).
    let e = orbit(&|s| s.replace("frequency = 1.0 }", "frequency = 1.0, phase = 0.5 }"));
    assert!(e.contains("trajectories.orbit.parameters.phase: trajectory \"orbit\": parameter `phase` is used by no expression"), "{e}");
    // Built-in names.
    for name in ["t", "pi", "sin"] {
        let e = orbit(&|s| s.replace("radius = 0.05,", &format!("{name} = 0.05, radius = 0.05,")));
        assert!(
            e.contains(&format!("parameter `{name}` has the name of a built-in")),
            "{e}"
        );
    }
    // A non-finite default.
    let e = orbit(&|s| s.replace("frequency = 1.0 }", "frequency = inf }"));
    assert!(
        e.contains("parameter `frequency` has the non-finite default inf"),
        "{e}"
    );
    // A unit for a parameter not declared.
    let e = orbit(&|s| {
        s.replace(
            "frequency = \"Hz\" }",
            "frequency = \"Hz\", phase = \"rad\" }",
        )
    });
    assert!(
        e.contains("trajectories.orbit.units.phase: a unit for `phase`"),
        "{e}"
    );
}

#[test]
fn grid_values_that_cannot_run_are_refused_at_their_key() {
    // A radius for which the orbit leaves the stroke: the value and the time.
    let e = error(&format!(
        "{ORBIT}[mechanism]\ntrajectory = \"orbit\"\n[simulation]\nduration = 0.5\n[[grid]]\ntrajectories.orbit.radius = [0.05, 0.9]\n"
    ));
    assert!(e.starts_with("bad.toml:"), "{e}");
    assert!(e.contains("grid[0].trajectories.orbit.radius[1]: trajectory \"orbit\" with trajectories.orbit.radius = 0.9 leaves the limb stroke: limb"), "{e}");
    assert!(e.contains(" m long at t = "), "{e}");
    // A time scale ≤ 0.
    let e = error("[[grid]]\nmechanism.trajectory_time_scale = [1.0, 0.0]\n");
    assert!(e.contains("grid[0].mechanism.trajectory_time_scale[1]: 0 is not a valid `mechanism.trajectory_time_scale`\n  valid: a number in (0, 1000]"), "{e}");
    // A parameter of another trajectory than the case's.
    let e = error(&format!(
        "{ORBIT}[[grid]]\ntrajectories.orbit.frequency = [1.0, 2.0]\n"
    ));
    assert!(
        e.contains(
            "`trajectories.orbit.frequency` has no effect on a case whose trajectory is \"eq21\""
        ),
        "{e}"
    );
    // Unequal linked lists.
    let e = error(&format!(
        "{ORBIT}[mechanism]\ntrajectory = \"orbit\"\n[[grid]]\nlinked = [[\"trajectories.orbit.frequency\", \"diameter\"]]\ntrajectories.orbit.frequency = [1.0, 2.0]\ndiameter = [0.02]\n"
    ));
    assert!(
        e.contains(
            "linked lists of unequal length: trajectories.orbit.frequency has 2, diameter has 1"
        ),
        "{e}"
    );
}

#[test]
fn settings_that_are_no_case_parameter_cannot_be_swept_and_say_why() {
    let e = error("[[grid]]\nindicators.lyapunov.vectors = [1, 2]\n");
    assert!(e.contains("grid[0].indicators.lyapunov.vectors: `indicators.lyapunov.vectors` cannot be swept: indicator settings are computed from a case's simulated motion and stay outside the case id"), "{e}");
    let e = error("[[grid]]\noutput.every = [1, 2]\n");
    assert!(
        e.contains("`output.every` cannot be swept: output settings say what is written"),
        "{e}"
    );
    // At the command line: exit 2, and nothing is written.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"x\"\n[[grid]]\nindicators.lyapunov.vectors = [1, 2]\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, _, stderr) =
        common::kedsweep(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("cannot be swept"), "{stderr}");
    assert!(!out.exists(), "nothing written");
}
