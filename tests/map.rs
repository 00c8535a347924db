//! `kedsweep map` through the front door: the Duffing route to chaos (c = 0.3, Ω = 1.2)
//! as a bifurcation diagram whose plotted data is exactly the sections table's points
//! after the transient, a period-1, a period-2 and a chaotic forcing told apart by their
//! stroboscopic points, a two-parameter λ₁ / regime map with facets, and the bad input
//! that exits 2 with a message naming what is valid.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{kedsweep, run_study_text};
use kedsweep::output::read::{Table, read_table};

/// 150 forcing periods of 2π/1.2 s, 200 steps each; λ₁ after 50 periods.
fn duffing_study(name: &str, grid: &str) -> String {
    let period = std::f64::consts::TAU / 1.2;
    format!(
        "name = \"{name}\"\nmodel = \"duffing\"\n\
         [duffing]\ndamping = 0.3\nforcing_frequency = 1.2\n\
         [simulation]\ndt = {dt:?}\ntime_unit = {dt:?}\nduration = {d:?}\ninitial = \"rest\"\n\
         [indicators.lyapunov]\ntransient = {tr:?}\n\
         [indicators]\nsections = [{{ kind = \"stroboscopic\" }}]\n\
         [output]\nevery = 10\n{grid}",
        dt = period / 200.0,
        d = 150.0 * period,
        tr = 50.0 * period,
    )
}

fn map(args: &[&str]) -> (i32, String, String) {
    let mut all = vec!["map"];
    all.extend(args);
    kedsweep(&all)
}

/// (case_id, t, value) of every row, sorted, as bit patterns (exact comparison).
fn points(
    ids: &[String],
    t: &[f64],
    v: &[f64],
    rows: impl Iterator<Item = usize>,
) -> Vec<(String, u64, u64)> {
    let mut out: Vec<(String, u64, u64)> = rows
        .map(|i| (ids[i].clone(), t[i].to_bits(), v[i].to_bits()))
        .collect();
    out.sort();
    out
}

