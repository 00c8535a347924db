//! The study's Poincaré sections in a sweep's `sections` table: the Duffing stroboscopic
//! section (a bounded strange set when chaotic, one point when periodic, and the 0–1 test
//! on it), and a configured hyperplane section of the mechanism.

mod common;

use std::path::Path;

use common::run_study;
use kedsweep::chaos::label::distinct;
use kedsweep::chaos::zero_one::zero_one_k;
use kedsweep::output::read::{Table, read_table};
use ndarray::Array1;

fn run(study: &Path, out: &Path) -> (Table, Table) {
    run_study(study, out);
    (
        read_table(&out.join("cases")).unwrap(),
        read_table(&out.join("sections")).unwrap(),
    )
}

/// The section points (value, velocity, t) of `section` for the case labelled `label`.
fn points(cases: &Table, sections: &Table, label: &str, section: &str) -> Vec<(f64, f64, f64)> {
    let row = cases.rows_where("label", label)[0];
    let id = &cases.texts("case_id").unwrap()[row];
    let (names, t, x, v) = (
        sections.texts("section").unwrap(),
        sections.numbers("t_s").unwrap(),
        sections.numbers("value").unwrap(),
        sections.numbers("velocity").unwrap(),
    );
    sections
        .rows_where("case_id", id)
        .into_iter()
        .filter(|&i| names[i] == section)
        .map(|i| (x[i], v[i], t[i]))
        .collect()
}

#[test]
fn duffing_stroboscopic_section_is_a_strange_set_when_chaotic_and_one_point_when_periodic() {
    // studies/duffing.toml: 1000 forcing periods, F = 0.1 (one well, period 1) and
    // F = 0.3 (chaotic); the first 100 periods (its Lyapunov transient) are skipped.
    let dir = tempfile::tempdir().unwrap();
    let (cases, sections) = run(Path::new("studies/duffing.toml"), &dir.path().join("out"));
    let transient = 100.0 * 2.0 * std::f64::consts::PI;
    let after = |p: Vec<(f64, f64, f64)>| -> Vec<f64> {
        p.into_iter()
            .filter(|q| q.2 > transient)
            .map(|q| q.0)
            .collect()
    };
    let chaotic = after(points(
        &cases,
        &sections,
        "duffing-forcing_amplitude=0.3",
        "stroboscopic x",
    ));
    let periodic = after(points(
        &cases,
        &sections,
        "duffing-forcing_amplitude=0.1",
        "stroboscopic x",
    ));
    assert_eq!(chaotic.len(), 900, "one point per forcing period");
    assert_eq!(periodic.len(), 900);
    // Distinct to 1e-3 of the attractor's size (~3): a strange set has hundreds, bounded
    // inside the two wells' reach (|x| < 2); a period-1 orbit returns to one point.
    let n_chaotic = distinct(&chaotic, 3e-3);
    let n_periodic = distinct(&periodic, 3e-3);
    println!("distinct stroboscopic points: chaotic {n_chaotic}, periodic {n_periodic}");
    assert!(n_chaotic > 300, "{n_chaotic}");
    assert!(chaotic.iter().all(|x| x.abs() < 2.0));
    assert_eq!(n_periodic, 1);
    // The 0–1 test on the section samples (once per period: MODEL.md §9's spacing).
    let k_chaotic = zero_one_k(Array1::from(chaotic).view(), 100, 1).unwrap();
    let k_periodic = zero_one_k(Array1::from(periodic).view(), 100, 1).unwrap();
    println!("0–1 K on the stroboscopic samples: chaotic {k_chaotic:.3}, periodic {k_periodic:.3}");
    assert!(k_chaotic > 0.9, "{k_chaotic}");
    assert!(k_periodic.abs() < 0.1, "{k_periodic}");
    // The Duffing model records only x: the section's state columns say so (null).
    assert_eq!(
        sections.numbers("x_m").unwrap(),
        sections.numbers("value").unwrap()
    );
    assert!(sections.numbers("y_m").unwrap().iter().all(|v| v.is_nan()));

    // The study asks for the twin trajectory too: its column is filled and agrees with the
    // tangent method (the same integration and window: 1e−3, far inside the 3 % the issue asks).
    let (tangent, twin) = (
        cases.numbers("lle_per_s").unwrap(),
        cases.numbers("lle_twin_per_s").unwrap(),
    );
    for row in 0..cases.rows {
        assert!(
            (twin[row] / tangent[row] - 1.0).abs() < 1e-3,
            "twin {} vs tangent {}",
            twin[row],
            tangent[row]
        );
    }
}

#[test]
fn a_configured_hyperplane_section_lands_on_its_level_in_its_direction() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("plane.toml");
    std::fs::write(
        &study,
        "name = \"plane\"\nmodel = \"4-ups-upu\"\n[simulation]\nduration = 0.2\ninitial = \"rest\"\n\
         [output]\nevery = 2\n[indicators]\n\
         sections = [{ kind = \"hyperplane\", coordinate = \"z\", level = 1e-5, direction = \"up\" }, \
         { kind = \"velocity-zero\", coordinate = \"y\" }]\n",
    )
    .unwrap();
    let (cases, sections) = run(&study, &dir.path().join("out"));
    let label = cases.texts("label").unwrap()[0].clone();
    let names: std::collections::BTreeSet<&String> =
        sections.texts("section").unwrap().iter().collect();
    assert_eq!(
        names.into_iter().cloned().collect::<Vec<_>>(),
        vec![
            "hyperplane z=0.00001 up".to_string(),
            "velocity-zero y".to_string()
        ]
    );
    let plane = points(&cases, &sections, &label, "hyperplane z=0.00001 up");
    assert!(!plane.is_empty());
    for (z, vz, _) in &plane {
        // Bisection on the Hermite cubic: the level to round-off, crossing upwards.
        assert!((z - 1e-5).abs() < 1e-15, "{z}");
        assert!(*vz >= 0.0, "{vz}");
    }
    let maxima = points(&cases, &sections, &label, "velocity-zero y");
    assert!(
        maxima.iter().all(|(_, vy, _)| vy.abs() < 1e-9),
        "ẏ = 0 at the maxima"
    );

    // Every point carries the whole recorded state at its time: its own coordinate there
    // is its value and velocity (the same Hermite cubic: to round-off), and the other
    // coordinates are filled (y against ẏ at the z-crossings can be drawn from this table).
    let names = sections.texts("section").unwrap();
    let (value, velocity) = (
        sections.numbers("value").unwrap(),
        sections.numbers("velocity").unwrap(),
    );
    let column = |name: &str| sections.numbers(name).unwrap();
    for i in 0..sections.rows {
        let (own, own_rate) = if names[i].starts_with("hyperplane z") {
            (column("z_m")[i], column("vz_m_s")[i])
        } else {
            (column("y_m")[i], column("vy_m_s")[i])
        };
        assert!(
            (own - value[i]).abs() <= 1e-12 * value[i].abs().max(1e-9),
            "{own} {}",
            value[i]
        );
        assert!((own_rate - velocity[i]).abs() <= 1e-9 * velocity[i].abs().max(1e-6));
        for name in ["x_m", "y_m", "z_m", "rx_rad", "vx_m_s", "wz_rad_s"] {
            assert!(column(name)[i].is_finite(), "{name} at row {i}");
        }
    }
}
