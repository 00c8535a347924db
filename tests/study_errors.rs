//! Bad study files: each error class names the file, line and column, the key path, the
//! bad value, what is valid and, for misspellings, what was probably meant.

use std::path::Path;

use kedsweep::study::{LoadOptions, Study};

fn error(text: &str) -> String {
    error_with(text, &LoadOptions::default())
}

fn error_with(text: &str, options: &LoadOptions) -> String {
    match Study::from_text(Path::new("bad.toml"), text.to_string(), options) {
        Ok(study) => panic!("accepted a bad study with {} cases", study.cases.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn toml_syntax_errors_give_line_and_column() {
    let e = error("name = \"x\"\n[simulation\ndt = 1\n");
    assert!(e.starts_with("bad.toml:2:12: "), "{e}");
}

#[test]
fn misspelled_keys_are_refused_with_a_suggestion() {
    let e = error("name = \"x\"\n[mechanism]\ndiamter = 0.02\n");
    assert!(
        e.starts_with(
            "bad.toml:3:1: unknown field `diamter`\n  valid: trajectory, trajectory_time_scale,"
        ),
        "{e}"
    );
    assert!(e.ends_with("did you mean `diameter`?"), "{e}");
    // A known key in the wrong section: where it belongs.
    let e = error("name = \"x\"\n[simulation]\ndiameter = 0.01\n");
    assert!(e.ends_with("did you mean `mechanism.diameter`?"), "{e}");
    // Grid keys are parameter paths, checked against the registry.
    let e = error("name = \"x\"\n[[grid]]\ndiamter = [0.02]\n");
    assert!(
        e.starts_with("bad.toml:3:11: grid[0].diamter: unknown parameter `diamter`"),
        "{e}"
    );
    assert!(e.ends_with("did you mean `diameter`?"), "{e}");
    let e = error("name = \"x\"\n[[grid]]\nsimulation.dtt = [1e-4]\n");
    assert!(e.ends_with("did you mean `simulation.dt`?"), "{e}");
}

#[test]
fn misspelled_names_and_words_get_a_suggestion() {
    let e = error("name = \"x\"\n[[grid]]\nmaterial = [\"steel\", \"alumnium\"]\n");
    assert_eq!(
        e,
        "bad.toml:3:22: grid[0].material[1]: unknown material \"alumnium\"\n  \
         valid: one of \"aluminium\", \"steel\", or a [materials.alumnium] table\n  \
         did you mean `aluminium`?"
    );
    let e = error("name = \"x\"\n[mechanism]\ntrajectory = \"eq24\"\n");
    assert!(
        e.starts_with("bad.toml:3:14: mechanism.trajectory: unknown trajectory \"eq24\""),
        "{e}"
    );
    assert!(e.contains("did you mean `eq2"), "{e}");
    let e = error("name = \"x\"\n[simulation]\ninitial = \"rst\"\n");
    assert!(
        e.contains("valid: one of \"static\", \"rest\"") && e.ends_with("did you mean `rest`?"),
        "{e}"
    );
    let e = error("name = \"x\"\nmodel = \"4-ups-ups\"\n");
    assert!(
        e.starts_with("bad.toml:2:9: unknown variant `4-ups-ups`"),
        "{e}"
    );
    assert!(e.ends_with("did you mean `4-ups-upu`?"), "{e}");
}

#[test]
fn physical_checks_name_the_value_and_the_valid_range() {
    let e = error("name = \"x\"\n[[grid]]\ndiameter = [0.02, -0.01]\n");
    assert_eq!(
        e,
        "bad.toml:3:19: grid[0].diameter[1]: -0.01 is not a valid `diameter`\n  \
         valid: a number > 0 (limb section diameter, in m)"
    );
    let e = error("name = \"x\"\n[mechanism]\nplatform_mass = 0.0\n");
    assert!(
        e.starts_with("bad.toml:3:17: mechanism.platform_mass: 0 is not a valid `platform_mass`"),
        "{e}"
    );
    let e = error("name = \"x\"\n[simulation]\ndt = 0.0\n");
    assert!(
        e.starts_with("bad.toml:3:6: simulation.dt: 0 is not a valid `simulation.dt`"),
        "{e}"
    );
    let e = error("name = \"x\"\n[simulation]\nduration = -1.0\n");
    assert!(e.contains("simulation.duration: -1 is not a valid"), "{e}");
    for (key, line) in [
        ("youngs_modulus", 3),
        ("shear_modulus", 4),
        ("density", 5),
        ("yield_strength", 6),
    ] {
        let mut values = ["1e11", "4e10", "7800", "3e8"];
        let bad = [
            "youngs_modulus",
            "shear_modulus",
            "density",
            "yield_strength",
        ]
        .iter()
        .position(|k| *k == key)
        .unwrap();
        values[bad] = "-1.0";
        let text = format!(
            "name = \"x\"\n[materials.soft]\nyoungs_modulus = {}\nshear_modulus = {}\ndensity = {}\nyield_strength = {}\n",
            values[0], values[1], values[2], values[3]
        );
        let e = error(&text);
        assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
        assert!(
            e.contains(&format!("materials.soft.{key}: -1 is not a valid {key}")),
            "{e}"
        );
    }
    // A user material says at what stress it yields: there is no safe default.
    let e = error(
        "name = \"x\"\n[materials.soft]\nyoungs_modulus = 1e11\nshear_modulus = 4e10\ndensity = 7800\n",
    );
    assert!(
        e.starts_with("bad.toml:2:")
            && e.contains("material `soft` has no yield_strength")
            && e.contains("355e6"),
        "{e}"
    );
    let e = error("name = \"x\"\n[[case]]\nmechanism.cylinder_elements = 0\n");
    assert!(
        e.contains("case[0].mechanism.cylinder_elements: 0 is not a valid")
            && e.contains("an integer from 1 to 200"),
        "{e}"
    );
}

#[test]
fn time_unit_must_be_a_whole_multiple_of_dt() {
    let e = error("name = \"x\"\n[simulation]\ndt = 1e-4\ntime_unit = 2.5e-4\n");
    assert_eq!(
        e,
        "bad.toml:4:13: simulation.time_unit: time_unit = 0.00025 s is not a whole multiple of \
         dt = 0.0001 s (2.5 steps)\n  valid: a whole multiple of dt, e.g. 0.0003 s"
    );
    // A grid over dt that breaks it is reported at the grid value that did.
    let e = error("name = \"x\"\n[[grid]]\nsimulation.dt = [1e-4, 3e-4]\n");
    assert!(e.starts_with("bad.toml:3:"), "{e}");
    assert!(e.contains("not a whole multiple of dt = 0.0003 s"), "{e}");
}

#[test]
fn bad_expressions_are_refused_before_anything_runs() {
    let text = |y: &str| {
        format!(
            "name = \"x\"\n[trajectories.bad]\nx = 1.2\ny = \"{y}\"\nz = 0\n[mechanism]\ntrajectory = \"bad\"\n"
        )
    };
    let e = error(&text("0.1*sin(2*t"));
    assert!(
        e.starts_with("bad.toml:4:5: trajectories.bad.y: `0.1*sin(2*t` does not parse"),
        "{e}"
    );
    assert!(e.contains("valid: t (time, s), pi;"), "{e}");
    let e = error(&text("0.1*sin(2*s)"));
    assert!(e.contains("uses the unknown name `s`"), "{e}");
    let e = error(&text("0.01*ln(t)"));
    assert!(
        e.contains("y(t) or its derivatives are not finite at t = 0 s"),
        "{e}"
    );
    let e = error(&text("0.01/(t - 0.5)"));
    assert!(e.contains("not finite at t = 0.5 s"), "{e}");
}

#[test]
fn oversized_grids_need_max_cases_and_are_refused_before_expansion() {
    // 1001 × 1001 × 2 = 2,004,002 cases: counted, never built.
    let text = "name = \"x\"\n[[grid]]\ndiameter = { from = 0.01, to = 0.04, steps = 1001 }\n\
                platform_mass = { from = 10, to = 100, steps = 1001 }\nmaterial = [\"steel\", \"aluminium\"]\n";
    let e = error(text);
    assert_eq!(
        e,
        "bad.toml:2:1: grid: the study expands to 2004002 cases, more than the limit of 1000000\n  \
         valid: at most 1000000 cases, or pass --max-cases 2004002 to allow this many"
    );
    let small = "name = \"x\"\n[[grid]]\ndiameter = { from = 0.01, to = 0.04, steps = 4 }\nplatform_mass = [30.0, 40.0, 50.0]\n";
    let e = error_with(
        small,
        &LoadOptions {
            max_cases: 11,
            ..LoadOptions::default()
        },
    );
    assert!(
        e.contains("expands to 12 cases, more than the limit of 11"),
        "{e}"
    );
    let ok = Study::from_text(
        Path::new("ok.toml"),
        small.into(),
        &LoadOptions {
            max_cases: 12,
            ..LoadOptions::default()
        },
    );
    assert_eq!(ok.unwrap().cases.len(), 12);
}

#[test]
fn parameters_must_belong_to_the_model_and_damping_mode() {
    let e = error("name = \"x\"\nmodel = \"duffing\"\n[[grid]]\ndiameter = [0.01]\n");
    assert!(
        e.contains(
            "`diameter` belongs to model \"4-ups-upu\", but this study's model is \"duffing\""
        ),
        "{e}"
    );
    let e = error("name = \"x\"\nmodel = \"duffing\"\n[mechanism]\ndiameter = 0.01\n");
    assert!(
        e.starts_with("bad.toml:3:")
            && e.contains("[mechanism] does not apply to model \"duffing\""),
        "{e}"
    );
    let e = error("name = \"x\"\n[damping]\nmode = \"rayleigh\"\na_m = 1.0\n");
    assert_eq!(
        e,
        "bad.toml:4:7: damping.a_m: `damping.a_m` has no effect with damping.mode = \"rayleigh\"\n  \
         valid: set damping.mode = \"coefficients\" to give a_m and a_k"
    );
    // Coefficients alone imply the coefficient mode.
    let ok = Study::from_text(
        Path::new("ok.toml"),
        "name = \"x\"\n[damping]\na_m = 1.0\na_k = 1e-5\n".into(),
        &LoadOptions::default(),
    );
    assert_eq!(
        ok.unwrap().cases[0].params.damping.coefficients(),
        Some((1.0, 1e-5))
    );
}

#[test]
fn malformed_ranges_say_what_a_range_looks_like() {
    let e = error("name = \"x\"\n[[grid]]\ndiameter = { from = 0.01, to = 0.04 }\n");
    assert!(
        e.contains("grid[0].diameter.steps: range needs `steps`"),
        "{e}"
    );
    let e = error("name = \"x\"\n[[grid]]\ndiameter = { from = 0.01, to = 0.04, step = 4 }\n");
    assert!(
        e.contains("unknown range key `step`") || e.contains("range needs `steps`"),
        "{e}"
    );
    let e = error(
        "name = \"x\"\n[[grid]]\ndiameter = { from = 0.0, to = 0.04, steps = 3, scale = \"log\" }\n",
    );
    assert!(e.contains("a log range needs from, to > 0"), "{e}");
    let e = error("name = \"x\"\n[[grid]]\nmaterial = { from = 1, to = 2, steps = 2 }\n");
    assert!(e.contains("`material` cannot be a range"), "{e}");
}

#[test]
fn platform_inertia_must_be_symmetric_positive_definite() {
    let e = error(
        "name = \"x\"\n[mechanism]\nplatform_inertia = [[1.0, 0.5, 0.0], [0.4, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
    );
    assert!(
        e.starts_with("bad.toml:3:20: mechanism.platform_inertia: platform_inertia"),
        "{e}"
    );
    assert!(
        e.contains("is not a symmetric positive definite inertia"),
        "{e}"
    );
    let e = error(
        "name = \"x\"\n[mechanism]\nplatform_inertia = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
    );
    assert!(
        e.contains("is not a symmetric positive definite inertia"),
        "{e}"
    );
    let ok = "name = \"x\"\n[mechanism]\nplatform_inertia = [[1.0, 0.1, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 1.0]]\n";
    assert!(Study::from_text(Path::new("ok.toml"), ok.into(), &LoadOptions::default()).is_ok());
}

#[test]
fn a_section_after_that_is_not_a_time_is_refused_at_its_key() {
    let e = error(
        "name = \"x\"\nmodel = \"duffing\"\n[indicators]\nsections = [{ kind = \"stroboscopic\", after = -1.0 }]\n",
    );
    assert!(
        e.contains("indicators.sections[0].after: after = -1 s"),
        "{e}"
    );
    assert!(e.contains("valid: a time ≥ 0 in s"), "{e}");
}

#[test]
fn parameter_sets_that_give_one_case_id_are_refused_unless_they_are_the_same() {
    // A grid over the solver: the case id leaves the solver out (same physics), so the
    // two values would silently be one case; the study is refused at the second value.
    let e = error("name = \"x\"\n[[grid]]\nsimulation.solver = [\"sparse\", \"dense\"]\n");
    assert!(
        e.starts_with("bad.toml:3:32: grid[0].simulation.solver[1]: this case and the case at grid[0].simulation.solver[0] would be one case (id "),
        "{e}"
    );
    assert!(
        e.contains(
            "differ only in simulation.solver = \"dense\" vs \"sparse\", which does not enter the case id"
        ),
        "{e}"
    );
    assert!(
        e.contains("valid: one value of simulation.solver per study"),
        "{e}"
    );
    // The same damping written two ways in one study: same physics, told, refused.
    let plain = Study::from_text(
        Path::new("p.toml"),
        "name = \"p\"\n".into(),
        &LoadOptions::default(),
    )
    .unwrap();
    let (a_m, a_k) = plain.cases[0].params.damping.coefficients().unwrap();
    let e = error(&format!(
        "name = \"x\"\n[[case]]\n[[case]]\ndamping.mode = \"coefficients\"\ndamping.a_m = {a_m:?}\ndamping.a_k = {a_k:?}\n"
    ));
    assert!(e.contains("which give the same physics"), "{e}");
    // The same parameter set twice (overlapping blocks) is one case, silently.
    let twice = "name = \"x\"\n[[grid]]\ndiameter = [0.02, 0.03]\n[[grid]]\ndiameter = [0.02]\n";
    let study =
        Study::from_text(Path::new("t.toml"), twice.into(), &LoadOptions::default()).unwrap();
    assert_eq!(study.cases.len(), 2);
}

#[test]
fn misplaced_keys_and_wrong_types_say_where_and_what_is_valid() {
    // `[grid]` for `[[grid]]`.
    let e = error("name = \"x\"\n[grid]\ndiameter = [0.01]\n");
    assert_eq!(
        e,
        "bad.toml:2:1: [grid] is one table, but grid entries are a list of tables\n  \
         valid: [[grid]] (two brackets): each [[grid]] block is one factorial product"
    );
    // A known key in the wrong section gets its home, not a look-alike section.
    let e = error("name = \"x\"\nduration = 2.0\n");
    assert!(e.ends_with("did you mean `simulation.duration`?"), "{e}");
    let e = error("name = \"x\"\n[lyapunov]\nenabled = false\n");
    assert!(e.ends_with("did you mean `indicators.lyapunov`?"), "{e}");
    // A value of the wrong type: its key path and the parameter's valid range.
    let e = error("name = \"x\"\n[simulation]\nduration = \"long\"\n");
    assert_eq!(
        e,
        "bad.toml:3:12: simulation.duration: string \"long\" is not a valid `simulation.duration`\n  \
         valid: a number > 0 (simulated time, in s)"
    );
}

#[test]
fn a_case_too_long_to_validate_is_refused_before_any_step_is_evaluated() {
    // 10¹³ steps: counted from duration and dt, never walked.
    let e = error("name = \"x\"\n[simulation]\nduration = 1e9\n");
    assert!(
        e.starts_with("bad.toml:3:12: simulation.duration: duration = 1000000000 s at dt = 0.0001 s is 1.000e13 time steps, more than the limit of 100000000 per case"),
        "{e}"
    );
    assert!(
        e.contains("valid: a duration ≤ 10000 s at this dt, or --max-steps"),
        "{e}"
    );
    // The total over all cases has its limit too (10,000 × the per-case one).
    let options = LoadOptions {
        max_steps: 20_000,
        max_total_steps: 50_000,
        ..LoadOptions::default()
    };
    let e = error_with(
        "name = \"x\"\n[simulation]\nduration = 1.0\n[[grid]]\ndiameter = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06]\n",
        &options,
    );
    assert!(e.contains("grid[0].diameter[5]: the cases up to this one take 60000 time steps together, more than the limit of 50000"), "{e}");
}