#[test]
fn a_one_parameter_run_maps_to_a_bifurcation_diagram_of_exactly_its_section_points() {
    // F = 0.20: period 1; 0.28: period 2 (the first doubling); 0.50: chaos.
    let (dir, out) = run_study_text(&duffing_study(
        "route",
        "[[grid]]\nduffing.forcing_amplitude = [0.20, 0.28, 0.50]\n",
    ));
    let cases = read_table(&out.join("cases")).unwrap().sorted_by("index");
    let sections = read_table(&out.join("sections")).unwrap();
    let (ids, t, value) = (
        sections.texts("case_id").unwrap(),
        sections.numbers("t_s").unwrap(),
        sections.numbers("value").unwrap(),
    );
    // Distinct stroboscopic values after the transient, to 1e−6 of the attractor's size:
    // one point, two points, a strange set.
    let transient = cases.numbers("lle_transient_s").unwrap();
    let distinct: Vec<usize> = (0..3)
        .map(|row| {
            let id = &cases.texts("case_id").unwrap()[row];
            let late: Vec<f64> = (0..sections.rows)
                .filter(|&i| &ids[i] == id && t[i] >= transient[row])
                .map(|i| value[i])
                .collect();
            kedsweep::chaos::label::distinct(&late, 1e-6 * 1.5)
        })
        .collect();
    assert_eq!(distinct[0], 1, "{distinct:?}");
    assert_eq!(distinct[1], 2, "{distinct:?}");
    assert!(distinct[2] > 50, "{distinct:?}");
    let period = cases.numbers("period_x").unwrap();
    assert_eq!((period[0], period[1]), (1.0, 2.0));
    assert!(period[2].is_nan());

    let figures = dir.path().join("maps");
    let (code, stdout, stderr) = map(&[
        out.to_str().unwrap(),
        "--figures",
        figures.to_str().unwrap(),
        "--data",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let stem = "bifurcation-duffing.forcing_amplitude-stroboscopic-x";
    for file in [".png", ".parquet", ".cases.parquet"] {
        let path = figures.join(format!("{stem}{file}"));
        assert!(stdout.contains(path.to_str().unwrap()), "{stdout}");
        assert!(std::fs::metadata(&path).unwrap().len() > 1000, "{path:?}");
    }
    // The plotted points are the sections table's points at or after each case's
    // transient, bit for bit, and nothing else.
    let data = read_table(&figures.join(format!("{stem}.parquet"))).unwrap();
    let by_case: std::collections::HashMap<&String, f64> = cases
        .texts("case_id")
        .unwrap()
        .iter()
        .zip(transient.iter().copied())
        .collect();
    let expected = points(
        ids,
        t,
        value,
        (0..sections.rows).filter(|&i| t[i] >= by_case[&ids[i]]),
    );
    let drawn = points(
        data.texts("case_id").unwrap(),
        data.numbers("t_s").unwrap(),
        data.numbers("value").unwrap(),
        0..data.rows,
    );
    assert_eq!(drawn.len(), expected.len());
    assert!(
        drawn == expected,
        "the map's data differs from the sections table"
    );
    // Its x is the case's parameter.
    let f = data.numbers("duffing_forcing_amplitude_n").unwrap();
    let labels = data.texts("label").unwrap();
    assert!((0..data.rows).all(|i| labels[i].ends_with(&format!("={}", f[i]))));
    // The λ panel's data is the cases table's λ₁ and its regime.
    let lambda = read_table(&figures.join(format!("{stem}.cases.parquet"))).unwrap();
    assert_eq!(lambda.numbers("lle_per_s"), cases.numbers("lle_per_s"));
    let regimes = lambda.texts("regime").unwrap();
    assert_eq!(regimes[..2], ["period 1", "period 2"]);
    // The chaotic forcing: its label over these 150 periods, or "undecided" without one.
    let label = &cases.texts("label_x").unwrap()[2];
    assert_eq!(
        regimes[2],
        if label.is_empty() {
            "undecided"
        } else {
            label.as_str()
        }
    );
    assert!(lambda.numbers("lle_per_s").unwrap()[2] > 0.05);

    // --section and --after select; a section the run does not have is named.
    let (code, _, stderr) = map(&[
        out.to_str().unwrap(),
        "--figures",
        figures.to_str().unwrap(),
        "--section",
        "stroboscopic x",
        "--after",
        "600",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let (code, _, stderr) = map(&[out.to_str().unwrap(), "--section", "velocity-zero y"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("no such section; its sections: \"stroboscopic x\""),
        "{stderr}"
    );
    bad_input_names_what_is_valid(&out);
}

fn bad_input_names_what_is_valid(out: &Path) {
    let out = out.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["/nonexistent/run"], "is not a finished kedsweep run"),
        (
            &[out, "--x", "simulation.dt"],
            "`simulation.dt` is not varied in this run",
        ),
        (
            &[out, "--x", "omega"],
            "no such parameter; varied in this run: duffing.forcing_amplitude",
        ),
        (
            &[
                out,
                "--x",
                "duffing.forcing_amplitude",
                "--y",
                "duffing.damping",
            ],
            "not varied",
        ),
        (&[out, "--y", "duffing.damping"], "--y needs --x"),
        (&[out, "--after", "-1"], "expected a time ≥ 0"),
    ];
    for (args, message) in cases {
        let (code, _, stderr) = map(args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
}

#[test]
fn a_two_parameter_run_maps_lambda_and_regimes_with_one_figure_per_facet() {
    let (dir, out) = run_study_text(&duffing_study(
        "plane",
        "[[grid]]\nduffing.forcing_amplitude = [0.20, 0.50]\nduffing.damping = [0.3, 0.35]\n\
         duffing.forcing_frequency = [1.2, 1.25]\n",
    ));
    let figures = dir.path().join("maps");
    let f = figures.to_str().unwrap();
    let o = out.to_str().unwrap();
    // Three numbers vary: the map asks which are axes.
    let (code, _, stderr) = map(&[o, "--figures", f]);
    assert_eq!(code, 2);
    assert!(stderr.contains("3 numeric parameters vary"), "{stderr}");
    // Named facets must cover every varied parameter left.
    let (code, _, stderr) = map(&[
        o,
        "--x",
        "duffing.forcing_amplitude",
        "--facet",
        "duffing.damping",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains(
            "`duffing.forcing_frequency` varies (2 values) but is neither plotted nor a facet"
        ),
        "{stderr}"
    );
    let (code, stdout, stderr) = map(&[
        o,
        "--x",
        "duffing.forcing_amplitude",
        "--y",
        "duffing.damping",
        "--figures",
        f,
        "--data",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let names: BTreeSet<String> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    let stem = "lambda-duffing.forcing_amplitude-duffing.damping-duffing.forcing_frequency=";
    let expected: BTreeSet<String> = ["1.2.png", "1.2.parquet", "1.25.png", "1.25.parquet"]
        .iter()
        .map(|s| format!("{stem}{s}"))
        .collect();
    assert_eq!(names, expected, "{stdout}");
    // Each facet's data is its four cases, with the cases table's λ₁.
    let cases = read_table(&out.join("cases")).unwrap();
    let data: Table = read_table(&figures.join(format!("{stem}1.25.parquet"))).unwrap();
    assert_eq!(data.rows, 4);
    let ids = cases.texts("case_id").unwrap();
    let lle = cases.numbers("lle_per_s").unwrap();
    for (id, l) in data
        .texts("case_id")
        .unwrap()
        .iter()
        .zip(data.numbers("lle_per_s").unwrap())
    {
        let row = ids.iter().position(|i| i == id).unwrap();
        assert_eq!(lle[row].to_bits(), l.to_bits());
        assert_eq!(
            cases.numbers("duffing_forcing_frequency_rad_s").unwrap()[row],
            1.25
        );
    }
    // --section is for bifurcation diagrams.
    let (code, _, stderr) = map(&[
        o,
        "--x",
        "duffing.forcing_amplitude",
        "--y",
        "duffing.damping",
        "--section",
        "stroboscopic x",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--section applies to a one-parameter map"),
        "{stderr}"
    );
}
